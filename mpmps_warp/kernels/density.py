"""Number density at the predicted positions and the free-surface test (paper Eq. 19; docs/
method.md section 4, step 2).

    n*_i = sum_{j != i} w(|x*_j - x*_i|)          (number-density radius)
    free surface:  n*_i < beta n0                 (beta = numerics.beta, 0.97 in the paper)

for the pressure particles (fluid and wall, the first ``count``). A free-surface particle gets a
Dirichlet row p = 0 in the PPE. The wet wall boundaries then set the wall particles' flags by
their fluid neighbours (:func:`make_wall_wetness_kernel`). ``pin`` (a particle index, or -1) is always flagged: the pressure reference p = 0 of a closed
tank, where no particle is a free surface.

``asymmetry`` (``numerics.free_surface = "asymmetry"``, after Khayyer, Gotoh & Shao 2009 and
Tanaka & Masunaga 2010) adds a neighbour-distribution test for the liquid: a particle with
n*_i < beta n0 is flagged only if its neighbourhood is one-sided as well,

    F_i = l0 |sum_j r_ij / |r_ij|^2 w(r_ij)| / n*_i  >  delta     (numerics.surface_asymmetry),

so interior particles of an expanded or disordered region (low n*, neighbours all round) keep
their pressure instead of becoming Dirichlet holes. F_i = 0 inside a full lattice; a particle on
a flat free surface of the ideal lattice has F_i of about 0.6 (2D, r_e = 2.1 l0).

The kernel writes only particle i's entries, so it may be split over CPU threads
(cpu_threads.py: the trailing ``thread_offset, thread_stride``); the flagged particles are counted for the
step's report (the fluid particles only) by a separate kernel, :func:`make_flag_count_kernel`.
"""

import functools

import warp as wp

from .common import grid_point_func, particle_of, vec_type
from .operators import make_operators


@functools.lru_cache(maxsize=None)
def make_number_density_kernel(kernel_name: str, scalar, order: str = "cells",
                               asymmetry: bool = False):
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    particle = particle_of(order)

    @wp.kernel(module="unique")
    def number_density(grid: wp.uint64, count: int, x: wp.array(dtype=vec), re: scalar,
                       threshold: scalar, n_fluid: int, l0_delta: vec, pin: int,
                       n: wp.array(dtype=scalar),
                       free_surface: wp.array(dtype=wp.int32), thread_offset: int,
                       thread_stride: int):
        i = particle(grid, wp.tid() * thread_stride + thread_offset, count)
        if i < 0:
            return
        s = ops.number_density_sum(grid, x, re, i)
        n[i] = s
        surface = s < threshold
        if wp.static(asymmetry):
            if surface and i < n_fluid:
                g = ops.concentration_gradient_sum(grid, x, re, i)
                surface = l0_delta[0] * wp.length(g) > l0_delta[1] * s
        if i == pin:
            surface = True  # the pressure reference of a closed domain (model.pressure_pin)
        flag = wp.int32(0)
        if surface:
            flag = wp.int32(1)
        free_surface[i] = flag

    return number_density


WET_RULES = ("wet_wall", "wet_layer")


@functools.lru_cache(maxsize=None)
def make_wall_wetness_kernel(scalar, rule: str):
    """The wall particles' flags of the wet boundaries, after the step's flag kernel (this one or
    kernels/surface_test.py), from their fluid neighbours (liquid, or gas in a multiphase scene)
    within the number-density radius:

    - ``wet_wall``: a wall particle is flagged only when it is dry, with no fluid particle within
      r_e: a wall beside liquid is never Dirichlet, however thin the film;
    - ``wet_layer``: a wall particle that the density test flagged keeps pressure (flag cleared)
      when a fluid particle that is not a free surface lies within r_e. A wall beside submerged
      liquid is therefore never Dirichlet, while one beside only the free-surface row (above a
      still surface, or under a film one particle thick) keeps the density test, as on the wall
      layer; on the wet_wall rule the wall column up to 2 l0 above still water carried
      130-430 Pa (docs/validation.md).

    Launched over the wall layer, ``tid`` = i - n_fluid; it reads the fluid's flags only, so it
    may run in one launch."""
    if rule not in WET_RULES:
        raise ValueError(f"unknown wall wetness rule {rule!r}; use one of {WET_RULES}")
    vec = vec_type(scalar)
    grid_point = grid_point_func(scalar)
    submerged = rule == "wet_layer"

    @wp.kernel(module="unique")
    def wall_wetness(grid: wp.uint64, x: wp.array(dtype=vec), re: scalar, n_fluid: int,
                     free_surface: wp.array(dtype=wp.int32)):
        i = n_fluid + wp.tid()
        if wp.static(submerged):
            if free_surface[i] == 0:
                return
        xi = x[i]
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j < n_fluid:
                if wp.length(x[j] - xi) < re:
                    if wp.static(submerged):
                        if free_surface[j] == 0:
                            free_surface[i] = wp.int32(0)
                            return
                    else:
                        free_surface[i] = wp.int32(0)
                        return
        if wp.static(not submerged):
            free_surface[i] = wp.int32(1)  # dry

    return wall_wetness


@functools.lru_cache(maxsize=None)
def make_flag_count_kernel():
    """``count_out[0] += 1`` for each of the first ``count`` flags that is set (not split)."""

    @wp.kernel(module="unique")
    def count_flags(flags: wp.array(dtype=wp.int32), count_out: wp.array(dtype=int)):
        if flags[wp.tid()] != 0:
            wp.atomic_add(count_out, 0, 1)

    return count_flags
