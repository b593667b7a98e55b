"""Warp kernels of the cell-aggregation multigrid preconditioner (the method, its formulas and
citations are in solvers/multigrid.py; this file holds only the device code).

Set-up, per level l = 1 .. L (source level l - 1; level 0 is the PPE matrix):

- ``fine_keys`` / ``coarse_keys``: the key of every source row, the dense index of the level-l
  lattice cell that holds it (a particle's position for l = 1, the parent of the source row's own
  cell for l > 1), or ``sentinel`` for a row without an aggregate (a Dirichlet row; a source row
  beyond the source level's count);
- (``warp.utils.radix_sort_pairs`` of (key, row), stable: members in row order)
- ``segment_flags`` (+ ``warp.utils.array_scan``) and ``segments``: one aggregate per distinct
  key, numbered in key order; ``agg[row]``, member range ``[start[a], end[a])``, cell key, count;
- ``galerkin_teams``: coarse row a of A_c = P^T A P, gathered from its members' rows by a team
  of threads (32 on CUDA, 1 on the CPU; no atomics: the sums are in a fixed order for a fixed
  team, bitwise reproducible), into 3^d slots indexed by the cell offset of the coarse column
  (-1, 0, 1 per axis), then compacted; 1 / diag(A_c); couplings farther than one cell (none
  from the PPE rows) are left out and counted in ``far``;
- ``dense_build``, ``dense_cholesky``, ``dense_inverse``: the coarsest level as a dense
  n_c x n_c SPD matrix (identity on unused rows), its Cholesky factor L L^T and inverse.

V-cycle (z = M b):

- ``jacobi_first``  x = omega D^-1 b + beta y   (a damped Jacobi sweep from x = 0)
- ``residual``      r = b - A x
- ``restrict``      b_c[a] = sum_{i in a} r[i]  (P^T r)
- ``prolong``       x[i] += w e_c[agg[i]]       (x + w P e_c, w the over-correction)
- ``sweep``         out = alpha (x + omega D^-1 (b - A x)) + beta y
- ``dense_mv``      e = A_c^-1 b                (coarsest level)

Matrix rows are read through ``row_base_func(layout)``: the PPE matrix in its own layout
(``bsr``: base i K, stride 1; ``sell``: SELL-32, stride 32) and the coarse levels as padded
row-major rows of 3^d slots (``bsr`` with K = 3^d).
"""

import functools

import warp as wp

from ..kernels.assembly import row_base_func
from .sell import make_plus_scaled, row_access
from ..kernels.common import vec_type


