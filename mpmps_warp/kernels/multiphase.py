"""Multiphase kernels (method.md section 5): density smoothing across the liquid-gas interface and
the interphase momentum exchange (drag, lift, virtual mass).

Density smoothing (Khayyer & Gotoh 2013; also Duan et al. 2017): the PPE and the pressure gradient
of a variable-density scene use, for each fluid particle,

    rho~_i = (rho_i + sum_{j fluid} rho_j w~_ij) / (1 + sum_{j fluid} w~_ij),
    w~ = (1 - q^2)^3, q = r / r_e (number-density radius),

so the density jumps from 1000 to 1.2 kg/m^3 over about two particle spacings instead of one.
A wall-layer particle takes the density of the fluid around it, rho~_w = sum_{j fluid} rho_j w~_wj /
sum_{j fluid} w~_wj (with or without the fluid's smoothing), and every pair of the PPE and the
gradient, wall pairs included, couples with 2 / (rho~_i + rho~_j) (kernels/assembly.py).

Interphase exchange between a liquid particle i and a gas particle j (the "pair"; the gas, the
lighter phase, is the carrier c and the liquid the dispersed phase d), each an equal and opposite
pair force, so total momentum is conserved to round-off (equal particle volumes l0^d):

    du_i = dt d/n0 sum_j F_ij w(r_ij) / rho_i,    du_j gets -F_ij / rho_j,   F_ij on i:

- drag, Schiller & Naumann (1935): F = c_ij (u_j - u_i), c_ij = 18 mu_c f(Re) / D^2,
  Re = rho_c |u_j - u_i| D / mu_c, f = 1 + 0.15 Re^0.687 (Re <= 1000), 0.44 Re / 24 above,
  D = l0 (the particle size): c_ij is the same number seen from i and from j;
- lift, C_L = 0.5: F on the dispersed particle = -C_L rho_c (u_c - u_d) x omega_c, with omega_c
  the carrier particle's vorticity (the seed paper prints a dot; the lift force is the cross product);
- virtual mass, C_VM = 0.5: F on the dispersed particle = C_VM rho_c (a_c - a_d), a = Du/Dt of
  the last step ((u^n - u^{n-1}) / dt^{n-1}).

All use the gradient radius. The exchange is explicit (on u*, after the viscous step).
"""

import functools

import warp as wp

from .common import grid_point_func, vec_type
from .operators import make_operators
from .weights import make_weight

LIQUID, GAS, SOLID = 0, 1, 2


@functools.lru_cache(maxsize=None)
def make_density_smoothing_kernel(scalar, smooth_fluid: bool = True):
    """rho~ of every pressure particle. Fluid: (M15) (``smooth_fluid``) or its own phase density.
    Wall layer: the fluid around it, sum_F rho_j w~_wj / sum_F w~_wj (its PPE density where no
    fluid is within r_e), so a wall beside the liquid carries the liquid's density, a wall beside
    the gas the gas's, and one at the contact line the interface's (method.md (M13))."""
    vec = vec_type(scalar)
    grid_point = grid_point_func(scalar)

    @wp.kernel(module="unique")
    def smooth_density(grid: wp.uint64, x: wp.array(dtype=vec), phase: wp.array(dtype=wp.int32),
                       phase_density: wp.array(dtype=scalar), ppe_density: wp.array(dtype=scalar),
                       n_fluid: int, re: scalar, out: wp.array(dtype=scalar)):
        i = wp.tid()
        xi = x[i]
        fluid = i < n_fluid
        num = scalar(0.0)
        den = scalar(0.0)
        if fluid:
            num = phase_density[phase[i]]
            den = scalar(1.0)
            if wp.static(not smooth_fluid):
                out[i] = num
                return
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j != i and j < n_fluid:
                q = wp.length(x[j] - xi) / re
                if q < scalar(1.0):
                    a = scalar(1.0) - q * q
                    w = a * a * a
                    num += w * phase_density[phase[j]]
                    den += w
        if den > scalar(0.0):
            out[i] = num / den
        else:
            out[i] = ppe_density[i]

    return smooth_density


