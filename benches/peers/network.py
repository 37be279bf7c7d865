"""The network solve as a Python user would write it, on exactly the system granmod solves:
scipy.sparse.linalg.cg (one call per strain column, rtol 1e-6, plain and with the diagonal as
preconditioner) and scipy.sparse.linalg.spsolve (SuperLU, all columns at once). Called by
network.sh with the directory written by the example `network_export`; prints one line per
solver with its time and the bulk and shear moduli of C = (K_ee - K_fe^T x) / V."""

import sys
import time

import numpy as np
import scipy
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def load(d):
    a = lambda n: np.load(f"{d}/{n}.npy")
    shape = tuple(a("kff_shape"))
    kff = sp.csc_matrix((a("kff_data"), a("kff_indices"), a("kff_indptr")), shape=shape).tocsr()
    return kff, a("kfe"), a("kee"), a("volume")[0], a("identity")


def moduli(kfe, kee, vol, delta, x):
    c = (kee - kfe.T @ x) / vol
    bulk = delta @ c @ delta / 9.0
    shear = (np.trace(c) - 3.0 * bulk) / 10.0
    return bulk, shear


def main():
    d = sys.argv[1]
    skip_direct = len(sys.argv) > 2 and sys.argv[2] == "no-spsolve"
    kff, kfe, kee, vol, delta = load(d)
    print(f"scipy {scipy.__version__}, numpy {np.__version__}; K_ff {kff.shape[0]} rows, {kff.nnz} entries")
    inv_diag = 1.0 / kff.diagonal()
    jacobi = spla.LinearOperator(kff.shape, matvec=lambda v: inv_diag * v)
    for name, m in (("cg", None), ("cg_jacobi", jacobi)):
        t = time.perf_counter()
        x = np.zeros_like(kfe)
        its = []
        for b in range(kfe.shape[1]):
            count = [0]
            cb = lambda _xk, c=count: c.__setitem__(0, c[0] + 1)
            x[:, b], info = spla.cg(kff, kfe[:, b], rtol=1e-6, maxiter=1_000_000, M=m, callback=cb)
            its.append(count[0])
        secs = time.perf_counter() - t
        bulk, shear = moduli(kfe, kee, vol, delta, x)
        print(f"scipy_{name} time_s {secs:.3f} B {bulk:.6e} G {shear:.6e} iterations {its}")
    if not skip_direct:
        t = time.perf_counter()
        x = spla.spsolve(kff.tocsc(), kfe)
        secs = time.perf_counter() - t
        bulk, shear = moduli(kfe, kee, vol, delta, x)
        print(f"scipy_spsolve time_s {secs:.3f} B {bulk:.6e} G {shear:.6e}")


if __name__ == "__main__":
    main()
