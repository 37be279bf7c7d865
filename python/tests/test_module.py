"""The module itself: its version is the crate's, its computations release the GIL (two
threads analyse at once), and every public item has a docstring."""

from __future__ import annotations

import re
import threading
import time

import granmod
from conftest import HOOKE, KN, KS, REPO


def test_version_is_the_crates():
    cargo = (REPO / "python" / "Cargo.toml").read_text()
    assert granmod.__version__ == re.search(r'^version = "([^"]+)"', cargo, re.M).group(1)


def test_the_gil_is_released_during_an_analysis():
    """While one thread analyses (network row: seconds of work), another thread of this
    process keeps running Python: it counts far more iterations than a held GIL allows."""
    p = granmod.read_dump(HOOKE)
    done = threading.Event()
    ticks = []

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    granmod.analyze(p, kn=KN, ks=KS, estimates=("voigt", "network"))
    elapsed = time.perf_counter() - start
    done.set()
    t.join()
    during = [x for x in ticks if start <= x <= start + elapsed]
    # With the GIL held the counter would stop for the whole call; with it released it ticks
    # about once a millisecond (allow a loaded machine a factor of 20).
    assert elapsed > 0.05
    assert len(during) > elapsed / 0.001 / 20


def test_public_items_have_docstrings():
    for name in granmod.__all__:
        item = getattr(granmod, name)
        if name.startswith("__"):
            continue
        assert item.__doc__, name


def test_the_readmes_example_runs_and_prints_the_cli_table(cli):
    """The 'From Python' example of README.md, run as a new user pastes it (from the
    repository root), prints the moduli the command line's table prints."""
    import subprocess
    import sys

    text = (REPO / "README.md").read_text()
    start = text.index("```python", text.index("## From Python")) + len("```python\n")
    code = text[start : text.index("```", start)]
    assert len([l for l in code.splitlines() if l.strip()]) <= 10
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True).stdout
    table = cli("analyze", "fixtures/lmp_hooke_history/packing.dump.gz", "--kn", KN, "--ks", KS, "--quiet", "--no-progress").stdout
    cli_e = {l.split()[0]: float(l.split("E=")[1].split()[0]) for l in table.splitlines() if "E=" in l}
    for line in out.splitlines():
        name, e = line.split()[0], float(line.split("E = ")[1].split()[0])
        # Both print rounded values: 6 and 7 significant digits.
        assert abs(e - cli_e[name]) <= 6e-6 * abs(cli_e[name]), (name, e, cli_e[name])
    assert [l.split()[0] for l in out.splitlines()] == ["voigt", "best_fit", "piecewise", "network"]
