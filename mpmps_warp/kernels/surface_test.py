"""Free-surface tests beyond the paper's, with an optional hysteresis (docs/method.md section 4,
step 2; results/surface_noise_2026-12-15/README.md for the measurements behind them).

The default test (kernels/density.py, ``numerics.free_surface = "number_density"``) flags a
particle where n*_i < beta n0. In still water (scenarios/hydrostatic.py, 2D, l0 = 0.01 m) the
interior number density spreads by about 3 % after 0.5 s, and interior particles deep below the
surface (down to the floor, 28 l0) cross 0.97 n0 and back: 5.7 of the 6.9 flag changes per step
are such interior "holes", each a Dirichlet p = 0 row in the deep liquid, and they account for
most of the floor pressure's step-to-step jumps (freezing the flags cut the jumps 22 fold).

This kernel computes n*_i as the default one does (the same sum, bitwise) and flags with

- ``test = "neighbour_count"`` (``numerics.free_surface = "neighbour_count"``): the number
  density and the neighbour count together, after Tanaka & Masunaga (2010, J. Comput. Phys.
  229:4279, the neighbour-number criterion) and the combined criterion of Lee et al. (2011,
  Comput. Methods Appl. Mech. Engrg. 200:1113):

      free surface:  n*_i < beta_s n0   or   (n*_i < beta n0   and   N_i < beta_N N0)

  N_i the particles (fluid, wall and dummy) within the number-density radius, N0 that of the
  ideal lattice (12 in 2D, 32 in 3D at r_e = 2.1 l0), beta_N = ``numerics.surface_neighbours``,
  beta_s = ``numerics.surface_definite`` (Lee et al.'s 0.80: below it a particle is surface
  whatever its neighbour count; the top layer of the ideal 2D lattice has n* = 0.75 n0, 0.685 n0
  at a wall, the second layer 1.00 n0).
  On the ideal lattice a particle of the top layer has N = 8 of 12 (2D; 22 of 32 in 3D), one of
  the second layer 11 of 12 (31 of 32), so beta_N = 0.85 flags the top layer only, whatever its
  n*; an interior particle of a disordered region keeps its 11-13 neighbours and its pressure.
- ``test = "number_density"`` or ``"asymmetry"``: the tests of kernels/density.py, here only
  with a hysteresis.

``hysteresis`` (``numerics.surface_hysteresis`` = h > 0): the number-density threshold depends
on the particle's flag of the previous step (``previous``): a particle that was not flagged is
flagged when n*_i < (beta - h) n0, one that was flagged is released only when n*_i >=
(beta + h) n0, so a particle whose n* hovers about beta n0 no longer changes its flag from step
to step (a Schmitt trigger; the same idea as the two thresholds of Lee et al. 2011, applied in
time). The other tests (neighbour count, asymmetry) are applied without a band.

The pin is treated as in kernels/density.py (always flagged), and the wet wall boundaries' wall
flags are set after this kernel (kernels/density.py, make_wall_wetness_kernel). One thread per particle writes only particle i's entries,
so the kernel may be split over CPU threads (trailing ``thread_offset, thread_stride``).
"""

import functools

import warp as wp

from .common import grid_point_func, particle_of, vec_type
from .operators import make_operators

TESTS = ("number_density", "asymmetry", "neighbour_count")


@functools.lru_cache(maxsize=None)
def surface_params_struct(scalar):
    @wp.struct
    class SurfaceParams:
        re: scalar  # m, number-density radius
        enter: scalar  # (beta - h) n0: an unflagged particle is flagged below it
        release: scalar  # (beta + h) n0: a flagged particle is released at or above it
        neighbours: scalar  # beta_N N0 (neighbour_count)
        definite: scalar  # beta_s n0 (neighbour_count): surface below it whatever N_i
        l0: scalar  # m (asymmetry)
        delta: scalar  # asymmetry threshold
        n_fluid: int
        pin: int

    return SurfaceParams


@functools.lru_cache(maxsize=None)
def make_surface_test_kernel(kernel_name: str, scalar, test: str, hysteresis: bool,
                             order: str = "cells"):
    if test not in TESTS:
        raise ValueError(f"unknown free-surface test {test!r}; use one of {TESTS}")
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    particle = particle_of(order)
    grid_point = grid_point_func(scalar)
    Params = surface_params_struct(scalar)
    count_test = test == "neighbour_count"
    asym_test = test == "asymmetry"
    zero = scalar(0.0)

    @wp.func
    def neighbour_count(grid: wp.uint64, x: wp.array(dtype=vec), re: scalar, i: int) -> scalar:
        xi = x[i]
        c = zero
        for j in wp.hash_grid_query(grid, grid_point(xi), wp.float32(re)):
            if j != i:
                if wp.length(x[j] - xi) < re:
                    c += scalar(1.0)
        return c


    @wp.kernel(module="unique")
    def surface_test(grid: wp.uint64, count: int, x: wp.array(dtype=vec), prm: Params,
                     previous: wp.array(dtype=wp.int32), n: wp.array(dtype=scalar),
                     free_surface: wp.array(dtype=wp.int32), thread_offset: int,
                     thread_stride: int):
        i = particle(grid, wp.tid() * thread_stride + thread_offset, count)
        if i < 0:
            return
        s = ops.number_density_sum(grid, x, prm.re, i)
        n[i] = s
        threshold = prm.enter
        if wp.static(hysteresis):
            if previous[i] != 0:
                threshold = prm.release
        surface = s < threshold
        if wp.static(count_test):
            if surface and i < prm.n_fluid and s >= prm.definite:
                surface = neighbour_count(grid, x, prm.re, i) < prm.neighbours
        if wp.static(asym_test):
            if surface and i < prm.n_fluid:
                g = ops.concentration_gradient_sum(grid, x, prm.re, i)
                surface = prm.l0 * wp.length(g) > prm.delta * s
        if i == prm.pin:
            surface = True
        flag = wp.int32(0)
        if surface:
            flag = wp.int32(1)
        free_surface[i] = flag

    return surface_test
