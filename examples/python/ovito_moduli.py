# %% [markdown]
# # The elastic moduli of a LAMMPS packing, from OVITO to granmod
#
# A notebook in the percent format (each `# %%` is a cell; Jupyter opens it with jupytext, VS
# Code and Spyder run it cell by cell, `python ovito_moduli.py` runs it whole). It reads a
# LAMMPS packing with OVITO, analyses it with granmod, and plots Young's modulus of each
# estimate. `python ovito_moduli.py OUT_DIR` writes the figure and a JSON summary there.

# %%
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed; in a notebook the figure shows inline anyway
import matplotlib.pyplot as plt
import ovito.io

import granmod
from granmod.ovito import from_ovito

repo = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")
dump = repo / "fixtures" / "lmp_hooke_history" / "packing.dump.gz"

# %% [markdown]
# OVITO reads the dump (any format it knows); `from_ovito` takes the positions, radii, cell
# and periodic flags of its `DataCollection`.

# %%
data = ovito.io.import_file(str(dump)).compute()
packing = from_ovito(data)
print(packing)

# %% [markdown]
# The contact law is the deck's: LAMMPS `gran/hooke/history` with `kn = 1e5` and
# `kt = 2/7 kn`. Every estimate: Voigt (eqn 26), best fit (eqn 30), piece-wise (eqn 32) and the
# exact response of the contact network.

# %%
analysis = granmod.analyze(packing, kn=1e5, ks_ratio=2 / 7)
for name in analysis.estimates:
    print(f"{name:>10}  {analysis[name].moduli}")

# %%
names = analysis.estimates
youngs = [analysis[n].moduli.E for n in names]
fig, ax = plt.subplots(figsize=(5, 3.2))
ax.bar(names, youngs, color="tab:blue")
ax.set_yscale("log")
ax.set_ylabel("Young's modulus E")
ax.set_title(f"{len(packing)} spheres, z = {analysis.coordination:.2f}")
fig.tight_layout()
figure = out / "youngs_by_estimate.png"
fig.savefig(figure, dpi=100)
(out / "youngs_by_estimate.json").write_text(json.dumps(dict(zip(names, youngs)), indent=1))
print(f"wrote {figure}")
