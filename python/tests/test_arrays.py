"""Packings from numpy arrays: the Voigt tensor of a packing built from arrays parsed here with
numpy equals the command line's on the dump itself to 1e-12, and malformed arrays raise
InputError."""

from __future__ import annotations

import gzip

import numpy as np
import pytest

import granmod
from conftest import HOOKE, KN, KS, TRICLINIC


def parse_lammps_dump(path):
    """One-frame LAMMPS text dump parsed with numpy alone: (box bounds + tilts, columns, rows)."""
    with gzip.open(path, "rt") as f:
        lines = f.read().splitlines()
    n = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: BOX BOUNDS"))
    bounds = np.array([[float(v) for v in lines[k + 1 + a].split()] for a in range(3)])
    header = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    columns = lines[header].split()[2:]
    data = np.array([[float(v) for v in l.split()] for l in lines[header + 1 : header + 1 + n]])
    return lines[k], bounds, columns, data


def lammps_cell(item, bounds):
    """Origin and edge rows of a LAMMPS box (the bounding box of a triclinic one converted to
    the cell, as the LAMMPS manual's "Triclinic boxes" section gives it)."""
    if "xy" not in item:
        lo, hi = bounds[:, 0], bounds[:, 1]
        return lo, np.diag(hi - lo)
    xy, xz, yz = bounds[:, 2]
    xlo = bounds[0, 0] - min(0.0, xy, xz, xy + xz)
    xhi = bounds[0, 1] - max(0.0, xy, xz, xy + xz)
    ylo = bounds[1, 0] - min(0.0, yz)
    yhi = bounds[1, 1] - max(0.0, yz)
    zlo, zhi = bounds[2, 0], bounds[2, 1]
    edges = np.array([[xhi - xlo, 0, 0], [xy, yhi - ylo, 0], [xz, yz, zhi - zlo]])
    return np.array([xlo, ylo, zlo]), edges


def packing_from_arrays(path):
    item, bounds, columns, data = parse_lammps_dump(path)
    col = {c: i for i, c in enumerate(columns)}
    origin, edges = lammps_cell(item, bounds)
    return granmod.Packing(
        data[:, [col["x"], col["y"], col["z"]]],
        data[:, col["radius"]],
        edges,
        origin=origin,
        ids=data[:, col["id"]].astype(np.int64),
        types=data[:, col["type"]].astype(np.int64),
    )


