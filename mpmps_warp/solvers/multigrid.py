"""Cell-aggregation multigrid V-cycle: the ``multigrid`` preconditioner of the PPE's conjugate
gradient (``numerics.ppe_preconditioner``), rebuilt from every step's matrix on the device.

Method (an unsmoothed-aggregation algebraic multigrid whose aggregates are background cells, the
bucket-based multigrid of Soedersten, Matsunaga & Koshizuka 2019, cf. Osaki, Morikawa & Asai
2023 for cell aggregation of particle PPEs):

- **Aggregates.** Level 1 cuts the domain box into cubic cells of edge h_1 = 1.05 r_e (r_e: the
  Laplacian radius); every PPE row that is not a free-surface (Dirichlet) row belongs to the
  aggregate of the cell holding its particle. Level l > 1 merges 2^d cells of level l - 1 (edge
  h_l = 2^(l-1) h_1). Only occupied cells become coarse rows (numbered in cell order after a
  stable radix sort). Dirichlet rows have no aggregate (a zero row of P): the smoother alone
  solves them (A_ii = 1).
- **Prolongation** piecewise constant: (P e)_i = e_agg(i). **Coarse operators** Galerkin,
  A_{l+1} = P^T A_l P, i.e. (A_c)_ab = sum_{i in a} sum_{j in b} (A_l)_ij. Because h_1 > r_e, a
  row couples only to the 3^d cells around its own (offsets -1, 0, 1 per axis), at every level;
  the coarse rows are stored in 3^d slots indexed by that offset and compacted.
- **Smoother**: one damped Jacobi sweep, x <- x + omega D^-1 (b - A x), omega = 0.8, before and
  after the coarse correction (pre-smoothing from x = 0: x = omega D^-1 b).
- **Over-correction**: the coarse correction is added with weight w = 1.5, x <- x + w P e_c
  (piecewise-constant aggregates under-estimate smooth errors; Blaheta 1986, Vanek, Mandel &
  Brezina 1996 use the same scaling). 2D dam break at l0 = 2.5 mm: 17 -> 11 CG iterations.
- **Coarsest level**: the level whose cell lattice has at most ``coarsest`` (64) cells, solved
  exactly: a dense Cholesky factorisation and inverse, rebuilt every step.
- **Additive form** (``multigrid_additive``): M = D^-1 + P B_c P^T, B_c the V-cycle above from
  level 1 (a two-level additive Schwarz / BPX-type combination of Jacobi and the coarse space):
  no fine-level smoothing, so one pass over the PPE matrix per CG iteration (the CG's own
  product), as with Jacobi; more iterations than the V-cycle (26 against 15 on the 2D dam-break
  matrix at l0 = 2.5 mm, 19 against 12 in 3D at l0 = 1 cm; Jacobi 167 and 37).

Why it is a valid CG preconditioner (symmetric positive definite). A is a weakly diagonally
dominant symmetric M-matrix (kernels/assembly.py: A_ii = sum_j a_ij + rho kappa / dt^2 >=
sum_j |A_ij|), and so is every Galerkin level (sums of non-positive couplings, row sums of A_c
are sums of row sums of A), so by Gershgorin lambda_max(D^-1 A) <= 2 at every level. With
omega < 1 the Jacobi smoother R = omega D^-1 is convergent in the A-norm (2 D / omega - A is
SPD). The V-cycle with the same symmetric sweep before and after the coarse correction is

    B = R + R - R A R + (I - R A) w P B_c P^T (I - A R),

where R + R - R A R = R (2 R^-1 - A) R is SPD and the second term is positive semi-definite for
any w > 0 and SPD B_c (B_c: the next level's V-cycle, by induction; the coarsest one is the exact
inverse); so B is symmetric positive definite (e.g. Vassilevski 2008, "Multilevel Block
Factorization Preconditioners", ch. 5); so is the additive form (D^-1 SPD plus a positive
semi-definite term). A cell that overflows a level's capacity is dropped (its rows keep
agg = -1, a zero row of P), which keeps B SPD; a coupling farther than the next cell (none from
the r_e-radius PPE rows) would be left out of A_c on both sides and counted, which keeps A_c a
diagonally dominant symmetric M-matrix. The argument needs the PPE matrix to be such an
M-matrix (non-negative Laplacian weights); tests/test_multigrid.py checks symmetry and positive
eigenvalues of the assembled V-cycle.

Execution. Every array is allocated once here; a set-up and a V-cycle are fixed sequences of
launches over capacities (counts stay on the device: no host read, no allocation), so both can
sit in the CUDA graph of the step, inside the CG's device-side loop. The Galerkin product is a
gather (one thread per coarse row, no atomics), so results are bitwise reproducible. The same
kernels run on the CPU device, where SciPy's CG applies the V-cycle through
:meth:`CellMultigrid.host_operator`.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import warp as wp
import warp.utils as wpu

from . import multigrid_kernels as mk

CELL_FACTOR = 1.05  # h_1 / r_e; must exceed 1 (offsets -1, 0, 1 per axis)
COARSEST = 64  # cells of the coarsest lattice (dense exact solve)
OMEGA = 0.8  # Jacobi damping (< 1 keeps the V-cycle SPD)
OVERCORRECTION = 1.5  # coarse-correction weight (any w > 0 keeps it SPD)
ADDITIVE_WEIGHT = 1.0  # weight of the coarse term of the additive form
GALERKIN_TEAM = 32  # threads per coarse row of the Galerkin product on CUDA (1 on the CPU)


def lattice_dims(lower, upper, h1: float, dim: int, coarsest: int = COARSEST) -> list:
    """Cells per axis of levels 1 .. L: edge h1 doubled per level, until at most ``coarsest``
    cells."""
    ext = np.asarray(upper, dtype=np.float64) - np.asarray(lower, dtype=np.float64)
    dims = np.maximum(1, np.ceil(ext / h1 * (1 + 1e-12)).astype(np.int64))
    if dim == 2:
        dims[2] = 1
    out = [dims]
    while int(np.prod(out[-1])) > coarsest:
        out.append(np.maximum(1, (out[-1] + 1) // 2))
    return out


@dataclass(frozen=True)
class FineMatrix:
    """The PPE matrix as the V-cycle reads it (re-read at every call: it may be re-allocated)."""

    layout: str
    capacity: int
    columns: wp.array
    values: wp.array
    row_counts: wp.array
    inv_diag: wp.array


class CellMultigrid:
    """The hierarchy of one PressureSystem: arrays, set-up and V-cycle (module doc).

    ``lower``/``upper``: the domain box (m); ``re``: the Laplacian radius (m); ``layout``: the
    PPE matrix layout; ``occupancy``: rows per occupied level-1 cell assumed for its capacity
    (8 in 3D, 2 in 2D by default; a level-1 cell of edge 1.05 r_e = 3.26 l0 holds ~35 lattice
    particles in 3D, ~11 in 2D, a cell of the one wall layer ~10 in 3D; the 3D dam break has
    64 rows per occupied cell). Occupied cells beyond a capacity are dropped (``dropped``).
    """

    def __init__(self, n_rows: int, scalar, device, *, lower, upper, dim: int, re: float,
                 layout: str, omega: float = OMEGA, weight: float = OVERCORRECTION,
                 additive: bool = False, cell_factor: float = CELL_FACTOR,
                 coarsest: int = COARSEST, occupancy: int | None = None, value_type=None):
        if not cell_factor > 1.0:
            raise ValueError("cell_factor must exceed 1 (coarse couplings beyond one cell)")
        if not (0.0 < omega < 1.0 and weight > 0.0):
            raise ValueError("omega in (0, 1) and weight > 0 keep the V-cycle SPD")
        self.n_rows, self.scalar, self.device = int(n_rows), scalar, wp.get_device(device)
        self.dim, self.layout, self.omega = int(dim), layout, float(omega)
        self.weight = float(weight)
        self.additive = bool(additive)
        self.additive_weight = ADDITIVE_WEIGHT
        self.slots = 3 ** self.dim
        self.h1 = float(cell_factor) * float(re)
        self.lower = np.asarray(lower, dtype=np.float64)
        self.dims = lattice_dims(lower, upper, self.h1, self.dim, coarsest)
        occupancy = (8 if self.dim == 3 else 2) if occupancy is None else int(occupancy)
        self.levels = []
        n_src = self.n_rows
        for index, dims in enumerate(self.dims):
            dense = int(np.prod(dims))
            cap = min(dense, n_src if index else max(1, -(-n_src // occupancy)))
            self.levels.append(self._level(n_src, cap, dims))
            n_src = cap
        c = self.levels[-1]
        self.n_dense = c.cap
        self.factor = wp.zeros(c.cap * c.cap, dtype=scalar, device=self.device)
        self.inverse = wp.zeros(c.cap * c.cap, dtype=scalar, device=self.device)
        self.x0 = wp.zeros(self.n_rows, dtype=scalar, device=self.device)
        self.r0 = wp.zeros(self.n_rows, dtype=scalar, device=self.device)
        self._keys = mk.make_fine_keys(scalar)
        # the fine level's kernels read the PPE matrix (entries in value_type: float32 in mixed
        # precision), the coarse levels' their own bsr rows in scalar
        vt = scalar if value_type is None else value_type
        self.value_type = vt
        vt = None if vt is scalar else vt  # one kernel (cache key) per distinct variant
        # the Galerkin product by teams of threads per coarse row (multigrid_kernels.py)
        self.team = GALERKIN_TEAM if self.device.is_cuda else 1
        self._galerkin = {"fine": mk.make_galerkin_teams(layout, scalar, self.dim, vt, self.team),
                          "coarse": mk.make_galerkin_teams("bsr", scalar, self.dim, None,
                                                           self.team)}
        self._residual = {"fine": mk.make_residual(layout, scalar, vt),
                          "coarse": mk.make_residual("bsr", scalar)}
        self._sweep = {"fine": mk.make_sweep(layout, scalar, vt),
                       "coarse": mk.make_sweep("bsr", scalar)}
        self._restrict, self._prolong = mk.make_restrict(scalar), mk.make_prolong(scalar)
        self._first = mk.make_jacobi_first(scalar)
        self._dense = mk.make_dense_kernels(scalar)

    def _level(self, n_src: int, cap: int, dims) -> SimpleNamespace:
        dev, s = self.device, self.scalar
        ints = lambda n: wp.zeros(max(n, 1), dtype=int, device=dev)  # noqa: E731
        reals = lambda n: wp.zeros(max(n, 1), dtype=s, device=dev)  # noqa: E731
        sentinel = int(np.prod(dims))
        return SimpleNamespace(
            n_src=n_src, cap=cap, dims=wp.vec3i(*(int(d) for d in dims)), sentinel=sentinel,
            bits=max(1, int(sentinel).bit_length()),
            keys=ints(2 * n_src), rows=ints(2 * n_src), flags=ints(n_src), seg=ints(n_src),
            agg=ints(n_src), start=ints(cap), end=ints(cap), cells=ints(cap), count=ints(1),
            coords=wp.zeros(max(cap, 1), dtype=wp.vec3i, device=dev),
            dropped=ints(1), far=ints(1), columns=ints(cap * self.slots), values=reals(cap * self.slots),
            row_counts=ints(cap), inv_diag=reals(cap), b=reals(cap), x=reals(cap), r=reals(cap))

    # ------------------------------------------------------------------ views
    @property
    def kernels(self) -> tuple:
        ks = [self._keys, mk.coarse_keys, mk.segment_flags, mk.segments, self._restrict,
              self._prolong, self._first, *self._dense]
        for table in (self._galerkin, self._residual, self._sweep):
            ks += list(table.values())
        return tuple(ks)

    @property
    def nbytes(self) -> int:
        arrays = [self.factor, self.inverse, self.x0, self.r0]
        for lv in self.levels:
            arrays += [getattr(lv, k) for k in ("keys", "rows", "flags", "seg", "agg", "start",
                                                "end", "cells", "coords", "columns", "values",
                                                "row_counts", "inv_diag", "b", "x", "r")]
        return int(sum(a.capacity for a in arrays))

    def sizes(self) -> list[int]:
        """Rows per level, fine first (a host read, for reports and tests)."""
        return [self.n_rows] + [int(lv.count.numpy()[0]) for lv in self.levels]

    def bytes_per_cycle(self, fine_entries: int) -> int:
        """Fewest bytes one V-cycle moves (host reads of the level sizes; for benchmarks): per
        level with n rows and e entries, two matrix passes (residual, sweep: e (4 B + value)
        + 4 n B of row counts), 13 vector passes (first 3, residual 3, sweep 4, prolong 2,
        restrict 1) and the aggregate and member indices (8 n B); the dense coarsest product.
        The additive form reads no matrix at the fine level: D^-1 b, P^T b, + P e (7 passes)."""
        sb = 4 if self.scalar is wp.float32 else 8
        fine_vb = 4 if self.value_type is wp.float32 else 8  # the fine matrix's entries
        entries = [int(fine_entries)] + [
            int(lv.row_counts.numpy()[: int(lv.count.numpy()[0])].sum()) for lv in self.levels]
        total = 0
        for level, (n, e) in enumerate(zip(self.sizes()[:-1], entries[:-1])):
            if level == 0 and self.additive:
                total += 7 * n * sb + 8 * n
            else:
                vb = fine_vb if level == 0 else sb
                total += 2 * (e * (4 + vb) + 4 * n) + 13 * n * sb + 8 * n
        return total + self.n_dense * self.n_dense * sb

    def dropped(self) -> int:
        """Occupied cells beyond the level capacities plus couplings beyond the next cell, left
        out at the last set-up (host read; 0 for PPE matrices within their radius)."""
        return int(sum(int(lv.dropped.numpy()[0]) + int(lv.far.numpy()[0])
                       for lv in self.levels))

    def _launch(self, kernel, dim, inputs):
        wp.launch(kernel, dim=max(int(dim), 1), inputs=inputs, device=self.device)

    # ------------------------------------------------------------------ set-up
    def setup(self, fine: FineMatrix, x: wp.array, free_surface: wp.array) -> None:
        """Aggregates, Galerkin levels and the coarsest inverse of the current matrix."""
        s = self.scalar
        if fine.layout != self.layout:
            raise ValueError(f"fine matrix in layout {fine.layout!r}, the hierarchy was built for "
                             f"{self.layout!r}")
        lower = mk.vec_type(s)(*(float(v) for v in self.lower))
        src = ("fine", fine.capacity, fine.columns, fine.values, fine.row_counts)
        prev = None
        for lv in self.levels:
            lv.far.zero_()
            if prev is None:
                self._launch(self._keys, lv.n_src, [x, free_surface, lower, s(1.0 / self.h1),
                                                    lv.dims, lv.sentinel, lv.keys, lv.rows,
                                                    lv.agg])
            else:
                self._launch(mk.coarse_keys, lv.n_src, [prev.count, prev.cells, prev.dims,
                                                        lv.dims, lv.sentinel, lv.keys, lv.rows,
                                                        lv.agg])
            wpu.radix_sort_pairs(lv.keys, lv.rows, lv.n_src, 0, lv.bits)
            self._launch(mk.segment_flags, lv.n_src, [lv.keys, lv.sentinel, lv.flags])
            wpu.array_scan(lv.flags, lv.seg, inclusive=True)
            self._launch(mk.segments, lv.n_src, [lv.keys, lv.rows, lv.seg, lv.n_src, lv.sentinel,
                                                 lv.cap, lv.agg, lv.start, lv.end, lv.cells,
                                                 lv.dims, lv.coords, lv.count, lv.dropped])
            which, cap, cols, vals, counts = src
            wp.launch(self._galerkin[which], dim=max(lv.cap, 1) * self.team,
                      block_dim=self.team, device=self.device, inputs=[
                          cap, cols, vals, counts, lv.agg, lv.rows, lv.start, lv.end, lv.coords,
                          lv.count, lv.columns, lv.values, lv.row_counts, lv.inv_diag, lv.far])
            src = ("coarse", self.slots, lv.columns, lv.values, lv.row_counts)
            prev = lv
        cholesky, inverse, _ = self._dense
        c = self.levels[-1]
        self._launch(cholesky, 1, [c.cap, c.count, c.columns, c.values, c.row_counts,
                                   self.slots, self.factor])
        self._launch(inverse, c.cap, [c.cap, c.count, self.factor, self.inverse])

    # ------------------------------------------------------------------ V-cycle
    def apply(self, fine: FineMatrix, b: wp.array, z: wp.array, y: wp.array | None = None,
              alpha: float = 1.0, beta: float = 0.0) -> None:
        """z = alpha M b + beta y, M the preconditioner of the last :meth:`setup`: the V-cycle,
        or with ``additive`` D^-1 b + w P (V-cycle of the coarse levels)(P^T b)."""
        s = self.scalar
        y = z if y is None else y
        mats = [("fine", fine.capacity, fine.columns, fine.values, fine.row_counts,
                 fine.inv_diag, self.n_rows)]
        mats += [("coarse", self.slots, lv.columns, lv.values, lv.row_counts, lv.inv_diag,
                  lv.cap)
                 for lv in self.levels[:-1]]
        vecs = SimpleNamespace(rhs=[b] + [lv.b for lv in self.levels],
                               xs=[self.x0] + [lv.x for lv in self.levels],
                               rs=[self.r0] + [lv.r for lv in self.levels])
        if not self.additive:
            self._cycle(mats, vecs, 0, (z, y, s(alpha), s(beta)))
            return
        lv = self.levels[0]
        self._launch(self._restrict, lv.cap, [b, lv.rows, lv.start, lv.end, lv.count,
                                              vecs.rhs[1]])
        coarse = self._cycle(mats, vecs, 1, None)
        self._launch(self._first, self.n_rows, [fine.inv_diag, s(alpha), b, y, s(beta), z])
        self._launch(self._prolong, self.n_rows, [coarse, lv.agg, s(alpha * self.additive_weight),
                                                  z])

    def _cycle(self, mats, vecs, first: int, out0):
        """The V-cycle from level ``first`` (its right-hand side in ``vecs.rhs[first]``); the
        result array, or with ``out0 = (z, y, alpha, beta)`` z = alpha x + beta y at level 0."""
        s, om = self.scalar, self.scalar(self.omega)
        rhs, xs, rs = vecs.rhs, vecs.xs, vecs.rs
        depth = len(self.levels)
        zero = s(0.0)
        for l in range(first, depth):  # down: pre-smooth, residual, restrict
            which, cap, cols, vals, counts, dinv, n = mats[l]
            lv = self.levels[l]
            self._launch(self._first, n, [dinv, om, rhs[l], xs[l], zero, xs[l]])
            self._launch(self._residual[which], n, [cap, cols, vals, counts, rhs[l], xs[l],
                                                     rs[l]])
            self._launch(self._restrict, lv.cap, [rs[l], lv.rows, lv.start, lv.end, lv.count,
                                                  rhs[l + 1]])
        self._launch(self._dense[2], self.n_dense, [self.n_dense, self.levels[-1].count,
                                                    self.inverse, rhs[depth], xs[depth]])
        result = xs[depth]
        for l in range(depth - 1, first - 1, -1):  # up: prolong, post-smooth
            which, cap, cols, vals, counts, dinv, n = mats[l]
            self._launch(self._prolong, n, [result, self.levels[l].agg, s(self.weight), xs[l]])
            out, yy, a, bb = (rs[l], rs[l], s(1.0), zero) if l else out0
            self._launch(self._sweep[which], n, [cap, cols, vals, counts, dinv, om, rhs[l],
                                                  xs[l], yy, a, bb, out])
            result = out
        return result

    def operator(self, fine_of):
        """A ``warp.optim.linear.LinearOperator`` applying the V-cycle; ``fine_of()`` returns
        the current :class:`FineMatrix`."""
        from warp.optim.linear import LinearOperator

        def matvec(x, y, z, alpha, beta):
            self.apply(fine_of(), x, z, y, alpha, beta)

        return LinearOperator((self.n_rows, self.n_rows), self.scalar, self.device, matvec)

    def host_operator(self, a):
        """A ``scipy.sparse.linalg.LinearOperator`` applying the V-cycle of the last set-up with
        SciPy sparse products on the host (for SciPy's CG on the CPU, where a SciPy CSR product
        is ~3x faster than a single-threaded Warp kernel); ``a``: the fine matrix as SciPy CSR
        (``PressureSystem.to_scipy``). Same operator as :meth:`apply` up to summation order."""
        from scipy.sparse.linalg import LinearOperator

        mats, aggs = [a.tocsr()], []
        for lv in self.levels:
            n = int(lv.count.numpy()[0])
            aggs.append((lv.agg.numpy()[: mats[-1].shape[0]].copy(), n))
            mats.append(_padded_csr(lv, n, self.slots))
        n_c = mats[-1].shape[0]
        inverse = self.inverse.numpy().reshape(self.n_dense, self.n_dense)[:n_c, :n_c]
        inverse = inverse.astype(np.float64)
        dinv = [self.omega / m.diagonal() for m in mats[:-1]]
        members = [(agg >= 0, np.where(agg >= 0, agg, n)) for agg, n in aggs]

        first = 1 if self.additive else 0

        def restrict(level, r):
            (agg, n), (valid, _) = aggs[level], members[level]
            return np.bincount(agg[valid], weights=r[valid], minlength=n)

        def prolong(level, e, weight=self.weight):
            return weight * np.append(e, 0.0)[members[level][1]]  # agg = -1 reads the 0

        def matvec(r):
            r = np.ravel(r).astype(np.float64)
            b0 = r
            if self.additive:
                r = restrict(0, r)
            stack = []
            for level in range(first, len(mats) - 1):
                m, d = mats[level], dinv[level]
                x = d * r
                stack.append((level, r, x))
                r = restrict(level, r - m @ x)
            e = inverse @ r
            for level, b, x in reversed(stack):
                x = x + prolong(level, e)
                e = x + dinv[level] * (b - mats[level] @ x)
            if self.additive:
                e = b0 / mats[0].diagonal() + prolong(0, e, self.additive_weight)
            return e

        return LinearOperator(a.shape, matvec=matvec, dtype=np.float64)


def _csr(triplets, shape):
    import scipy.sparse as sp

    return sp.csr_matrix(triplets, shape=shape)


def _padded_csr(level, n: int, slots: int):
    """A coarse level's first n rows (3^d padded slots each) as SciPy CSR."""
    counts = level.row_counts.numpy()[:n]
    mask = np.arange(slots)[None, :] < counts[:, None]
    cols = level.columns.numpy()[: n * slots].reshape(n, slots)[mask]
    vals = level.values.numpy()[: n * slots].reshape(n, slots)[mask].astype(np.float64)
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    return _csr((vals, cols, indptr), (n, n))
