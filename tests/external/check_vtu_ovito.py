"""Read granmod's VTU with the VTK library (what ParaView runs on) and its per-particle LAMMPS
dump with OVITO's Python module, and compare every value with what granmod meant to write.

Usage: python check_vtu_ovito.py PARTICLES.vtu PARTICLES.dump EXPECTED.json
EXPECTED.json: {"ids": [...], "types": [...], "positions": [[x, y, z], ...], "radii": [...],
"fields": {"name": [...], ...}}. Exits non-zero with a message on the first difference.
Needs `pip install vtk ovito` (see tests/formats.rs, `external_readers_read_every_value`).
"""
import json
import sys

import numpy as np


def same(what, got, want):
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    if got.shape != want.shape:
        sys.exit(f"{what}: shape {got.shape} != {want.shape}")
    # Written in the shortest form that reads back exactly: equal, not close.
    bad = ~((got == want) | (np.isnan(got) & np.isnan(want)))
    if bad.any():
        k = int(np.argmax(bad.ravel()))
        sys.exit(f"{what}: value {k} is {got.ravel()[k]!r}, expected {want.ravel()[k]!r}")


def check_vtu(path, exp):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        sys.exit(f"{path}: VTK reader error {r.GetErrorCode()}")
    grid = r.GetOutput()
    n = len(exp["ids"])
    if grid.GetNumberOfPoints() != n or grid.GetNumberOfCells() != n:
        sys.exit(f"{path}: {grid.GetNumberOfPoints()} points, {grid.GetNumberOfCells()} cells, expected {n}")
    same("vtu points", vtk_to_numpy(grid.GetPoints().GetData()), exp["positions"])
    if any(grid.GetCellType(i) != vtk.VTK_VERTEX for i in range(n)):
        sys.exit(f"{path}: a cell is not a vertex")
    pd = grid.GetPointData()
    same("vtu id", vtk_to_numpy(pd.GetArray("id")), exp["ids"])
    same("vtu type", vtk_to_numpy(pd.GetArray("type")), exp["types"])
    same("vtu radius", vtk_to_numpy(pd.GetArray("radius")), exp["radii"])
    for name, values in exp["fields"].items():
        a = pd.GetArray(name)
        if a is None:
            sys.exit(f"{path}: no array {name}")
        same(f"vtu {name}", vtk_to_numpy(a), values)
    print(f"vtk {vtk.vtkVersion.GetVTKVersion()}: {path}: {n} points, {3 + len(exp['fields'])} arrays equal")


def check_dump(path, exp):
    import ovito
    from ovito.io import import_file

    data = import_file(path).compute()
    p = data.particles
    n = len(exp["ids"])
    if p.count != n:
        sys.exit(f"{path}: OVITO reads {p.count} particles, expected {n}")
    same("dump id", p["Particle Identifier"], exp["ids"])
    same("dump type", p["Particle Type"], exp["types"])
    same("dump position", p["Position"], exp["positions"])
    same("dump radius", p["Radius"], exp["radii"])
    for name, values in exp["fields"].items():
        if name not in p:
            sys.exit(f"{path}: OVITO has no property {name} (has {list(p.keys())})")
        same(f"dump {name}", p[name], values)
    print(f"ovito {ovito.version_string}: {path}: {n} particles, {4 + len(exp['fields'])} properties equal")


def main():
    vtu, dump, expected = sys.argv[1:4]
    with open(expected) as f:
        exp = json.load(f)
    exp["fields"] = {k: [np.nan if v is None else v for v in vals] for k, vals in exp["fields"].items()}
    check_vtu(vtu, exp)
    check_dump(dump, exp)


if __name__ == "__main__":
    main()
