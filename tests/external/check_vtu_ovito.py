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


def same(what, got, want, ulps=0):
    """Equal (`ulps` = 0: granmod writes the shortest form that reads back exactly), or within
    `ulps` units in the last place for a reader whose float parsing is not correctly rounded.
    Returns how many values differ at all."""
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    if got.shape != want.shape:
        sys.exit(f"{what}: shape {got.shape} != {want.shape}")
    nan = np.isnan(got) & np.isnan(want)
    off = ~((got == want) | nan)
    bad = off & ~(np.abs(got - want) <= ulps * np.spacing(np.abs(want)))
    if bad.any():
        k = int(np.argmax(bad.ravel()))
        sys.exit(f"{what}: value {k} is {got.ravel()[k]!r}, expected {want.ravel()[k]!r}")
    return int(off.sum())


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


def dump_columns(path):
    """The columns of a one-frame LAMMPS dump, parsed with Python's correctly rounded float()."""
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    names = lines[k].split()[2:]
    rows = [[float(t) for t in l.split()] for l in lines[k + 1:] if l.strip()]
    return {n: np.array([r[j] for r in rows]) for j, n in enumerate(names)}


def check_dump(path, exp):
    import ovito
    from ovito.io import import_file

    # The text itself: every value exact.
    cols = dump_columns(path)
    same("dump text id", cols["id"], exp["ids"])
    same("dump text position", np.stack([cols["x"], cols["y"], cols["z"]], axis=1), exp["positions"])
    same("dump text radius", cols["radius"], exp["radii"])
    for name, values in exp["fields"].items():
        same(f"dump text {name}", cols[name], values)
    # OVITO: its float parser is not correctly rounded (seen: 1 ulp off on some values), so
    # floats within 1 ulp; integers exact.
    data = import_file(path).compute()
    p = data.particles
    n = len(exp["ids"])
    if p.count != n:
        sys.exit(f"{path}: OVITO reads {p.count} particles, expected {n}")
    same("ovito id", p["Particle Identifier"], exp["ids"])
    same("ovito type", p["Particle Type"], exp["types"])
    off = same("ovito position", p["Position"], exp["positions"], ulps=1)
    off += same("ovito radius", p["Radius"], exp["radii"], ulps=1)
    total = 4 * n
    for name, values in exp["fields"].items():
        # OVITO maps some column names to its standard properties (`coordination`).
        prop = next((q for q in (name, name.capitalize()) if q in p), None)
        if prop is None:
            sys.exit(f"{path}: OVITO has no property {name} (has {list(p.keys())})")
        off += same(f"ovito {name}", p[prop], values, ulps=1)
        total += n
    print(f"ovito {ovito.version_string}: {path}: {n} particles, {4 + len(exp['fields'])} properties; "
          f"{off} of {total} float values 1 ulp off (OVITO's parser), the rest equal; the text exact")


def main():
    vtu, dump, expected = sys.argv[1:4]
    with open(expected) as f:
        exp = json.load(f)
    exp["fields"] = {k: [np.nan if v is None else v for v in vals] for k, vals in exp["fields"].items()}
    check_vtu(vtu, exp)
    check_dump(dump, exp)


if __name__ == "__main__":
    main()
