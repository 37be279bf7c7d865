"""The OVITO and freud adapters against the real packages: a packing made from OVITO's
``DataCollection`` or from a freud ``Box`` and points has the contacts the dump reader's packing
has (the same set of particle-id pairs), and those are the touching pairs OVITO's and freud's
own neighbour searches find."""

from __future__ import annotations

import numpy as np
import pytest

import granmod
from conftest import HOOKE, KN, KS, TRICLINIC

FIXTURES = [HOOKE, TRICLINIC]
IDS = ["cubic", "triclinic"]


def id_pairs(packing, pairs) -> set:
    ids = np.asarray(packing.ids)
    return {tuple(sorted((int(ids[a]), int(ids[b])))) for a, b in np.asarray(pairs)}


def id_pairs_list(packing, pairs) -> list:
    ids = np.asarray(packing.ids)
    return [tuple(sorted((int(ids[a]), int(ids[b])))) for a, b in np.asarray(pairs)]


def index_pairs(pairs) -> set:
    return {tuple(map(int, p)) for p in np.asarray(pairs)}


@pytest.mark.parametrize("path", FIXTURES, ids=IDS)
def test_ovito_packing_has_the_dump_readers_contacts(path):
    import ovito.io as ovito_io

    from granmod.ovito import from_ovito, neighbour_contacts

    data = ovito_io.import_file(str(path)).compute()
    p = from_ovito(data)
    d = granmod.read_dump(path)
    assert len(p) == len(d) and p.timestep == d.timestep and p.periodic == d.periodic
    np.testing.assert_allclose(p.cell, d.cell, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p.origin, d.origin, rtol=0, atol=1e-12)
    cp, cd = granmod.contacts(p), granmod.contacts(d)
    assert len(cd) > 3000
    assert id_pairs(p, cp.pairs) == id_pairs(d, cd.pairs)
    # OVITO's own search of its own data finds the same touching pairs.
    assert index_pairs(neighbour_contacts(data)) == index_pairs(cp.pairs)
    # ... and the contacts from its pairs give the same Voigt tensor.
    given = granmod.contacts_from_pairs(p, neighbour_contacts(data), source="ovito")
    a = granmod.analyze(p, kn=KN, ks=KS, estimates="voigt", contacts=given)
    b = granmod.analyze(d, kn=KN, ks=KS, estimates="voigt")
    np.testing.assert_allclose(a["voigt"].raw, b["voigt"].raw, rtol=0, atol=1e-12 * abs(b["voigt"].raw).max())
    assert a.to_dict()["input"]["contacts_from"] == "ovito"


def write_dump(path, packing):
    """A LAMMPS text dump of a packing at full precision (the bounding box of a triclinic cell
    as LAMMPS writes it)."""
    (xlo, ylo, zlo) = map(float, packing.origin)
    a, b, c = np.asarray(packing.cell).tolist()
    xy, xz, yz = b[0], c[0], c[1]
    xhi, yhi, zhi = xlo + a[0], ylo + b[1], zlo + c[2]
    lines = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(packing)), "ITEM: BOX BOUNDS xy xz yz pp pp pp"]
    lines.append(f"{xlo + min(0, xy, xz, xy + xz)!r} {xhi + max(0, xy, xz, xy + xz)!r} {xy!r}")
    lines.append(f"{ylo + min(0, yz)!r} {yhi + max(0, yz)!r} {xz!r}")
    lines.append(f"{zlo!r} {zhi!r} {yz!r}")
    lines.append("ITEM: ATOMS id type x y z radius")
    for i, t, x, r in zip(packing.ids.tolist(), packing.types.tolist(), packing.positions.tolist(), packing.radii.tolist()):
        lines.append(f"{i} {t} {x[0]!r} {x[1]!r} {x[2]!r} {r!r}")
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("path", FIXTURES, ids=IDS)
def test_freud_packing_has_the_dump_readers_contacts(path, tmp_path):
    """freud keeps boxes and points in single precision, so the fixture is taken through freud
    (rounded to float32, shifted to freud's centred box) and written back as a dump: the dump
    reader's packing of that file and the adapter's packing of freud's data must then have the
    same contacts, and freud's own neighbour query must find them."""
    from granmod.freud import from_freud, neighbour_contacts, to_freud

    d = granmod.read_dump(path)
    box, points = to_freud(d)
    assert np.asarray(points).dtype == np.float32
    p = from_freud(box, points, d.radii, ids=d.ids)
    assert p.volume == pytest.approx(d.volume, rel=3e-7)
    dump = tmp_path / "through_freud.dump"
    write_dump(dump, p)
    r = granmod.read_dump(dump)
    np.testing.assert_allclose(r.cell, p.cell, rtol=0, atol=1e-13)
    cp, cr = granmod.contacts(p), granmod.contacts(r)
    assert len(cp) > 3000
    assert id_pairs(p, cp.pairs) == id_pairs(r, cr.pairs)
    # Against the original float64 dump, only pairs within float32 rounding of touching
    # (|overlap| < 1e-5 of a diameter of 1) may differ.
    cd = granmod.contacts(d)
    gap_d = {pq: o for pq, o in zip(id_pairs_list(d, cd.pairs), cd.overlap)}
    gap_p = {pq: o for pq, o in zip(id_pairs_list(p, cp.pairs), cp.overlap)}
    for pair in set(gap_d) ^ set(gap_p):
        assert abs(gap_d.get(pair, gap_p.get(pair))) < 1e-5, pair
    # freud's own query (single precision distances) finds the same touching pairs, up to
    # pairs within float32 resolution of touching.
    ref = index_pairs(neighbour_contacts(box, points, d.radii))
    ours = index_pairs(cp.pairs)
    overlap = {tuple(map(int, pq)): o for pq, o in zip(cp.pairs, cp.overlap)}
    for pair in ref ^ ours:
        assert pair not in overlap or abs(overlap[pair]) < 1e-5, pair
