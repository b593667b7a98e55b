"""Pressure correction (paper Eq. 16, 17; docs/method.md section 4, step 4), and the optional
clamp of negative pressures before it.

    u'_i = -dt / rho_i <grad p>_i,  <grad p>_i = d/n0 sum_j (p_j - p_min,i) r_ij/|r_ij|^2 w(r_ij)
    u_i  = u*_i + u'_i,   x_i = x*_i + dt u'_i

over the pressure neighbours (j < n_pressure, gradient radius), with p_min,i the smallest pressure
in i's neighbourhood (Koshizuka & Oka 1996). One neighbour loop finds p_min,i and sums
sum_j (p_j - p_i) e_ij and sum_j e_ij (e_ij = r_ij w / |r_ij|^2); the gradient is then the first
plus (p_i - p_min,i) times the second (the same sum, one pass instead of two). With the mirror wall boundary (``boundary =
"mirror"``) every solid neighbour (wall layer and dummies) carries p_j = p_i + rho_i g . r_ij, as
in the PPE rows (kernels/assembly.py). ``numerics.clamp_negative_pressure`` sets p =
max(p, 0) first (MPS practice; it changes results after impacts, so it is a setting).
"""

import functools

import warp as wp

from .common import grid_point_func, particle_of, vec_type
from .operators import make_operators


GRADIENTS = ("pmin", "cmps", "plain")
INTERFACE_PRESSURES = ("pair_density", "hu_adams")


@functools.lru_cache(maxsize=None)
def pressure_funcs(kernel_name: str, scalar, boundary: str = "wall_layer",
                   gradient: str = "pmin", variable_density: bool = False,
                   interface: str = "pair_density"):
    """The ``wp.func``s of the pressure gradient, specialised on the variants (see
    :func:`make_correction_kernel`): ``neighbour_pmin`` (p_min,i over the neighbours within r_e,
    mirror pressures of solid neighbours included) and ``gradient_sum`` (the sum without d/n0)."""
    if interface not in INTERFACE_PRESSURES:
        raise ValueError(f"unknown interface pressure {interface!r}; use one of "
                         f"{INTERFACE_PRESSURES}")
    hu_adams = variable_density and interface == "hu_adams"
    vec = vec_type(scalar)
    weight = make_operators(kernel_name, scalar).weight
    grid_point = grid_point_func(scalar)
    mirror = boundary != "wall_layer"  # solid non-unknowns carry mirror pressure
    cmps, plain, variable = gradient == "cmps", gradient == "plain", variable_density
    zero = scalar(0.0)

    @wp.func
    def neighbour_pmin(grid: wp.uint64, x: wp.array(dtype=vec), p: wp.array(dtype=scalar),
                       n_unknowns: int, re: scalar, rho_g: vec, i: int) -> scalar:
        xi = x[i]
        pi = p[i]
        pmin = pi
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            rij = x[j] - xi
            if wp.length(rij) < re:
                if j < n_unknowns:
                    pmin = wp.min(pmin, p[j])
                elif wp.static(mirror):
                    pmin = wp.min(pmin, pi + wp.dot(rho_g, rij))
        return pmin

    @wp.func
    def gradient_sum(grid: wp.uint64, x: wp.array(dtype=vec), p: wp.array(dtype=scalar),
                     pmin: wp.array(dtype=scalar), rho: wp.array(dtype=scalar), n_unknowns: int,
                     n_fluid: int, re: scalar, rho_g: vec, i: int) -> vec:
        # One pass over the neighbours (the pmin gradient's minimum is found in the same loop):
        #   sum_j (p_j - p^_i) c_ij e_ij = sum_j (p_j - p_i) c_ij e_ij + (p_i - p^_i) sum_j c_ij e_ij
        # with e_ij = r_ij w / |r_ij|^2 and c_ij the pair's inverse density (1 in one density);
        # p^_i = p_min,i (pmin), p_min from the array (cmps) or p_i (plain).
        xi = x[i]
        pi = p[i]
        hat_i = pi
        if wp.static(cmps):
            hat_i = pmin[i]
        low = pi  # p_min,i over the neighbours within re (mirror pressures of solids included)
        grad = vec()  # sum (p_j - p_i) c_ij e_ij  (cmps: the antisymmetric pair term)
        ones = vec()  # sum c_ij e_ij
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            solid = j >= n_unknowns
            if j != i and (wp.static(mirror) or not solid):
                rij = x[j] - xi
                r2 = wp.dot(rij, rij)
                w = weight(wp.sqrt(r2), re)
                if w > zero and r2 > zero:
                    pj = pi + wp.dot(rho_g, rij)  # the mirror pressure of a solid neighbour
                    hat_j = hat_i
                    if not solid:
                        pj = p[j]
                        if wp.static(not cmps and not plain):
                            low = wp.min(low, pj)
                        if wp.static(hu_adams):
                            # the inter-particle pressure p~_ij = (rho_j p_i + rho_i p_j) /
                            # (rho_i + rho_j) at the pair's midpoint: j enters as 2 p~_ij - p_i
                            ptil = (rho[j] * pi + rho[i] * pj) / (rho[i] + rho[j])
                            pj = scalar(2.0) * ptil - pi
                        if wp.static(cmps):
                            hat_j = pmin[j]
                    elif wp.static(not cmps and not plain):
                        low = wp.min(low, pj)
                    factor = pj - hat_i  # pmin: hat_i = p_i here, p_min,i enters below
                    if wp.static(cmps):
                        factor = pi + pj - hat_i - hat_j
                    inv = scalar(1.0)
                    if wp.static(variable):
                        inv = scalar(1.0) / rho[i]  # a solid neighbour's mirror pressure
                        if not solid and not wp.static(hu_adams):
                            inv = scalar(2.0) / (rho[i] + rho[j])  # the PPE's pair density
                        factor = factor * inv
                    grad += rij * (factor * w / r2)
                    if wp.static(not cmps and not plain):
                        ones += rij * (inv * w / r2)
        if wp.static(not cmps and not plain):
            grad += ones * (pi - low)
        return grad

    return neighbour_pmin, gradient_sum


