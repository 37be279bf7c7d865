"""The whole process at 10^6 spheres beside the tools users reach for, on one dump, in one run:

- granmod: `granmod analyze DUMP --estimates voigt,best-fit,piecewise --quiet` (parse, contacts,
  rattlers, three estimates), as a process;
- OVITO's Python module: `import_file` + `compute()` (parse), then `CreateBondsModifier` in
  pairwise mode with the cutoff r_a + r_b for every pair of particle types (bonds), timed apart
  inside the process, and the whole process (interpreter start and module import included);
- scipy's cKDTree and freud's AABBQuery: the contact step alone (parse excluded), from
  peers.py.

Every tool must find granmod's contacts (the count is asserted). Times are medians of REPEAT
runs, taken in turns (granmod, OVITO, granmod, OVITO, ...) so that a change in the machine's load
hits them alike; the load average is printed before and after. Called by whole.sh:

    python whole.py DUMP GRANMOD [BASELINE_GRANMOD]

BASELINE_GRANMOD, when given, is an older granmod binary timed the same way (before/after)."""

import os
import statistics
import subprocess
import sys
import time

import numpy as np

import peers

REPEAT = 3
LAW = ["--kn", "1e5", "--ks", "28571.428571428572"]

OVITO = r"""
import sys, time
t0 = time.perf_counter()
import numpy as np
from ovito.io import import_file
from ovito.modifiers import CreateBondsModifier
t1 = time.perf_counter()
pipeline = import_file(sys.argv[1])
data = pipeline.compute()
t2 = time.perf_counter()
types = np.asarray(data.particles.particle_types)
radii = np.asarray(data.particles["Radius"])
rmax = {int(t): float(radii[types == t].max()) for t in np.unique(types)}
bonds = CreateBondsModifier(mode=CreateBondsModifier.Mode.Pairwise)
for a in rmax:
    for b in rmax:
        if a <= b:
            bonds.set_pairwise_cutoff(a, b, rmax[a] + rmax[b])
pipeline.modifiers.append(bonds)
data = pipeline.compute()
t3 = time.perf_counter()
print(f"{t1 - t0} {t2 - t1} {t3 - t2} {data.particles.bonds.count}")
"""


def loadavg():
    return open("/proc/loadavg").read().split()[0]


def timed(cmd):
    """Wall time of a process, its standard output, and its CPU time (user + system, children)."""
    before = os.times()
    t = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    return wall, out, cpu


def main():
    dump, granmod = sys.argv[1], sys.argv[2]
    baseline = sys.argv[3] if len(sys.argv) > 3 else None
    print(f"load average before: {loadavg()}")
    runs = {"granmod": [], "ovito": [], "baseline": []}
    ovito_parts = []
    for _ in range(REPEAT):
        runs["granmod"].append(timed([granmod, "analyze", dump, *LAW, "--estimates", "voigt,best-fit,piecewise", "--quiet"]))
        w, out, cpu = timed([sys.executable, "-c", OVITO, dump])
        runs["ovito"].append((w, out, cpu))
        ovito_parts.append([float(x) for x in out.split()[:3]] + [int(out.split()[3])])
        if baseline:
            runs["baseline"].append(timed([baseline, "analyze", dump, *LAW, "--estimates", "voigt,best-fit,piecewise", "--quiet"]))
    med = {k: (statistics.median(r[0] for r in v), statistics.median(r[2] for r in v)) for k, v in runs.items() if v}
    imp, parse, bond = (statistics.median(p[i] for p in ovito_parts) for i in range(3))
    ovito_bonds = ovito_parts[0][3]

    x, r, box = peers.read_dump(dump)
    t_kd, (i, j, _) = peers.median_time(lambda: peers.ckdtree(x, r, box))
    t_fr, (fi, fj, _) = peers.median_time(lambda: peers.freud_query(x, r, box))
    print(f"load average after: {loadavg()}")
    print(f"{len(x)} spheres; pairs: OVITO {ovito_bonds}, scipy {len(i)}, freud {len(fi)}")

    g, gc = med["granmod"]
    o, oc = med["ovito"]
    print(f"granmod analyze, whole process: {g:.3f} s wall, {gc:.2f} s CPU (median of {REPEAT})")
    if baseline:
        b, bc = med["baseline"]
        print(f"baseline granmod analyze, whole process: {b:.3f} s wall, {bc:.2f} s CPU")
    print(f"OVITO whole process: {o:.3f} s wall, {oc:.2f} s CPU; import {imp:.3f} s, parse {parse:.3f} s, bonds {bond:.3f} s")
    print(f"scipy cKDTree contact step: {t_kd:.3f} s; freud AABBQuery contact step: {t_fr:.3f} s")
    print()
    print("| peer | what it does | time | peer / granmod whole process |")
    print("| --- | --- | --- | --- |")
    print(f"| granmod | `analyze`, voigt + best-fit + piecewise, whole process | {g:.3f} s | 1 |")
    if baseline:
        print(f"| granmod before | the same, baseline binary | {b:.3f} s | {b / g:.2f} |")
    print(f"| OVITO | whole process (import, parse, bonds) | {o:.3f} s | {o / g:.2f} |")
    print(f"| OVITO | parse + bonds inside the process | {parse + bond:.3f} s | {(parse + bond) / g:.2f} |")
    print(f"| OVITO | parse | {parse:.3f} s | {parse / g:.2f} |")
    print(f"| OVITO | `CreateBondsModifier` | {bond:.3f} s | {bond / g:.2f} |")
    print(f"| scipy | `cKDTree` contact step alone | {t_kd:.3f} s | {t_kd / g:.2f} |")
    print(f"| freud | `AABBQuery` contact step alone | {t_fr:.3f} s | {t_fr / g:.2f} |")
    assert ovito_bonds == len(i) == len(fi), "the tools disagree on the contacts"


if __name__ == "__main__":
    main()
