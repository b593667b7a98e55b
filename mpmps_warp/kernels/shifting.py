"""Particle shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499, adapted to
MPS operators), after the pressure correction.

Each liquid particle i away from the free surface moves down the gradient of the particle
concentration, which evens out clustering and voids:

    dr_i = -A l0^2 <grad C>_i,   <grad C>_i = d/n0 sum_j r_ij / |r_ij|^2 w(r_ij)

(number-density radius; every particle, liquid, wall or dummy, counts as a neighbour, so a
particle too close to a wall is pushed off it), limited to |dr_i| <= 0.2 l0. Free-surface
treatment: a particle that is flagged free surface, or has a flagged neighbour, is not shifted
(Lind et al. remove the normal component there; grad C is along the normal, so nothing remains).
Velocities are not corrected for the shift (a first-order Taylor correction is a known
refinement). The neighbours come from the grid of the predicted positions; the shift uses the
corrected positions, which differ from them by dt |u'| (a small fraction of l0).

``shift_compute`` writes the shifts into a buffer; ``shift_apply`` adds them, so every particle
sees its neighbours' unshifted positions.

Only liquid particles are shifted: the scheme, and its free-surface treatment, are of the liquid
(a gas region has no free surface of its own, and shifting it across the interface would blur the
phases). In a scene that paints a gas (``liquid_only``) a gas particle gets no shift, bit for bit
where it was; it still counts as a neighbour of the liquid (the concentration is of all
particles). A scene without a gas keeps the kernel without the phase test.
"""

import functools

import warp as wp

from .common import grid_point_func, vec_type
from .multiphase import LIQUID
from .operators import make_operators


@functools.lru_cache(maxsize=None)
def make_shifting_kernels(kernel_name: str, scalar, liquid_only: bool = False):
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    grid_point = grid_point_func(scalar)
    zero = scalar(0.0)

    @wp.func
    def shift_of(grid: wp.uint64, x: wp.array(dtype=vec), free_surface: wp.array(dtype=wp.int32),
                 n_fluid: int, re: scalar, coef: scalar, limit: scalar, i: int) -> vec:
        """The shift of particle i (not flagged itself): 0 beside a flagged fluid neighbour."""
        xi = x[i]
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j < n_fluid:
                if free_surface[j] != 0 and wp.length(x[j] - xi) < re:
                    return vec()
        dr = ops.concentration_gradient_sum(grid, x, re, i) * (-coef)
        length = wp.length(dr)
        if length > limit:
            dr = dr * (limit / length)
        if length > zero:
            return dr
        return vec()

    @wp.kernel(module="unique")
    def shift_compute(grid: wp.uint64, x: wp.array(dtype=vec),
                      free_surface: wp.array(dtype=wp.int32), n_fluid: int, re: scalar,
                      coef: scalar, limit: scalar, shift: wp.array(dtype=vec)):
        i = wp.tid()
        shift[i] = vec()
        if free_surface[i] != 0:
            return
        shift[i] = shift_of(grid, x, free_surface, n_fluid, re, coef, limit, i)

    compute = shift_compute
    if liquid_only:  # a scene with a gas: the liquid only
        @wp.kernel(module="unique")
        def shift_compute_liquid(grid: wp.uint64, x: wp.array(dtype=vec),
                                 free_surface: wp.array(dtype=wp.int32),
                                 phase: wp.array(dtype=wp.int32), kind: wp.array(dtype=wp.int32),
                                 n_fluid: int, re: scalar, coef: scalar, limit: scalar,
                                 shift: wp.array(dtype=vec)):
            i = wp.tid()
            shift[i] = vec()
            if free_surface[i] != 0 or kind[phase[i]] != LIQUID:
                return
            shift[i] = shift_of(grid, x, free_surface, n_fluid, re, coef, limit, i)

        compute = shift_compute_liquid

    @wp.kernel(module="unique")
    def shift_apply(shift: wp.array(dtype=vec), x: wp.array(dtype=vec)):
        i = wp.tid()
        x[i] = x[i] + shift[i]

    return compute, shift_apply
