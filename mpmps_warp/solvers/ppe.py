"""Pressure Poisson equation: assembly into a ``warp.sparse`` matrix and its solution.

The system (method.md Eq. 11, with the standard compressibility regularisation)

    sum_j a_ij (p_i - p_j) + rho kappa / dt^2 p_i = rho / dt^2 (n*_i - n0) / n0,
    a_ij = 2d / (lambda n0) w(r_ij)

or, with ``numerics.source_term = "mixed"``, the right-hand side of Tanaka & Masunaga (2010):
gamma rho / dt^2 (n*_i - n0) / n0 - rho / dt <div u*>_i (gamma = ``numerics.source_relaxation``)

is symmetric positive definite: the negated MPS Laplacian with Dirichlet rows (p = 0) for
free-surface particles. It is stored as a *padded* CSR matrix (``warp.sparse.bsr_zeros`` with a
uniform ``row_capacity``): row i owns slots ``[i K, i K + row_counts[i])``, so the assembly kernel
writes its rows in place, with no sort, no prefix sum and no host round trip except the one read of
the largest row count that guards the capacity.

Solvers (``numerics.ppe_solver``):

- ``warp``: ``warp.optim.linear.cg`` with a Jacobi (diagonal) preconditioner, on the matrix's device;
- ``scipy``: ``scipy.sparse.linalg.cg`` with the same preconditioner on the same arrays copied to
  the host as CSR. Warp's CG on the CPU device runs single-threaded tile reductions and is far
  slower (see ``tools/bench_ppe.py``), so ``auto`` picks ``warp`` on CUDA and ``scipy`` on the CPU.

Both warm-start from the previous pressure and stop at ||b - A p|| <= tol ||b||.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp
import warp.sparse as wps

SOLVERS = ("warp", "scipy")


def resolve_solver(name: str, device) -> str:
    if name == "auto":
        return "warp" if wp.get_device(device).is_cuda else "scipy"
    if name not in SOLVERS:
        raise ValueError(f"unknown PPE solver {name!r}; use one of auto, {', '.join(SOLVERS)}")
    return name


@dataclass
class SolveInfo:
    iterations: int
    residual: float  # relative residual ||b - A p|| / ||b|| reported by the solver
    converged: bool


class PressureSystem:
    """A padded-CSR PPE matrix and right-hand side, re-assembled every step."""

    def __init__(self, n_rows: int, row_capacity: int, scalar, device):
        self.n_rows = int(n_rows)
        self.scalar = scalar
        self.device = wp.get_device(device)
        self.rhs = wp.zeros(self.n_rows, dtype=scalar, device=self.device)
        self.max_row_count = wp.zeros(1, dtype=int, device=self.device)
        self._allocate(row_capacity)

    def _allocate(self, row_capacity: int) -> None:
        self.row_capacity = int(row_capacity)
        self.matrix = wps.bsr_zeros(self.n_rows, self.n_rows, self.scalar, device=self.device,
                                    row_capacity=self.row_capacity)

    def assemble(self, kernels, grid_id, x, v, n, free_surface, rho, *, n0, lap_coef, re, dt,
                 compressibility, density_weight=1.0, divergence_weight=0.0, re_div=0.0,
                 div_coef=0.0) -> int:
        """Fill A and b from the particles' predicted state. Grows the row capacity if needed.

        Returns the largest row length (entries incl. the diagonal) of this step's matrix.
        """
        s = self.scalar
        for _ in range(4):
            self.max_row_count.zero_()
            wp.launch(kernels.assemble_ppe, dim=self.n_rows, device=self.device,
                      inputs=[grid_id, x, v, n, free_surface, rho, self.n_rows, s(re),
                              s(lap_coef), s(n0), s(1.0 / (dt * dt)), s(compressibility),
                              s(density_weight), s(divergence_weight), s(re_div), s(div_coef),
                              self.row_capacity],
                      outputs=[self.matrix.columns, self.matrix.values, self.matrix.row_counts,
                               self.rhs, self.max_row_count])
            longest = int(self.max_row_count.numpy()[0])
            if longest <= self.row_capacity:
                return longest
            self._allocate(int(longest * 1.25) + 1)
        raise RuntimeError(f"PPE row capacity could not be grown to {longest}")

    # ------------------------------------------------------------------ host views
    def to_scipy(self):
        """The assembled matrix as a ``scipy.sparse.csr_matrix`` (host copy) and b."""
        import scipy.sparse as sp

        counts = self.matrix.row_counts.numpy()[: self.n_rows]
        k = self.row_capacity
        cols = self.matrix.columns.numpy()[: self.n_rows * k].reshape(self.n_rows, k)
        vals = self.matrix.values.numpy()[: self.n_rows * k].reshape(self.n_rows, k)
        mask = np.arange(k)[None, :] < counts[:, None]
        indptr = np.zeros(self.n_rows + 1, dtype=np.int64)
        np.cumsum(counts, out=indptr[1:])
        a = sp.csr_matrix((vals[mask].astype(np.float64), cols[mask], indptr),
                          shape=(self.n_rows, self.n_rows))
        return a, self.rhs.numpy().astype(np.float64)

    # ------------------------------------------------------------------ solve
    def solve(self, p: wp.array, solver: str, tol: float, maxiter: int) -> SolveInfo:
        """Solve A p = b in place, warm-started from the values in ``p``."""
        if solver == "warp":
            return self._solve_warp(p, tol, maxiter)
        if solver == "scipy":
            return self._solve_scipy(p, tol, maxiter)
        raise ValueError(f"unknown PPE solver {solver!r}")

    def _solve_warp(self, p, tol, maxiter) -> SolveInfo:
        from warp.optim.linear import cg, preconditioner

        m = preconditioner(self.matrix, "diag")
        iters, residual, atol = cg(self.matrix, self.rhs, p, tol=tol, atol=0.0, maxiter=maxiter,
                                   M=m, check_every=10, use_cuda_graph=True)
        iters, residual, atol = int(iters), float(residual), float(atol)
        bnorm = atol / tol if tol > 0 else 0.0
        if bnorm == 0.0:
            return SolveInfo(iters, 0.0, True)
        return SolveInfo(iters, residual / bnorm, residual <= atol * (1 + 1e-6))

    def _solve_scipy(self, p, tol, maxiter) -> SolveInfo:
        import scipy.sparse as sp
        from scipy.sparse.linalg import cg

        a, b = self.to_scipy()
        bnorm = float(np.linalg.norm(b))
        if bnorm == 0.0:
            p.zero_()
            return SolveInfo(0, 0.0, True)
        x0 = p.numpy().astype(np.float64)
        m = sp.diags(1.0 / a.diagonal())
        count = [0]

        def _count(_):
            count[0] += 1

        x, info = cg(a, b, x0=x0, rtol=tol, atol=0.0, maxiter=maxiter, M=m, callback=_count)
        residual = float(np.linalg.norm(b - a @ x)) / bnorm
        wp.copy(p, wp.array(x, dtype=self.scalar, device=self.device))
        return SolveInfo(count[0], residual, info == 0)
