#!/usr/bin/python3
"""Read back the VTK files that tests/test_io.cpp ([vtkfiles]) wrote, with VTK's
own XML readers, and check counts, cell types and field values against the same
formulas. Usage: /usr/bin/python3 tests/check_vtk.py <folder>

Every value is one IEEE operation on exact inputs, as in the C++ test, so the
comparisons are exact: the writers promise bit-identical round trips.
Any VTK error or warning while reading fails the check. Exit 0 on success.
"""
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    from vtkmodules.vtkCommonCore import vtkCommand, vtkLogger, vtkOutputWindow, vtkStringOutputWindow
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
except ImportError as e:  # pragma: no cover - the project requires python3-vtk9
    sys.exit(f"check_vtk: cannot import VTK ({e}); install python3-vtk9 and run with /usr/bin/python3")

N = 10  # particles
K = 6   # contacts (c, c+1)
VTK_VERTEX, VTK_LINE, VTK_QUAD = 1, 3, 9


class CheckFailed(Exception):
    pass


def expect(cond, what):
    if not cond:
        raise CheckFailed(what)


# VTK reports some problems (e.g. from its XML parser) through the global output
# window rather than the reader's events: capture both, and keep VTK's own
# logger off stderr so that a failure prints one readable message.
_log = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(_log)
vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)


def read(reader_type, path):
    expect(os.path.isfile(path), f"{path}: missing")
    reader = reader_type()
    events = []

    @calldata_type(VTK_STRING)
    def on_event(obj, event, message):
        events.append(f"{event}: {(message or '').strip()}")

    reader.AddObserver(vtkCommand.ErrorEvent, on_event)
    reader.AddObserver(vtkCommand.WarningEvent, on_event)
    before = len(_log.GetOutput() or "")
    reader.SetFileName(path)
    reader.Update()
    log = [line.strip() for line in (_log.GetOutput() or "")[before:].splitlines() if line.strip()]
    expect(not events and not log, f"{path}: VTK reported {' | '.join(events + log[:4])}")
    expect(reader.GetErrorCode() == 0, f"{path}: reader error code {reader.GetErrorCode()}")
    return reader.GetOutput()


def array(data, name, path, components):
    a = data.GetArray(name)
    expect(a is not None, f"{path}: no array '{name}'")
    expect(a.GetNumberOfComponents() == components,
           f"{path}: '{name}' has {a.GetNumberOfComponents()} components, expected {components}")
    return a


def check_values(a, path, expected):
    """expected: list of tuples (or scalars); None stands for NaN."""
    name = a.GetName()
    expect(a.GetNumberOfTuples() == len(expected),
           f"{path}: '{name}' has {a.GetNumberOfTuples()} tuples, expected {len(expected)}")
    for i, want in enumerate(expected):
        want = want if isinstance(want, tuple) else (want,)
        got = a.GetTuple(i)
        for c, (g, w) in enumerate(zip(got, want)):
            ok = math.isnan(g) if w is None else (g == w and math.copysign(1, g) == math.copysign(1, w))
            expect(ok, f"{path}: '{name}'[{i}][{c}] = {g!r}, expected {'nan' if w is None else repr(w)}")


def check_counts(out, path, points, cells):
    expect(out.GetNumberOfPoints() == points, f"{path}: {out.GetNumberOfPoints()} points, expected {points}")
    expect(out.GetNumberOfCells() == cells, f"{path}: {out.GetNumberOfCells()} cells, expected {cells}")


def check_cell(out, path, c, vtk_type, nodes):
    cell = out.GetCell(c)
    got = [cell.GetPointId(k) for k in range(cell.GetNumberOfPoints())]
    expect(cell.GetCellType() == vtk_type, f"{path}: cell {c} has type {cell.GetCellType()}, expected {vtk_type}")
    expect(got == list(nodes), f"{path}: cell {c} has nodes {got}, expected {list(nodes)}")


def centres():
    return [(0.01 * i, 0.02 * (i % 3), 0.0) for i in range(N)]


def check_points(out, path, expected):
    pts = [out.GetPoint(i) for i in range(out.GetNumberOfPoints())]
    expect(pts == expected, f"{path}: points {pts} differ from {expected}")


