"""``Analysis.to_dict()`` is the record ``granmod analyze FILE --json`` prints for the same
options (built by the same function): equal key for key and number for number, the stage
timings aside (wall times differ between any two runs)."""

from __future__ import annotations

import numpy as np
import pytest

import granmod
from conftest import HOOKE, KN, KS, TRICLINIC


def without_timings(record: dict) -> dict:
    record = dict(record)
    timings = record.pop("timings_seconds")
    assert all(isinstance(t, float) and t >= 0 for t in timings.values())
    return record


def test_to_dict_equals_the_cli_record_with_every_estimate(cli_json):
    """Default estimates (voigt, best fit, piece-wise and the network response of these 2000
    spheres), the frame named by index."""
    a = granmod.analyze(granmod.read_dump(HOOKE, frame=0), kn=KN, ks=KS)
    rec = cli_json(HOOKE, "--frame", 0, "--kn", KN, "--ks", KS)
    ours = a.to_dict()
    assert set(ours["timings_seconds"]) == set(rec["timings_seconds"])
    assert without_timings(ours) == without_timings(rec)
    assert a.estimates == ["voigt", "best_fit", "piecewise", "network"]
    # The typed view reads the same numbers as the record.
    for name in a.estimates:
        m = rec["estimates"][name]["moduli"]
        assert a[name].moduli.E == m["youngs"] and a[name].moduli.nu == m["poisson"]


@pytest.mark.parametrize(
    "kwargs, flags",
    [
        (dict(ks_ratio=2 / 7, estimates=("voigt", "best_fit"), prestress=True),
         ["--ks-ratio", 2 / 7, "--estimates", "voigt,best-fit", "--prestress"]),
        (dict(ks=KS, estimates="piecewise", policies={"local_fabric": "exclude", "remove_rattlers": True}),
         ["--ks", KS, "--estimates", "piecewise", "--local-policy", "exclude", "--remove-rattlers"]),
        (dict(ks=KS, estimates=("voigt", "network"), network={"solver": "cg", "tol": 1e-9}),
         ["--ks", KS, "--estimates", "voigt,network", "--solver", "cg", "--tol", 1e-9]),
        (dict(ks=KS, estimates="voigt", periodic=(True, True, False), walls="free", rotations=False),
         ["--ks", KS, "--estimates", "voigt", "--periodic", "ppf", "--walls", "free", "--no-rotations"]),
    ],
    ids=["prestress", "policies", "cg", "slab"],
)
def test_keywords_are_the_scene_keys_the_flags_set(kwargs, flags, cli_json):
    a = granmod.analyze(granmod.read_dump(TRICLINIC), kn=KN, **kwargs)
    rec = cli_json(TRICLINIC, "--kn", KN, *flags)
    assert without_timings(a.to_dict()) == without_timings(rec)


def test_given_contacts_with_a_tolerance_are_the_cli_contact_tol(cli_json):
    p = granmod.read_dump(HOOKE)
    c = granmod.contacts(p, tol=1e-3)
    a = granmod.analyze(p, kn=KN, ks=KS, estimates=("voigt",), contacts=c)
    rec = cli_json(HOOKE, "--kn", KN, "--ks", KS, "--estimates", "voigt", "--contact-tol", 1e-3)
    assert without_timings(a.to_dict()) == without_timings(rec)
    assert a.contacts == len(c) > len(granmod.contacts(p))


def test_config_round_trips_through_its_tables_and_pickle():
    import pickle

    c = granmod.Config(kn=KN, ks=KS, estimates=("voigt", "network"), prestress=True, network="direct")
    t = c.to_dict()
    assert t["law"] == {"kind": "linear", "kn": KN, "ks": KS}
    assert t["effects"]["prestress"] is True and t["network"]["solver"] == "direct"
    assert t["estimates"] == {"voigt": True, "best_fit": False, "piecewise": False, "piecewise_energy": False, "network": True}
    assert granmod.Config.from_dict(t) == c
    assert pickle.loads(pickle.dumps(c)) == c
    p = granmod.read_dump(HOOKE)
    a = granmod.analyze(p, config=c)
    b = granmod.analyze(p, kn=KN, ks=KS, estimates=("voigt", "network"), prestress=True, network="direct")
    np.testing.assert_array_equal(a["network"].tensor, b["network"].tensor)


def test_per_particle_fields_are_arrays():
    p = granmod.read_dump(HOOKE)
    a = granmod.analyze(p, kn=KN, ks=KS, estimates=("voigt", "piecewise"), fields=True)
    f = a.fields
    z = f["coordination"]
    assert z.shape == (len(p),)
    # Each contact adds one to the coordination of both its particles.
    c = granmod.contacts(p)
    counts = np.bincount(c.pairs.ravel(), minlength=len(p))
    np.testing.assert_array_equal(z, counts)
    assert z.mean() == pytest.approx(a.coordination, rel=1e-12)
    assert f["local_volume"].sum() == pytest.approx(p.volume, rel=1e-9)
    assert granmod.analyze(p, kn=KN, ks=KS, estimates="voigt").fields == {}