@wp.func
def cell_of_key(key: int, dims: wp.vec3i) -> wp.vec3i:
    return wp.vec3i(key % dims[0], (key // dims[0]) % dims[1], key // (dims[0] * dims[1]))


@wp.func
def key_of_cell(c: wp.vec3i, dims: wp.vec3i) -> int:
    return c[0] + dims[0] * (c[1] + dims[1] * c[2])


@functools.lru_cache(maxsize=None)
def make_fine_keys(scalar):
    vec = vec_type(scalar)

    @wp.kernel(module="unique")
    def fine_keys(x: wp.array(dtype=vec), free_surface: wp.array(dtype=wp.int32), lower: vec,
                  inv_h: scalar, dims: wp.vec3i, sentinel: int, keys: wp.array(dtype=int),
                  rows: wp.array(dtype=int), agg: wp.array(dtype=int)):
        i = wp.tid()
        rows[i] = i
        agg[i] = -1
        if free_surface[i] != 0:
            keys[i] = sentinel
            return
        c = wp.vec3i(0, 0, 0)
        for a in range(3):
            ca = int(wp.floor((x[i][a] - lower[a]) * inv_h))
            c[a] = wp.clamp(ca, 0, dims[a] - 1)
        keys[i] = key_of_cell(c, dims)

    return fine_keys


@wp.kernel(module="unique")
def coarse_keys(src_count: wp.array(dtype=int), src_cells: wp.array(dtype=int),
                src_dims: wp.vec3i, dims: wp.vec3i, sentinel: int, keys: wp.array(dtype=int),
                rows: wp.array(dtype=int), agg: wp.array(dtype=int)):
    i = wp.tid()
    rows[i] = i
    agg[i] = -1
    if i >= src_count[0]:
        keys[i] = sentinel
        return
    c = cell_of_key(src_cells[i], src_dims)
    keys[i] = key_of_cell(wp.vec3i(c[0] // 2, c[1] // 2, c[2] // 2), dims)


@wp.kernel(module="unique")
def segment_flags(keys: wp.array(dtype=int), sentinel: int, flags: wp.array(dtype=int)):
    k = wp.tid()
    key = keys[k]
    f = int(0)
    if key != sentinel:
        if k == 0:
            f = 1
        elif keys[k - 1] != key:
            f = 1
    flags[k] = f


@wp.kernel(module="unique")
def segments(keys: wp.array(dtype=int), rows: wp.array(dtype=int), seg: wp.array(dtype=int),
             n_src: int, sentinel: int, capacity: int, agg: wp.array(dtype=int),
             start: wp.array(dtype=int), end: wp.array(dtype=int),
             cells: wp.array(dtype=int), dims: wp.vec3i, coords: wp.array(dtype=wp.vec3i),
             count: wp.array(dtype=int), dropped: wp.array(dtype=int)):
    """Aggregate a = seg[k] - 1 of sorted entry k; aggregates beyond ``capacity`` are dropped
    (their rows keep agg = -1: the V-cycle only smooths them, and stays SPD)."""
    k = wp.tid()
    key = keys[k]
    if key == sentinel:
        if k == 0:
            count[0] = 0
            dropped[0] = 0
        return
    a = seg[k] - 1
    if a < capacity:
        agg[rows[k]] = a
        if k == 0 or keys[k - 1] != key:
            start[a] = k
            cells[a] = key
            coords[a] = cell_of_key(key, dims)
    last = k == n_src - 1
    if not last:
        last = keys[k + 1] != key
    if last:
        if a < capacity:
            end[a] = k + 1
        final = k == n_src - 1
        if not final:
            final = keys[k + 1] == sentinel
        if final:
            count[0] = wp.min(a + 1, capacity)
            dropped[0] = wp.max(a + 1 - capacity, 0)


@functools.lru_cache(maxsize=None)
def make_galerkin_teams(layout: str, scalar, dim: int, value_type=None, team: int = 32):
    """Coarse row a = sum over its members i of row i of the source matrix, column j -> agg[j]
    (source entries stored in ``value_type``, default ``scalar``; the coarse rows in ``scalar``),
    into 3^d slots indexed by the cell offset of the coarse column, then compacted; 1 / diag.
    A coupling beyond the next cell (not from the r_e < h_1 Laplacian) is left out on both
    sides, which keeps A_c symmetric and diagonally dominant, and counted in ``far``.

    A team of ``team`` threads per coarse row (launch ``cap x team`` threads, ``block_dim =
    team``): lane l takes the members
    start + l, start + l + team, ..., sums its entries into 3^d slots held in registers, and the
    team adds its lanes' slots with ``wp.tile_sum`` (a fixed order for a fixed team size, so the
    result is reproducible); lane 0 compacts the row. One thread per coarse row leaves most of a
    GPU idle (30,627 level-1 rows for 120 M fine entries at 1e6 particles). With ``team = 1``
    (the CPU, whose tiles have one lane) it is the one-thread-per-row gather of earlier
    versions, bit for bit (checked when it replaced it, 2026-12-15)."""
    vtype = scalar if value_type is None else value_type
    src_base, stride = row_access(layout)
    out_base = row_base_func("bsr")
    slots = 3 ** dim
    zero = scalar(0.0)
    Slots = wp.types.vector(length=slots, dtype=scalar)
    Cols = wp.types.vector(length=slots, dtype=int)

    @wp.kernel(module="unique")
    def galerkin_teams(src_capacity: int, src_columns: wp.array(dtype=int),
                       src_values: wp.array(dtype=vtype), src_counts: wp.array(dtype=int),
                       agg: wp.array(dtype=int), members: wp.array(dtype=int),
                       start: wp.array(dtype=int), end: wp.array(dtype=int),
                       coords: wp.array(dtype=wp.vec3i), count: wp.array(dtype=int),
                       columns: wp.array(dtype=int), values: wp.array(dtype=scalar),
                       row_counts: wp.array(dtype=int), inv_diag: wp.array(dtype=scalar),
                       far: wp.array(dtype=int)):
        t = wp.tid()
        a = t // team
        lane = t - a * team
        acc = Slots()
        cols = Cols()
        for s in range(slots):
            cols[s] = -1
        active = a < count[0]
        if active:
            ca = coords[a]
            k = start[a] + lane
            while k < end[a]:
                i = members[k]
                row = src_base(i, src_capacity)
                for e in range(src_counts[i]):
                    j = src_columns[row + e * stride]
                    b = agg[j]
                    if b < 0:
                        continue
                    o = coords[b] - ca
                    if wp.max(wp.abs(o[0]), wp.max(wp.abs(o[1]), wp.abs(o[2]))) > 1:
                        wp.atomic_add(far, 0, 1)
                        continue
                    slot = (o[0] + 1) + 3 * (o[1] + 1)
                    if wp.static(dim == 3):
                        slot += 9 * (o[2] + 1)
                    cols[slot] = b
                    acc[slot] = acc[slot] + scalar(src_values[row + e * stride])
                k += team
        sums = wp.tile_sum(wp.tile(acc), axis=1)  # every lane reaches the team's reductions
        seen = wp.tile_reduce(wp.max, wp.tile(cols), axis=1)
        # lane 0 alone reads sums[s] / seen[s] below: correct in Warp 1.19 (the version pinned
        # and tested on CUDA), which keeps these dynamically indexed tiles in shared memory; a
        # Warp that kept them in registers would need every lane to read them before the branch
        if lane == 0:
            base = out_base(a, slots)
            if not active:
                row_counts[a] = 0
                inv_diag[a] = zero
            else:
                n = int(0)
                diag = zero
                for s in range(slots):
                    c = seen[s]
                    if c >= 0:
                        v = sums[s]
                        if c == a:
                            diag = v
                        columns[base + n] = c
                        values[base + n] = v
                        n += 1
                for s in range(n, slots):
                    columns[base + s] = -1
                    values[base + s] = zero
                row_counts[a] = n
                inv_diag[a] = scalar(1.0) / diag

    return galerkin_teams


@functools.lru_cache(maxsize=None)
def make_restrict(scalar):
    zero = scalar(0.0)

    @wp.kernel(module="unique")
    def restrict(r: wp.array(dtype=scalar), members: wp.array(dtype=int),
                 start: wp.array(dtype=int), end: wp.array(dtype=int),
                 count: wp.array(dtype=int), bc: wp.array(dtype=scalar)):
        a = wp.tid()
        acc = zero
        if a < count[0]:
            for k in range(start[a], end[a]):
                acc += r[members[k]]
        bc[a] = acc

    return restrict


@functools.lru_cache(maxsize=None)
def make_prolong(scalar):
    @wp.kernel(module="unique")
    def prolong(ec: wp.array(dtype=scalar), agg: wp.array(dtype=int), weight: scalar,
                x: wp.array(dtype=scalar)):
        i = wp.tid()
        a = agg[i]
        if a >= 0:
            x[i] = x[i] + weight * ec[a]

    return prolong


@functools.lru_cache(maxsize=None)
def make_jacobi_first(scalar):
    plus_scaled = make_plus_scaled(scalar)

    @wp.kernel(module="unique")
    def jacobi_first(inv_diag: wp.array(dtype=scalar), omega: scalar, b: wp.array(dtype=scalar),
                     y: wp.array(dtype=scalar), beta: scalar, x: wp.array(dtype=scalar)):
        i = wp.tid()
        x[i] = plus_scaled(omega * inv_diag[i] * b[i], beta, y, i)

    return jacobi_first


@functools.lru_cache(maxsize=None)
def make_row_residual(layout: str, scalar, value_type=None):
    """``wp.func`` (i, ...) -> b_i - (A x)_i of row i of a padded matrix in ``layout`` (entries
    stored in ``value_type``, default ``scalar``; the sum in ``scalar``)."""
    vtype = scalar if value_type is None else value_type
    base_of, stride = row_access(layout)

    @wp.func
    def row_residual(i: int, capacity: int, columns: wp.array(dtype=int),
                     values: wp.array(dtype=vtype), row_counts: wp.array(dtype=int),
                     b: wp.array(dtype=scalar), x: wp.array(dtype=scalar)):
        base = base_of(i, capacity)
        acc = b[i]
        for k in range(row_counts[i]):
            slot = base + k * stride
            acc -= scalar(values[slot]) * x[columns[slot]]
        return acc

    return row_residual


@functools.lru_cache(maxsize=None)
def make_residual(layout: str, scalar, value_type=None):
    vtype = scalar if value_type is None else value_type
    row_residual = make_row_residual(layout, scalar, value_type)

    @wp.kernel(module="unique")
    def residual(capacity: int, columns: wp.array(dtype=int), values: wp.array(dtype=vtype),
                 row_counts: wp.array(dtype=int), b: wp.array(dtype=scalar),
                 x: wp.array(dtype=scalar), r: wp.array(dtype=scalar)):
        i = wp.tid()
        r[i] = row_residual(i, capacity, columns, values, row_counts, b, x)

    return residual


@functools.lru_cache(maxsize=None)
def make_sweep(layout: str, scalar, value_type=None):
    vtype = scalar if value_type is None else value_type
    row_residual = make_row_residual(layout, scalar, value_type)
    plus_scaled = make_plus_scaled(scalar)

    @wp.kernel(module="unique")
    def sweep(capacity: int, columns: wp.array(dtype=int), values: wp.array(dtype=vtype),
              row_counts: wp.array(dtype=int), inv_diag: wp.array(dtype=scalar), omega: scalar,
              b: wp.array(dtype=scalar), x: wp.array(dtype=scalar), y: wp.array(dtype=scalar),
              alpha: scalar, beta: scalar, out: wp.array(dtype=scalar)):
        i = wp.tid()
        acc = row_residual(i, capacity, columns, values, row_counts, b, x)
        out[i] = plus_scaled(alpha * (x[i] + omega * inv_diag[i] * acc), beta, y, i)

    return sweep


@functools.lru_cache(maxsize=None)
def make_dense_kernels(scalar):
    """The coarsest level: dense build + Cholesky (one thread), inverse (one thread per column),
    product (one thread per row). ``n`` is the dense size; rows a >= count are identity."""
    zero = scalar(0.0)
    one = scalar(1.0)

    @wp.kernel(module="unique")
    def dense_cholesky(n: int, count: wp.array(dtype=int), columns: wp.array(dtype=int),
                       values: wp.array(dtype=scalar), row_counts: wp.array(dtype=int),
                       slots: int, m: wp.array(dtype=scalar)):
        nc = count[0]
        for q in range(n * n):
            m[q] = zero
        for a in range(n):
            if a >= nc:
                m[a * n + a] = one
            else:
                for k in range(row_counts[a]):
                    m[a * n + columns[a * slots + k]] = values[a * slots + k]
        # in place, lower triangle: m = L (row-oriented Cholesky-Banachiewicz); the rows
        # beyond the count are identity rows (L = I there)
        for i in range(nc):
            for j in range(i + 1):
                s = m[i * n + j]
                for k in range(j):
                    s -= m[i * n + k] * m[j * n + k]
                if i == j:
                    m[i * n + i] = wp.sqrt(wp.max(s, scalar(1e-30) * m[i * n + i]))
                else:
                    m[i * n + j] = s / m[j * n + j]

    @wp.kernel(module="unique")
    def dense_inverse(n: int, count: wp.array(dtype=int), factor: wp.array(dtype=scalar),
                      inverse: wp.array(dtype=scalar)):
        c = wp.tid()  # column c of A^-1: L y = e_c, then L^T z = y, in place in the column
        nc = count[0]
        if c >= nc:  # identity block
            for k in range(n):
                inverse[k * n + c] = zero
            inverse[c * n + c] = one
            return
        for k in range(nc, n):
            inverse[k * n + c] = zero
        for k in range(nc):
            s = zero
            if k == c:
                s = one
            if k >= c:
                for q in range(c, k):
                    s -= factor[k * n + q] * inverse[q * n + c]
            inverse[k * n + c] = s / factor[k * n + k]
        for kk in range(nc):
            k = nc - 1 - kk
            s = inverse[k * n + c]
            for q in range(k + 1, nc):
                s -= factor[q * n + k] * inverse[q * n + c]
            inverse[k * n + c] = s / factor[k * n + k]

    @wp.kernel(module="unique")
    def dense_mv(n: int, count: wp.array(dtype=int), inverse: wp.array(dtype=scalar),
                 b: wp.array(dtype=scalar), x: wp.array(dtype=scalar)):
        i = wp.tid()
        acc = zero
        for j in range(count[0]):
            acc += inverse[i * n + j] * b[j]
        x[i] = acc

    return dense_cholesky, dense_inverse, dense_mv
