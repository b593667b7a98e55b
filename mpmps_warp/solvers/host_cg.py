"""Preconditioned conjugate gradients on the host (the ``scipy`` PPE solver), with inner products
that do not depend on the BLAS library or its thread count.

The iteration is that of ``scipy.sparse.linalg.cg`` (SciPy 1.12-1.17), step for step: stop when
the recursively updated residual ||r|| < atol, z = M r, rho = r . z, p = z + (rho / rho_prev) p,
q = A p, alpha = rho / (p . q), x += alpha p, r -= alpha q. Only the inner products and norms
differ: SciPy takes them from BLAS (``np.dot``, ``np.linalg.norm``), and OpenBLAS's threaded
ddot sums in an order that depends on the thread count, so a run's bytes depended on
``OMP_NUM_THREADS`` and on the machine's core count (the 3D regression case moved by 3e-17 m
between one and two threads), and a busy machine stalled its threads (a 3D dam break once took
1,131 s against 275 s on a quiet one). Here u . v is NumPy's pairwise sum of the products,
``np.add.reduce(u * v)``: one thread, a fixed order, the same bytes everywhere. The matrix is
SciPy CSR (its product is a sequential loop over rows) and the Jacobi preconditioner an
elementwise product, so the whole solve is reproducible.
"""

from __future__ import annotations

import numpy as np


def dot(u: np.ndarray, v: np.ndarray) -> float:
    """u . v as a pairwise sum of the elementwise products (no BLAS)."""
    return float(np.add.reduce(u * v))


def norm(u: np.ndarray) -> float:
    return float(np.sqrt(dot(u, u)))


def pcg(matvec, psolve, b: np.ndarray, x: np.ndarray, atol: float, maxiter: int,
        callback=None) -> tuple[np.ndarray, int]:
    """Solve A x = b from ``x`` (updated in place); ``matvec(v)`` = A v, ``psolve(r)`` = M r.
    Returns (x, 0) when ||r|| < atol, (x, maxiter) when the iterations ran out (SciPy's
    convention); ``callback(x)`` after every iteration."""
    r = b - matvec(x) if x.any() else b.copy()
    rho_prev, p = None, None
    for iteration in range(maxiter):
        if norm(r) < atol:
            return x, 0
        z = psolve(r)
        rho = dot(r, z)
        if iteration > 0:
            p *= rho / rho_prev
            p += z
        else:
            p = z.copy()
        q = matvec(p)
        alpha = rho / dot(p, q)
        x += alpha * p
        r -= alpha * q
        rho_prev = rho
        if callback:
            callback(x)
    return x, maxiter