@functools.lru_cache(maxsize=None)
def make_pressure_minimum_kernel(kernel_name: str, scalar, boundary: str = "wall_layer",
                                 variable_density: bool = False):
    """p_min,i of the first ``count`` particles, stored (the CMPS gradient needs it for every
    neighbour). With the mirror boundaries a solid neighbour enters with p_i + rho_i g . r_ij:
    rho_i the phase density, or with ``variable_density`` the PPE's (smoothed) density of
    particle i (the ``rho`` array), as the PPE rows and the gradient take it."""
    vec = vec_type(scalar)
    neighbour_pmin, _ = pressure_funcs(kernel_name, scalar, boundary)
    if variable_density:
        @wp.kernel(module="unique")
        def pressure_minimum_rho(grid: wp.uint64, count: int, x: wp.array(dtype=vec),
                                 p: wp.array(dtype=scalar), rho: wp.array(dtype=scalar),
                                 n_unknowns: int, re: scalar, gravity: vec,
                                 pmin_out: wp.array(dtype=scalar)):
            i = wp.tid()
            if i >= count:
                return
            pmin_out[i] = neighbour_pmin(grid, x, p, n_unknowns, re, rho[i] * gravity, i)

        return pressure_minimum_rho

    @wp.kernel(module="unique")
    def pressure_minimum(grid: wp.uint64, count: int, x: wp.array(dtype=vec),
                         p: wp.array(dtype=scalar), phase: wp.array(dtype=wp.int32),
                         phase_density: wp.array(dtype=scalar), n_unknowns: int, re: scalar,
                         gravity: vec, pmin_out: wp.array(dtype=scalar)):
        i = wp.tid()
        if i >= count:
            return
        pmin_out[i] = neighbour_pmin(grid, x, p, n_unknowns, re,
                                     phase_density[phase[i]] * gravity, i)

    return pressure_minimum


