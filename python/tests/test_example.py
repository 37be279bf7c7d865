"""The notebook-style example runs: it reads the fixture with OVITO, analyses it and plots E of
each estimate; the figure is a real PNG and the values it plots are granmod's for that packing
(read here through the dump reader instead of OVITO)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import granmod
from conftest import HOOKE, KN, REPO

EXAMPLE = REPO / "examples" / "python" / "ovito_moduli.py"


def test_the_example_plots_e_of_each_estimate(tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    png = tmp_path / "youngs_by_estimate.png"
    import matplotlib.image

    img = matplotlib.image.imread(png)
    assert img.shape[0] == 320 and img.shape[1] == 500
    # Something is drawn: the image is not one colour.
    assert img.reshape(-1, img.shape[-1]).std(axis=0).max() > 0.05
    plotted = json.loads((tmp_path / "youngs_by_estimate.json").read_text())
    a = granmod.analyze(granmod.read_dump(HOOKE), kn=KN, ks_ratio=2 / 7)
    assert list(plotted) == a.estimates == ["voigt", "best_fit", "piecewise", "network"]
    # OVITO's packing and the dump reader's agree to rounding; the piece-wise estimate
    # amplifies rounding by its local fabrics' condition numbers (up to ~1e17 on this packing,
    # README), so it is held to 1e-8, the others to 1e-12.
    for name, e in plotted.items():
        rel = 1e-8 if name == "piecewise" else 1e-12
        assert e == pytest.approx(a[name].moduli.E, rel=rel), name
