#!/usr/bin/python3
"""Read back the VTK PolyData that tests/test_dem_domain.cpp ([dem][output])
wrote with dem/output.hpp, with VTK's own XML reader, and compare point and cell
counts, points, line connectivity and every field with expected.txt (written by the
same test, values as %.17g, so the comparison is exact).
Usage: /usr/bin/python3 tests/check_dem_vtk.py <folder>. Exit 0 on success.
"""
import os
import sys

try:
    from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
except ImportError as e:  # pragma: no cover - the project requires python3-vtk9
    sys.exit(f"check_dem_vtk: cannot import VTK ({e}); install python3-vtk9 and run with /usr/bin/python3")

_log = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(_log)
vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)


def fail(msg):
    sys.exit(f"check_dem_vtk: {msg}")


def parse(path):
    """{file: {'counts': (points, cells), key: (components, [values])}}"""
    files, cur = {}, None
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "file":
                cur = files.setdefault(w[1], {})
                cur["counts"] = (int(w[2]), int(w[3]))
            else:
                where, name, comps, n = w[0], w[1], int(w[2]), int(w[3])
                vals = [float(x) for x in w[4:]]
                if len(vals) != comps * n:
                    fail(f"{path}: {where} {name}: {len(vals)} values, expected {comps * n}")
                cur[(where, name)] = (comps, vals)
    return files


def read(path):
    if not os.path.isfile(path):
        fail(f"{path}: missing")
    before = len(_log.GetOutput() or "")
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    log = [l for l in (_log.GetOutput() or "")[before:].splitlines() if l.strip()]
    if log or r.GetErrorCode() != 0:
        fail(f"{path}: VTK reported {' | '.join(log[:4]) or r.GetErrorCode()}")
    return r.GetOutput()


def compare(path, what, got, want):
    if len(got) != len(want):
        fail(f"{path}: {what}: {len(got)} values, expected {len(want)}")
    for i, (g, w) in enumerate(zip(got, want)):
        if g != w:
            fail(f"{path}: {what}[{i}] = {g!r}, expected {w!r}")


def main(folder):
    expected = parse(os.path.join(folder, "expected.txt"))
    if set(expected) != {"particles.vtp", "contacts.vtp"}:
        fail(f"expected.txt describes {sorted(expected)}")
    checked = 0
    for name, exp in expected.items():
        path = os.path.join(folder, name)
        out = read(path)
        points, cells = exp["counts"]
        if out.GetNumberOfPoints() != points or out.GetNumberOfCells() != cells:
            fail(f"{path}: {out.GetNumberOfPoints()} points / {out.GetNumberOfCells()} cells, "
                 f"expected {points} / {cells}")
        for entry, (comps, vals) in exp.items():
            if entry == "counts":
                continue
            where, key = entry
            if where == "points":
                got = [c for i in range(points) for c in out.GetPoint(i)]
            elif where == "lines":
                if out.GetNumberOfLines() != cells:
                    fail(f"{path}: {out.GetNumberOfLines()} lines, expected {cells}")
                got = []
                for c in range(cells):
                    cell = out.GetCell(c)
                    if cell.GetCellType() != 3:
                        fail(f"{path}: cell {c} has type {cell.GetCellType()}, expected VTK_LINE")
                    got += [float(cell.GetPointId(k)) for k in range(cell.GetNumberOfPoints())]
            else:
                data = out.GetPointData() if where == "point" else out.GetCellData()
                a = data.GetArray(key)
                if a is None:
                    fail(f"{path}: no {where} array '{key}'")
                if a.GetNumberOfComponents() != comps:
                    fail(f"{path}: '{key}' has {a.GetNumberOfComponents()} components, expected {comps}")
                got = [c for i in range(a.GetNumberOfTuples()) for c in a.GetTuple(i)]
            compare(path, f"{where} {key}", got, vals)
            checked += len(vals)
    print(f"check_dem_vtk: {checked} values in particles.vtp and contacts.vtp match expected.txt")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: check_dem_vtk.py <folder>")
    main(sys.argv[1])
