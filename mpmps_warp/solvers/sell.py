"""SELL-32 (sliced ELLPACK, slice height 32) matrix-vector product of the PPE matrix.

Rows ``32 s .. 32 s + 31`` share a block of ``32 K`` slots (K = row capacity); entry k of row i
sits at ``32 K (i // 32) + 32 k + i % 32`` (kernels/assembly.py writes them). One thread per row
then reads slot k of 32 consecutive rows from 32 consecutive addresses, so a GPU warp's reads are
coalesced, where a row-major layout scatters them over 32 rows (tools/bench_ppe.py measures both;
on an H100 the product runs at 97 % of copy bandwidth).

    z = alpha A x + beta y

``make_compact_kernel`` copies the used slots of a padded matrix (either layout) into CSR
arrays, for the SciPy solver's host copy (``PressureSystem.to_scipy``).
"""

import functools

import warp as wp

from ..kernels.assembly import row_base_func


def row_access(layout: str):
    """(``wp.func`` row_base(i, K), slot stride) of a padded matrix in ``layout``."""
    return row_base_func(layout), (32 if layout == "sell" else 1)


@functools.lru_cache(maxsize=None)
def make_plus_scaled(scalar):
    """``wp.func`` (value, beta, y, i) -> value + beta y_i (y not read when beta = 0)."""
    zero = scalar(0.0)

    @wp.func
    def plus_scaled(value: scalar, beta: scalar, y: wp.array(dtype=scalar), i: int):
        out = value
        if beta != zero:
            out += beta * y[i]
        return out

    return plus_scaled


@functools.lru_cache(maxsize=None)
def make_padded_mv(layout: str, scalar, value_type=None):
    """z = alpha A x + beta y for a padded matrix in ``layout``, one thread per row; the
    entries may be stored in ``value_type`` (float32 in mixed precision), the products and the
    sum are in ``scalar``."""
    vtype = scalar if value_type is None else value_type
    base_of, stride = row_access(layout)
    plus_scaled = make_plus_scaled(scalar)
    zero = scalar(0.0)

    @wp.kernel(module="unique")
    def padded_mv(row_capacity: int, columns: wp.array(dtype=int), values: wp.array(dtype=vtype),
                  row_counts: wp.array(dtype=int), x: wp.array(dtype=scalar),
                  y: wp.array(dtype=scalar), alpha: scalar, beta: scalar,
                  z: wp.array(dtype=scalar)):
        i = wp.tid()
        base = base_of(i, row_capacity)
        acc = zero
        for k in range(row_counts[i]):
            slot = base + k * stride
            acc += scalar(values[slot]) * x[columns[slot]]
        z[i] = plus_scaled(alpha * acc, beta, y, i)

    return padded_mv


@functools.lru_cache(maxsize=None)
def make_compact_kernel(layout: str, scalar):
    """Row i's used slots of a padded matrix -> CSR entries [offsets[i], offsets[i + 1]);
    ``scalar``: the type the entries are stored in."""
    base_of, stride = row_access(layout)

    @wp.kernel(module="unique")
    def compact(capacity: int, columns: wp.array(dtype=int), values: wp.array(dtype=scalar),
                row_counts: wp.array(dtype=int), offsets: wp.array(dtype=wp.int64),
                out_columns: wp.array(dtype=wp.int32), out_values: wp.array(dtype=wp.float64),
                thread_offset: int, thread_stride: int):
        i = wp.tid() * thread_stride + thread_offset
        base = base_of(i, capacity)
        o = int(offsets[i])
        for k in range(row_counts[i]):
            out_columns[o + k] = columns[base + k * stride]
            out_values[o + k] = wp.float64(values[base + k * stride])

    return compact
