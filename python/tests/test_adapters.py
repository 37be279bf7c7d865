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


@pytest.mark.parametrize("path", FIXTURES, ids=IDS)
def test_freud_packing_has_the_dump_readers_contacts(path):
    from granmod.freud import from_freud, neighbour_contacts, to_freud

    d = granmod.read_dump(path)
    box, points = to_freud(d)
    p = from_freud(box, points, d.radii, ids=d.ids)
    assert p.volume == pytest.approx(d.volume, rel=1e-12)
    cp, cd = granmod.contacts(p), granmod.contacts(d)
    assert id_pairs(p, cp.pairs) == id_pairs(d, cd.pairs)
    # The same branch vectors (the shift and the wrap move both ends alike).
    order_p = np.lexsort(cp.pairs.T[::-1])
    order_d = np.lexsort(cd.pairs.T[::-1])
    np.testing.assert_allclose(cp.branch[order_p], cd.branch[order_d], rtol=0, atol=1e-9)
    assert index_pairs(neighbour_contacts(box, points, d.radii)) == index_pairs(cp.pairs)