@pytest.mark.parametrize("path", [HOOKE, TRICLINIC], ids=["cubic", "triclinic"])
def test_voigt_from_arrays_equals_the_command_line(path, cli_json):
    p = packing_from_arrays(path)
    a = granmod.analyze(p, kn=KN, ks=KS, estimates=("voigt",))
    rec = cli_json(path, "--kn", KN, "--ks", KS, "--estimates", "voigt")
    ref = np.array(rec["estimates"]["voigt"]["components"]).reshape(3, 3, 3, 3)
    got = a["voigt"].raw
    assert got.shape == (3, 3, 3, 3)
    assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref))
    sym = np.array(rec["estimates"]["voigt"]["stiffness_symmetric_components"]).reshape(3, 3, 3, 3)
    assert np.max(np.abs(a["voigt"].tensor - sym)) <= 1e-12 * np.max(np.abs(sym))
    mandel = np.array(rec["estimates"]["voigt"]["stiffness_mandel"])
    assert np.max(np.abs(a["voigt"].mandel - mandel)) <= 1e-12 * np.max(np.abs(mandel))
    m = rec["estimates"]["voigt"]["moduli"]
    got_m = a["voigt"].moduli
    for ours, theirs in [(got_m.B, m["bulk"]), (got_m.G, m["shear"]), (got_m.E, m["youngs"]), (got_m.nu, m["poisson"])]:
        assert ours == pytest.approx(theirs, rel=1e-12)
    # The packing made from arrays is the one the dump reader makes.
    d = granmod.read_dump(path)
    np.testing.assert_array_equal(p.ids, d.ids)
    np.testing.assert_allclose(p.cell, d.cell, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(p.positions, d.positions)


def test_the_voigt_tensor_has_its_symmetries_and_mandel_form():
    """C_ijkl = C_klij = C_jikl for the symmetric stiffness; Mandel's (6, 6) is symmetric and
    its [0:3, 0:3] block is C_iijj."""
    a = granmod.analyze(granmod.read_dump(HOOKE), kn=KN, ks=KS, estimates=("voigt", "best_fit"))
    for name in ("voigt", "best_fit"):
        c = a[name].tensor
        np.testing.assert_allclose(c, c.transpose(2, 3, 0, 1), atol=1e-9 * abs(c).max())
        np.testing.assert_allclose(c, c.transpose(1, 0, 2, 3), atol=1e-9 * abs(c).max())
        m = a[name].mandel
        np.testing.assert_allclose(m, m.T, atol=1e-9 * abs(m).max())
        np.testing.assert_allclose(m[:3, :3], np.einsum("iijj->ij", c), rtol=1e-12)
    assert a["best_fit"].sum == "flexibility" and a["voigt"].sum == "stiffness"
    assert a["best_fit"].flexibility_mandel.shape == (6, 6)


def test_freud_style_cell_tuple_equals_the_matrix():
    """(Lx, Ly, Lz, xy, xz, yz) with freud's tilt factors is the cell whose edge rows are
    (Lx,0,0), (xy Ly, Ly, 0), (xz Lz, yz Lz, Lz), centred on the origin."""
    rng = np.random.default_rng(7)
    x = rng.uniform(-2, 2, size=(20, 3))
    r = np.full(20, 0.3)
    lx, ly, lz, xy, xz, yz = 4.0, 5.0, 6.0, 0.1, -0.2, 0.3
    a = granmod.Packing(x, r, (lx, ly, lz, xy, xz, yz))
    edges = np.array([[lx, 0, 0], [xy * ly, ly, 0], [xz * lz, yz * lz, lz]])
    b = granmod.Packing(x, r, edges, origin=-edges.sum(axis=0) / 2)
    np.testing.assert_array_equal(a.cell, b.cell)
    np.testing.assert_array_equal(a.origin, b.origin)
    assert a.volume == pytest.approx(lx * ly * lz, rel=1e-14)
    np.testing.assert_array_equal(granmod.contacts(a).pairs, granmod.contacts(b).pairs)


def test_two_dimensional_arrays():
    x = np.array([[0.5, 0.5], [1.5, 0.5]])
    p = granmod.Packing(x, [0.5, 0.5], np.diag([2.0, 3.0, 0.0]))
    assert p.dim == 2 and p.positions.shape == (2, 3)
    c = granmod.contacts(p)
    # Two disks of radius 1/2 at distance 1, and the periodic image at distance 1 too.
    assert len(c) == 2
    np.testing.assert_allclose(c.overlap, 0.0, atol=1e-15)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(positions=np.zeros((3, 4)), radii=[1, 1, 1], cell=np.eye(3)), "expected (N, 2 or 3)"),
        (dict(positions=np.zeros((2, 3)), radii=[1, 1, 1], cell=np.eye(3)), "radii: shape [3], expected (2)"),
        (dict(positions=[[0, 0, 0], [1, 1, 1]], radii=[1, -1], cell=np.eye(3) * 5), "is not positive"),
        (dict(positions=[[0, 0, 0], [1, 1, np.nan]], radii=[1, 1], cell=np.eye(3) * 5), "row 1 is not finite"),
        (dict(positions=[[0, 0, 0], [1, 1, 1]], radii=[1, 1], cell=np.eye(3) * 5, ids=[3, 3]), "id 3 appears twice"),
        (dict(positions=[[0, 0, 0], [1, 1, 1]], radii=[1, 1], cell=np.zeros((3, 3))), "degenerate"),
        (dict(positions=[[0, 0, 0]], radii=[1], cell=np.eye(2)), "expected a 3x3 matrix"),
    ],
)
def test_malformed_arrays_raise_input_error(kwargs, words):
    with pytest.raises(granmod.InputError, match=None) as e:
        granmod.Packing(**kwargs)
    assert words in str(e.value)
    assert isinstance(e.value, granmod.GranmodError) and isinstance(e.value, ValueError)