@functools.lru_cache(maxsize=None)
def make_correction_kernel(kernel_name: str, scalar, order: str = "cells",
                           boundary: str = "wall_layer", gradient: str = "pmin",
                           corrective_matrix: bool = False, variable_density: bool = False,
                           interface: str = "pair_density"):
    """Variants: ``gradient`` pmin (Koshizuka & Oka 1996), cmps (Khayyer & Gotoh 2008: the
    antisymmetric pair term (p_i + p_j) - (p_min,i + p_min,j), momentum-conserving for equal
    masses; note that on a regular lattice p_min is p shifted by a constant, so this pair term
    is the same for every neighbour of a linear field and the hydrostatic gradient vanishes) or
    plain (p_j - p_i, the consistent gradient without the stabilising minimum; meant with
    particle shifting); ``corrective_matrix``: the gradient multiplied by C_i = (sum_j w r_ij
    r_ij^T / |r_ij|^2)^-1 instead of d/n0 (a first-order-consistent gradient, Khayyer & Gotoh
    2011; the plain d/n0 normalisation is kept at the flagged free-surface particles, whose
    one-sided neighbourhoods make C_i ill-conditioned (corrected there, the 3D dam break at
    l0 = 0.015 m threw a jet out of the domain at t = 0.67 s), and wherever C_i is near
    singular);
    ``variable_density``: -(1/rho) grad p as d/n0 sum_j (p_j - p_min,i) 2/(rho_i + rho_j)
    r_ij/|r_ij|^2 w (the pair's inverse density as in the PPE, kernels/assembly.py, wall-layer
    neighbours included; the fluid particle's own density beside a solid of mirror pressure);
    with ``interface = "hu_adams"`` instead (1/rho_i) d/n0 sum_j (2 p~_ij - p_i - p_min,i)
    r_ij/|r_ij|^2 w with the inter-particle pressure p~_ij = (rho_j p_i + rho_i p_j) /
    (rho_i + rho_j) (Hu & Adams 2006, J. Comput. Phys. 213:844): the same sum between
    particles of one density, while across a liquid-gas pair the liquid particle sees the
    gas's pressure at the pair's midpoint (docs/validation.md: it removes the interface's
    half-spacing offset of still water under air)."""
    if gradient not in GRADIENTS:
        raise ValueError(f"unknown pressure gradient {gradient!r}; use one of {GRADIENTS}")
    vec = vec_type(scalar)
    particle = particle_of(order)
    _, gradient_sum = pressure_funcs(kernel_name, scalar, boundary, gradient, variable_density,
                                     interface)
    variable = variable_density
    corrected = make_corrected_gradient(kernel_name, scalar)

    @wp.kernel(module="unique")
    def pressure_correction(grid: wp.uint64, count: int, x: wp.array(dtype=vec),
                            v: wp.array(dtype=vec), p: wp.array(dtype=scalar),
                            pmin: wp.array(dtype=scalar), phase: wp.array(dtype=wp.int32),
                            phase_density: wp.array(dtype=scalar), n_pressure: int, re: scalar,
                            grad_coef: scalar, gravity: vec, dim: int,
                            rho_particles: wp.array(dtype=scalar), n_fluid: int,
                            step: wp.array(dtype=wp.float64),
                            free_surface: wp.array(dtype=wp.int32),
                            x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec),
                            thread_offset: int, thread_stride: int):
        i = particle(grid, wp.tid() * thread_stride + thread_offset, count)
        if i < 0:
            return
        dt = scalar(step[0])
        rho = phase_density[phase[i]]
        if wp.static(variable):
            rho = rho_particles[i]
        grad = gradient_sum(grid, x, p, pmin, rho_particles, n_pressure, n_fluid, re,
                            rho * gravity, i)
        if wp.static(variable):
            rho = scalar(1.0)  # the pair densities are in the sum
        du = grad * (-dt * grad_coef / rho)
        if wp.static(corrective_matrix):
            du = corrected(grid, x, re, dim, i, grad, grad_coef, free_surface[i], -dt / rho, du)
        v_out[i] = v[i] + du
        x_out[i] = x[i] + dt * du

    return pressure_correction


@functools.lru_cache(maxsize=None)
def make_corrected_gradient(kernel_name: str, scalar):
    """``corrected(grid, x, re, dim, i, grad, grad_coef, flagged, factor, plain)``: the gradient
    sum ``grad`` of particle i through the corrective matrix, (C_i^-1 grad) factor, where i is
    not flagged free surface and C_i is well conditioned (|det C_i| above a quarter of the ideal
    lattice's (n0 / d)^d = grad_coef^-d); else ``plain`` (the caller's d/n0 result). The pressure
    correction and, with the same gradient, the csf force (kernels/surface_tension.py) take it.
    C_i^-1 is the inverse of sum_j r_ij w / |r_ij|^2 (x) r_ij over i's neighbours within ``re``
    (1 in the unused z entry in 2D)."""
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    grid_point = grid_point_func(scalar)
    mat3 = wp.types.matrix((3, 3), scalar)

    @wp.func
    def moment_matrix(grid: wp.uint64, x: wp.array(dtype=vec), re: scalar, dim: int,
                      i: int) -> mat3:
        c = mat3()
        query = wp.hash_grid_query(grid, grid_point(x[i]), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            c += wp.outer(ops.pair_gradient(x, i, j, re), x[j] - x[i])
        if dim == 2:
            c[2, 2] = scalar(1.0)
        return c

    @wp.func
    def corrected(grid: wp.uint64, x: wp.array(dtype=vec), re: scalar, dim: int, i: int,
                  grad: vec, grad_coef: scalar, flagged: wp.int32, factor: scalar,
                  plain: vec) -> vec:
        out = plain
        if flagged == 0:
            c = moment_matrix(grid, x, re, dim, i)
            # |det C| against the ideal lattice's (n0 / d)^d: keep d/n0 where C is near singular
            scale = scalar(1.0) / grad_coef
            ref = scale * scale
            if dim == 3:
                ref = ref * scale
            if wp.abs(wp.determinant(c)) > scalar(0.25) * ref:
                out = (wp.inverse(c) * grad) * factor
        return out

    return corrected


@functools.lru_cache(maxsize=None)
def make_clamp_kernel(scalar):
    zero = scalar(0.0)

    @wp.kernel(module="unique")
    def clamp_negative(p: wp.array(dtype=scalar)):
        i = wp.tid()
        p[i] = wp.max(p[i], zero)

    return clamp_negative