@functools.lru_cache(maxsize=None)
def make_acceleration_kernel(scalar):
    """a = (u - u_prev) / dt_prev for the fluid, then u_prev = u (start of a step)."""
    vec = vec_type(scalar)

    @wp.kernel(module="unique")
    def acceleration(v: wp.array(dtype=vec), v_prev: wp.array(dtype=vec),
                     step: wp.array(dtype=wp.float64), out: wp.array(dtype=vec)):
        i = wp.tid()
        dt = scalar(step[0])
        a = vec()
        if dt > scalar(0.0):
            a = (v[i] - v_prev[i]) / dt
        out[i] = a
        v_prev[i] = v[i]

    return acceleration


@functools.lru_cache(maxsize=None)
def make_vorticity_kernel(kernel_name: str, scalar):
    """omega_i = d/n0 sum_j r_ij x (u_j - u_i) / |r_ij|^2 w over the same phase's neighbours."""
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)

    @wp.kernel(module="unique")
    def vorticity(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                  phase: wp.array(dtype=wp.int32), n_fluid: int, re: scalar, coef: scalar,
                  out: wp.array(dtype=vec)):
        i = wp.tid()
        s = vec()
        for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
            if j < n_fluid and phase[j] == phase[i]:
                s += wp.cross(ops.pair_gradient(x, i, j, re), v[j] - v[i])
        out[i] = s * coef

    return vorticity


@functools.lru_cache(maxsize=None)
def make_interphase_kernel(kernel_name: str, scalar, drag: bool, lift: bool,
                           virtual_mass: bool):
    vec = vec_type(scalar)
    weight = make_weight(kernel_name, scalar)
    grid_point = grid_point_func(scalar)
    zero = scalar(0.0)

    @wp.func
    def drag_coefficient(du: vec, rho_c: scalar, mu_c: scalar, size: scalar) -> scalar:
        re_p = rho_c * wp.length(du) * size / wp.max(mu_c, scalar(1e-30))
        f = scalar(1.0) + scalar(0.15) * wp.pow(re_p, scalar(0.687))
        if re_p > scalar(1000.0):
            f = scalar(0.44) * re_p / scalar(24.0)
        return scalar(18.0) * mu_c * f / (size * size)

    @wp.kernel(module="unique")
    def interphase(grid: wp.uint64, x: wp.array(dtype=vec), x_base: wp.array(dtype=vec),
                   v: wp.array(dtype=vec),
                   phase: wp.array(dtype=wp.int32), kind: wp.array(dtype=wp.int32),
                   phase_density: wp.array(dtype=scalar), phase_viscosity: wp.array(dtype=scalar),
                   vorticity: wp.array(dtype=vec), acceleration: wp.array(dtype=vec),
                   n_fluid: int, re: scalar, coef: scalar, size: scalar,
                   c_lift: scalar, c_vm: scalar, step: wp.array(dtype=wp.float64),
                   x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec)):
        i = wp.tid()
        xi = x[i]
        vi = v[i]
        pi = phase[i]
        rho_i = phase_density[pi]
        force = vec()
        query = wp.hash_grid_query(grid, grid_point(xi), wp.float32(re))
        j = int(0)
        while wp.hash_grid_query_next(query, j):
            if j < n_fluid and j != i:
                pj = phase[j]
                if kind[pj] != kind[pi]:
                    w = weight(wp.length(x[j] - xi), re)
                    if w > zero:
                        rho_j = phase_density[pj]
                        # the carrier is the lighter particle of the pair
                        c = j
                        d = i
                        if rho_i < rho_j:
                            c = i
                            d = j
                        rho_c = phase_density[phase[c]]
                        sign = scalar(1.0)  # the pair force acts on d; on c with the minus
                        if c == i:
                            sign = scalar(-1.0)
                        f = vec()
                        if wp.static(drag):
                            mu_c = rho_c * phase_viscosity[phase[c]]
                            f += (v[j] - vi) * drag_coefficient(v[j] - vi, rho_c, mu_c, size)
                        if wp.static(lift):
                            f += sign * (-c_lift * rho_c) * wp.cross(v[c] - v[d], vorticity[c])
                        if wp.static(virtual_mass):
                            f += sign * (c_vm * rho_c) * (acceleration[c] - acceleration[d])
                        force += f * w
        dt = scalar(step[0])
        du = force * (dt * coef / rho_i)
        v_out[i] = vi + du
        x_out[i] = x_base[i] + dt * du

    return interphase
