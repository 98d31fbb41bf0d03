#!/usr/bin/python3
"""Read back the output folder that tests/test_scene_output.cpp ([scene][output]) wrote
with scenes/output.hpp, with VTK's own readers: every file the four .pvd collections
list must read without a VTK message, the four lists must name the same snapshots at
the same times, and in each interface .vtp the nodal coupling forces must sum to the
walls' loads (1e-12 relative) and the line cells must join the interface nodes.
Usage: /usr/bin/python3 tests/check_scene_vtk.py <folder>. Exit 0 on success.
"""
import math
import os
import sys
import xml.etree.ElementTree as ET

try:
    from vtkmodules.vtkCommonCore import vtkLogger, vtkOutputWindow, vtkStringOutputWindow
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLUnstructuredGridReader
except ImportError as e:  # pragma: no cover - the project requires python3-vtk9
    sys.exit(f"check_scene_vtk: cannot import VTK ({e}); install python3-vtk9 and run with /usr/bin/python3")

_log = vtkStringOutputWindow()
vtkOutputWindow.SetInstance(_log)
vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_OFF)

SERIES = {"particles": "vtp", "contacts": "vtp", "zones": "vtu", "interface": "vtp"}
FIELDS = {
    "particles": (["radius", "velocity", "spin", "body"], []),
    "contacts": ([], ["force", "normal_force", "shear_force", "kind", "bonded"]),
    "zones": (["displacement", "velocity"], ["stress", "sigma_xy", "max_shear_stress"]),
    "interface": (["coupling_force", "node"], ["contact_force", "load", "contact_count", "wall"]),
}


def fail(msg):
    sys.exit(f"check_scene_vtk: {msg}")


def read(path, ext):
    if not os.path.isfile(path):
        fail(f"{path}: listed but missing")
    before = len(_log.GetOutput() or "")
    r = vtkXMLPolyDataReader() if ext == "vtp" else vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    log = [l for l in (_log.GetOutput() or "")[before:].splitlines() if l.strip()]
    if log or r.GetErrorCode() != 0:
        fail(f"{path}: VTK reported {' | '.join(log[:4]) or r.GetErrorCode()}")
    return r.GetOutput()


def vector_sum(array):
    sx = sy = scale = 0.0
    for i in range(array.GetNumberOfTuples()):
        x, y, _ = array.GetTuple3(i)
        sx, sy, scale = sx + x, sy + y, scale + math.hypot(x, y)
    return sx, sy, scale


def main(folder):
    lists = {}
    for name, ext in SERIES.items():
        pvd = os.path.join(folder, f"{name}.pvd")
        if not os.path.isfile(pvd):
            fail(f"{pvd}: missing")
        sets = ET.parse(pvd).getroot().findall("./Collection/DataSet")
        lists[name] = [(float(d.get("timestep")), d.get("file")) for d in sets]
        if not lists[name]:
            fail(f"{pvd}: lists no file")
        for i, (_, f) in enumerate(lists[name]):
            if f != f"{name}_{i:04d}.{ext}":
                fail(f"{pvd}: entry {i} is {f}, expected {name}_{i:04d}.{ext}")
    times = [t for t, _ in lists["particles"]]
    for name in SERIES:
        if [t for t, _ in lists[name]] != times:
            fail(f"{name}.pvd: times {[t for t, _ in lists[name]]} differ from particles.pvd's {times}")

    worst = 0.0
    for name, ext in SERIES.items():
        for t, f in lists[name]:
            data = read(os.path.join(folder, f), ext)
            if data.GetNumberOfPoints() == 0 or (data.GetNumberOfCells() == 0 and name != "contacts"):
                fail(f"{f}: {data.GetNumberOfPoints()} points, {data.GetNumberOfCells()} cells")
            point_names, cell_names = FIELDS[name]
            for n in point_names:
                if data.GetPointData().GetArray(n) is None:
                    fail(f"{f}: no point field '{n}'")
            for n in cell_names:
                if data.GetCellData().GetArray(n) is None:
                    fail(f"{f}: no cell field '{n}'")
            if name != "interface":
                continue
            if data.GetNumberOfLines() != data.GetNumberOfCells():
                fail(f"{f}: {data.GetNumberOfCells()} cells, of which {data.GetNumberOfLines()} lines")
            used = set()
            for c in range(data.GetNumberOfCells()):
                ids = data.GetCell(c).GetPointIds()
                used.update(ids.GetId(k) for k in range(ids.GetNumberOfIds()))
            if used != set(range(data.GetNumberOfPoints())):
                fail(f"{f}: the walls use points {sorted(used)}, not every interface node")
            nx, ny, _ = vector_sum(data.GetPointData().GetArray("coupling_force"))
            wx, wy, scale = vector_sum(data.GetCellData().GetArray("load"))
            if t == 0:  # the start state: no exchange yet, so nothing has reached the nodes (the walls may
                # already carry the loads of the first force pass)
                if (nx, ny) != (0.0, 0.0):
                    fail(f"{f}: before the first exchange the nodal coupling forces sum to ({nx:.17g}, {ny:.17g})")
                continue
            if scale == 0:  # no contact yet: nothing may reach the nodes either
                if (nx, ny) != (0.0, 0.0):
                    fail(f"{f}: no wall load, but the nodal coupling forces sum to ({nx:.17g}, {ny:.17g})")
                continue
            err = math.hypot(nx - wx, ny - wy) / scale
            worst = max(worst, err)
            if err > 1e-12:
                fail(f"{f}: nodal coupling forces sum to ({nx:.17g}, {ny:.17g}), the walls' loads to "
                     f"({wx:.17g}, {wy:.17g}): {err:.3g} relative")
    print(f"check_scene_vtk: {len(times)} snapshots of 4 series read back; interface nodal forces vs walls' loads "
          f"<= {worst:.2e} relative")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: check_scene_vtk.py <folder>")
    main(sys.argv[1])