def check_particles(folder):
    path = os.path.join(folder, "particles.vtp")
    out = read(vtkXMLPolyDataReader, path)
    check_counts(out, path, N, N)
    expect(out.GetNumberOfVerts() == N, f"{path}: {out.GetNumberOfVerts()} vertex cells, expected {N}")
    check_points(out, path, centres())
    for c in (0, N - 1):
        check_cell(out, path, c, VTK_VERTEX, [c])
    pd = out.GetPointData()
    check_values(array(pd, "radius", path, 1), path, [0.001 * (i + 1) for i in range(N)])
    check_values(array(pd, "velocity", path, 3), path, [(0.1 * i, -0.05 * i, 0.0) for i in range(N)])
    clump = array(pd, "clump", path, 1)
    expect(clump.GetDataTypeAsString() in ("long", "long long", "vtkIdType"),
           f"{path}: 'clump' is {clump.GetDataTypeAsString()}, expected a 64-bit integer")
    check_values(clump, path, [float(i // 3) for i in range(N)])
    # nan and +inf must come back as written (the writers rely on this; -inf is refused).
    check_values(array(pd, "probe", path, 1), path,
                 [None, math.inf] + [(1.0 / 3.0) * i for i in range(2, N)])


def check_contacts(folder):
    path = os.path.join(folder, "contacts.vtp")
    out = read(vtkXMLPolyDataReader, path)
    check_counts(out, path, N, K)
    expect(out.GetNumberOfLines() == K, f"{path}: {out.GetNumberOfLines()} lines, expected {K}")
    for c in range(K):
        check_cell(out, path, c, VTK_LINE, [c, c + 1])
    cd = out.GetCellData()
    check_values(array(cd, "force", path, 1), path, [0.3 * (c + 1) for c in range(K)])
    kind = array(cd, "kind", path, 1)
    expect(kind.GetDataTypeAsString() == "int", f"{path}: 'kind' is {kind.GetDataTypeAsString()}, expected int")
    check_values(kind, path, [float(c % 2) for c in range(K)])


def check_mixed(folder):
    # Vertex cells come before lines: the order the writer documents for cell fields.
    path = os.path.join(folder, "mixed.vtp")
    out = read(vtkXMLPolyDataReader, path)
    check_counts(out, path, 3, 5)
    for c in range(3):
        check_cell(out, path, c, VTK_VERTEX, [c])
    check_cell(out, path, 3, VTK_LINE, [0, 1])
    check_cell(out, path, 4, VTK_LINE, [1, 2])
    check_values(array(out.GetCellData(), "tag", path, 1), path, [0.5 * c for c in range(5)])


def check_zones(folder):
    path = os.path.join(folder, "zones.vtu")
    out = read(vtkXMLUnstructuredGridReader, path)
    check_counts(out, path, 12, 6)
    check_points(out, path, [(0.5 * i, 0.25 * j, 0.0) for j in range(3) for i in range(4)])
    for j in range(2):
        for i in range(3):
            a = 4 * j + i
            check_cell(out, path, 3 * j + i, VTK_QUAD, [a, a + 1, a + 5, a + 4])
    check_values(array(out.GetPointData(), "displacement", path, 3), path,
                 [(1e-4 * n, -2e-4 * n, 0.0) for n in range(12)])
    cd = out.GetCellData()
    check_values(array(cd, "sxx", path, 1), path, [-0.1 * (c + 1) for c in range(6)])
    stress = []
    for c in range(6):
        xx, yy, zz, xy = -0.1 * (c + 1), -0.2 * (c + 1), -0.15 * (c + 1), 0.01 * (c + 1)
        stress.append((xx, xy, 0.0, xy, yy, 0.0, 0.0, 0.0, zz))
    check_values(array(cd, "stress", path, 9), path, stress)
    check_values(array(cd, "plastic", path, 1), path, [float(c % 2) for c in range(6)])


def check_series(folder):
    path = os.path.join(folder, "series.pvd")
    expect(os.path.isfile(path), f"{path}: missing")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise CheckFailed(f"{path}: not well-formed XML: {e}")
    expect(root.tag == "VTKFile" and root.get("type") == "Collection", f"{path}: not a VTK Collection")
    sets = root.findall("./Collection/DataSet")
    expect(len(sets) == 2, f"{path}: {len(sets)} datasets, expected 2")
    for s, ds in enumerate(sets):
        t = float(ds.get("timestep"))
        expect(t == 0.5 * s, f"{path}: dataset {s} at t = {t}, expected {0.5 * s}")
        expect(ds.get("part") == "0", f"{path}: dataset {s} part {ds.get('part')}, expected 0")
        file = os.path.join(os.path.dirname(path), ds.get("file"))
        out = read(vtkXMLPolyDataReader, file)
        check_counts(out, file, N, N)
        check_values(array(out.GetPointData(), "radius", file, 1), file, [0.001 * (i + 1) for i in range(N)])
        check_values(array(out.GetPointData(), "step", file, 1), file, [float(s)] * N)


def check_empty(folder):
    path = os.path.join(folder, "empty.vtp")
    out = read(vtkXMLPolyDataReader, path)
    check_counts(out, path, 0, 0)
    check_values(array(out.GetPointData(), "radius", path, 1), path, [])
    path = os.path.join(folder, "empty.vtu")
    out = read(vtkXMLUnstructuredGridReader, path)
    check_counts(out, path, 0, 0)
    check_values(array(out.GetCellData(), "sxx", path, 1), path, [])


def main(argv):
    if len(argv) != 2:
        sys.exit("usage: /usr/bin/python3 tests/check_vtk.py <folder written by the [vtkfiles] test>")
    folder = argv[1]
    checks = [check_particles, check_contacts, check_mixed, check_zones, check_series, check_empty]
    try:
        for check in checks:
            check(folder)
    except CheckFailed as e:
        print(f"check_vtk: FAILED: {e}", file=sys.stderr)
        return 1
    print(f"check_vtk: OK: {len(checks)} checks on the .vtp, .vtu and .pvd files in {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
