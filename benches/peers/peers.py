"""Contact detection and the Voigt sum with the tools users reach for today, timed on the same
dump as granmod: scipy's cKDTree (periodic `boxsize`), freud's AABBQuery, and a
numpy einsum for the tensor sum. Called by run.sh with the dump and granmod's release example
`large_pipeline`, whose stage times (contacts, voigt) are the granmod side.

Each peer finds candidate pairs within 2 r_max (+1e-9) and keeps those with
|l| <= r_a + r_b in float64 (minimum image), which is granmod's contact test with tolerance 0;
the contact counts must agree, or the script fails. Times are medians of REPEAT runs."""

import re
import statistics
import subprocess
import sys
import time

import numpy as np
import freud
from scipy.spatial import cKDTree

REPEAT = 3


def read_dump(path):
    """The positions, radii and the orthogonal periodic box of a granmod-written dump."""
    with open(path) as f:
        lines = [next(f) for _ in range(9)]
        cols = lines[8].split()[2:]
        lo_hi = [tuple(map(float, lines[5 + k].split()[:2])) for k in range(3)]
        data = np.loadtxt(f, usecols=[cols.index(c) for c in ("x", "y", "z", "radius")])
    lo = np.array([a for a, _ in lo_hi])
    box = np.array([b - a for a, b in lo_hi])
    x = np.mod(data[:, :3] - lo, box)
    return x, data[:, 3].copy(), box


def median_time(fn):
    times, out = [], None
    for _ in range(REPEAT):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def exact(x, r, box, i, j):
    """Keep the candidate pairs that touch (float64, minimum image); return i, j, l."""
    keep = i < j
    i, j = i[keep], j[keep]
    l = x[j] - x[i]
    l -= box * np.round(l / box)
    d = np.sqrt(np.einsum("ci,ci->c", l, l))
    touch = d <= r[i] + r[j]
    return i[touch], j[touch], l[touch]


def ckdtree(x, r, box):
    tree = cKDTree(x, boxsize=box)
    pairs = tree.query_pairs(2 * r.max() + 1e-9, output_type="ndarray")
    return exact(x, r, box, pairs[:, 0], pairs[:, 1])


def freud_query(x, r, box):
    fbox = freud.box.Box(*box)
    pts = (x - box / 2).astype(np.float32)
    # freud works in float32 (an ulp of 7.6e-6 at a coordinate of 100): a margin of 1e-4 of
    # the cutoff, then the float64 test.
    rmax = 2 * r.max() * (1 + 1e-4)
    nq = freud.locality.AABBQuery(fbox, pts)
    nl = nq.query(pts, dict(r_max=rmax, exclude_ii=True)).toNeighborList()
    return exact(x, r, box, nl.query_point_indices.astype(np.int64), nl.point_indices.astype(np.int64))


def voigt_numpy(l, kn, ks, volume):
    """C_ijkl = (1/V) sum_c l_i K_jk l_l, K = kn n n + ks (I - n n), as users write it."""
    n = l / np.linalg.norm(l, axis=1)[:, None]
    k = ks * np.eye(3)[None] + (kn - ks) * np.einsum("cj,ck->cjk", n, n)
    return np.einsum("ci,cjk,cl->ijkl", l, k, l, optimize=True) / volume


def granmod(example, dump):
    """Median stage times of granmod's large_pipeline over REPEAT runs, its contact count and
    its Voigt bulk modulus."""
    runs = []
    for _ in range(REPEAT):
        out = subprocess.run([example, dump], check=True, capture_output=True, text=True).stdout
        stage = {m[0]: (float(m[1]), m[2]) for m in re.findall(r"^(\w+)\s+([\d.]+) s\s+cpu\s+[\d.]+ s\s+peak RSS.*?B/particle\)\s*(.*)$", out, re.M)}
        runs.append(stage)
    return {
        "contacts_s": statistics.median(s["contacts"][0] for s in runs),
        "voigt_s": statistics.median(s["voigt"][0] for s in runs),
        "contacts": int(runs[0]["contacts"][1].split()[0]),
        "voigt_bulk": float(runs[0]["voigt"][1].split("= ")[1]),
    }


def main():
    dump, example = sys.argv[1], sys.argv[2]
    g = granmod(example, dump)
    print(f"granmod (large_pipeline, median of {REPEAT}): contacts {g['contacts_s']:.4f} s, Voigt {g['voigt_s']:.4f} s")
    x, r, box = read_dump(dump)
    kn, ks = 1e5, 1e5 * 2 / 7
    rows = []
    counts = {}
    for name, fn in [
        ("scipy cKDTree (boxsize)", lambda: ckdtree(x, r, box)),
        ("freud AABBQuery", lambda: freud_query(x, r, box)),
    ]:
        t, (i, j, l) = median_time(fn)
        counts[name] = len(i)
        rows.append((f"contacts: {name}", t, g["contacts_s"]))
        print(f"{name}: {t:.4f} s")
    t, c = median_time(lambda: voigt_numpy(l, kn, ks, box.prod()))
    rows.append(("Voigt sum: numpy einsum", t, g["voigt_s"]))
    print(f"numpy einsum Voigt: {t:.4f} s")
    bulk = sum(c[i, i, j, j] for i in range(3) for j in range(3)) / 9
    print(f"{len(x)} spheres; contacts: granmod {g['contacts']}, " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    print(f"Voigt bulk modulus: granmod {g['voigt_bulk']:.10e}, numpy {bulk:.10e}")
    assert all(v == g["contacts"] for v in counts.values()), "contact counts differ"
    assert abs(bulk - g["voigt_bulk"]) <= 1e-9 * abs(bulk), "Voigt moduli differ"
    print()
    print(f"| stage | peer | time peer / time granmod |")
    print(f"| --- | --- | --- |")
    for name, t, tg in rows:
        stage, peer = name.split(": ")
        print(f"| {stage} | {peer} | {t / tg:.1f} |")


if __name__ == "__main__":
    main()
