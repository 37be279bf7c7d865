"""Shared fixtures of the Python suite: the repository, its engine-written fixtures, and the
command-line binary (the reference the Python results are compared with).

The binary is found as ``$GRANMOD_BIN``, else in cargo's target directory
(``$CARGO_TARGET_DIR`` or ``<repo>/target``, debug then release); when it is in neither, it is
built with ``cargo build --bin granmod`` (what ``.ci/run``'s ``cargo test`` has already done).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
FIXTURES = REPO / "fixtures"
HOOKE = FIXTURES / "lmp_hooke_history" / "packing.dump.gz"
TRICLINIC = FIXTURES / "lmp_triclinic" / "packing.dump.gz"
TRAJECTORY = FIXTURES / "lmp_hooke_history" / "trajectory.dump.gz"
# The deck's contact stiffnesses (fixtures/lmp_hooke_history/in.lmp: kn 1e5, kt = 2/7 kn).
KN = 1e5
KS = 28571.428571428572


def _find_binary() -> Path:
    if os.environ.get("GRANMOD_BIN"):
        return Path(os.environ["GRANMOD_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("debug", "release"):
        exe = target / profile / "granmod"
        if exe.is_file():
            return exe
    cargo = shutil.which("cargo")
    if cargo is None:
        raise RuntimeError("no granmod binary: set GRANMOD_BIN or put cargo on PATH")
    subprocess.run([cargo, "build", "--bin", "granmod"], cwd=REPO, check=True)
    return target / "debug" / "granmod"


@pytest.fixture(scope="session")
def granmod_bin() -> Path:
    return _find_binary()


@pytest.fixture(scope="session")
def cli(granmod_bin):
    """Run the command line; return its completed process (text output)."""

    def run(*args, check=True):
        return subprocess.run(
            [str(granmod_bin), *map(str, args)],
            cwd=REPO,
            capture_output=True,
            text=True,
            check=check,
        )

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """The record of ``granmod analyze ... --json``."""

    def run(*args):
        return json.loads(cli("analyze", *args, "--json", "--no-progress").stdout)

    return run
