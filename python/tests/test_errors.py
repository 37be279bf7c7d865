"""Errors are Python exceptions with the command line's messages: a bad dump raises DumpError
naming its file and line, a bad configuration ConfigError with the message a scene file gets;
nothing panics across the boundary."""

from __future__ import annotations

import pytest

import granmod
from conftest import HOOKE, KN, KS, REPO

BAD = REPO / "tests" / "bad_inputs"


def cli_error(cli, *args) -> str:
    r = cli(*args, check=False)
    assert r.returncode != 0
    return r.stderr


@pytest.mark.parametrize(
    "name", ["not_a_number.dump", "duplicate_id.dump", "count_too_high.dump", "negative_radius.dump", "corrupt.dump.gz", "missing_radius.dump"]
)
def test_a_bad_dump_raises_dump_error_with_the_cli_message(name, cli):
    path = BAD / name
    with pytest.raises(granmod.DumpError) as e:
        granmod.read_dump(path)
    err = e.value
    assert err.file == str(path)
    assert isinstance(err.line, int)
    assert str(err).startswith(f"{path}:{err.line}: ")
    # The command line prints the same sentence.
    assert str(err) in cli_error(cli, "contacts", path)


def test_a_missing_file_raises_dump_error():
    with pytest.raises(granmod.DumpError) as e:
        granmod.read_dump(REPO / "no such file.dump")
    assert e.value.file.endswith("no such file.dump") and e.value.line is None


def scene_message(cli, tmp_path, tables: str) -> str:
    """The message of `granmod run` on a scene with these tables, after its `file:line: scene: `."""
    scene = tmp_path / "s.toml"
    scene.write_text(f'[input]\ndump = "{HOOKE}"\n\n[law]\nkind = "linear"\nkn = 1e5\nks = 2e4\n\n{tables}\n')
    err = cli_error(cli, "run", scene)
    return err.split("scene: ", 1)[1].strip()


@pytest.mark.parametrize(
    "kwargs, tables",
    [
        (dict(prestres=True), "[effects]\nprestres = true"),
        (dict(prestress="yes"), '[effects]\nprestress = "yes"'),
        (dict(walls="sticky"), '[effects]\nwalls = "sticky"'),
        (dict(estimates={"voigt": True, "exact": True}), "[estimates]\nvoigt = true\nexact = true"),
        (dict(policies={"local_fabric": "invert"}), '[policies]\nlocal_fabric = "invert"'),
        (dict(network={"solver": "cg", "tol": 2.0}), '[network]\nsolver = "cg"\ntol = 2.0'),
    ],
    ids=["unknown-key", "wrong-type", "unknown-value", "unknown-estimate-key", "bad-policy", "bad-tol"],
)
def test_a_bad_keyword_raises_config_error_with_the_scene_message(kwargs, tables, cli, tmp_path):
    p = granmod.read_dump(HOOKE)
    with pytest.raises(granmod.ConfigError) as e:
        granmod.analyze(p, kn=1e5, ks=2e4, **kwargs)
    assert str(e.value) == scene_message(cli, tmp_path, tables)


def test_law_errors_are_the_scenes():
    with pytest.raises(granmod.ConfigError, match="law \\(kind = linear\\): needs exactly one of ks and ks_ratio"):
        granmod.Config(kn=KN)
    with pytest.raises(granmod.ConfigError, match="law \\(kind = hertz-lammps\\): needs kn and kt"):
        granmod.Config(law="hertz-lammps", kn=KN)
    with pytest.raises(granmod.ConfigError, match="`kn` given both"):
        granmod.Config(law={"kind": "linear", "kn": 1.0, "ks": 1.0}, kn=2.0)
    with pytest.raises(granmod.ConfigError, match="unknown estimate `exact-ish`"):
        granmod.Config(kn=KN, ks=KS, estimates=("voigt", "exact-ish"))
    with pytest.raises(granmod.ConfigError, match="either config= or"):
        granmod.analyze(granmod.read_dump(HOOKE), kn=KN, config=granmod.Config(kn=KN, ks=KS))


def test_frame_errors():
    with pytest.raises(granmod.DumpError, match="frame"):
        granmod.read_dump(HOOKE, frame=5)
    with pytest.raises(granmod.ConfigError, match="reads one frame"):
        granmod.read_dump(HOOKE, frame="all")
    with pytest.raises(granmod.ConfigError, match="frame selection `lastish`"):
        granmod.read_dump(HOOKE, frame="lastish")
    with pytest.raises(KeyError, match="no estimate `network`"):
        granmod.analyze(granmod.read_dump(HOOKE), kn=KN, ks=KS, estimates="voigt")["network"]


def test_contacts_of_another_packing_are_an_input_error():
    small = granmod.Packing([[0, 0, 0], [1, 0, 0]], [0.5, 0.5], 4 * __import__("numpy").eye(3))
    c = granmod.contacts_from_pairs(small, [[0, 1]])
    with pytest.raises(granmod.InputError, match="contacts of a packing of 2 particles"):
        granmod.analyze(granmod.read_dump(HOOKE), kn=KN, ks=KS, contacts=c)
    with pytest.raises(granmod.InputError, match="beyond"):
        granmod.contacts_from_pairs(small, [[0, 2]])
    with pytest.raises(granmod.InputError, match="tolerance"):
        granmod.contacts(small, tol=-1.0)
