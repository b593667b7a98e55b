"""Bed roughness: a liquid-bed drag on the solid phases with a grain diameter d
(``Phase(kind="solid", grain_diameter=d)``; method.md section 5, after Kolahdoozan & Fayyaz
2009: the interphase drag closure with the bed grain diameter in Re and tau).

Every bed particle (wall or dummy particle of such a phase) carries one exposed grain of
diameter d (d <= l0). A liquid particle i feels its bed neighbours j through the drag closure of
kernels/multiphase.py (Schiller & Naumann 1935), the grain as the dispersed body:

    Re_ij = |u_j - u_i| d / nu_i,   f = 1 + 0.15 Re^0.687 (Re <= 1000),  0.44 Re / 24 above,
    tau   = rho_s d^2 / (18 mu_i),  c_ij = alpha rho_s f / tau = 3 pi mu_i d f / l0^3,
    alpha = (pi d^3 / 6) / l0^3     (the grain's share of its bed particle's volume; l0^3 in 2D
                                     too: the grain's drag is a force, not one per unit depth, so
                                     the 2D section is a slice of the 3D bed, method.md M24),

discretised as the paper's Eq. 10, du_i = dt d/n0 sum_j (c_ij / rho_i)(u_j - u_i) w_ij
(gradient radius), and integrated implicitly with f from the velocities before the stage, which
is stable for any dt and never reverses the relative velocity:

    u_i <- (u_i + dt sum_j k_ij u_j) / (1 + dt sum_j k_ij),   k_ij = d/n0 c_ij w_ij / rho_i,
    x*_i <- x*_i + dt (u_i(new) - u_i(old)).

At high Re a grain's drag is 0.22 rho (pi d^2 / 4) |u| u, i.e. a bed shear stress of about
0.17 rho u^2 (d / l0)^2 per bed particle area l0^(d-1). As d -> 0, c_ij -> 0: the wall of a smooth
solid (no-slip through the viscous term alone); a scene whose solids have no grain diameter has
no bed stage.
"""

import functools

import warp as wp

from .common import vec_type
from .multiphase import LIQUID
from .operators import make_operators


@functools.lru_cache(maxsize=None)
def make_bed_drag_kernel(kernel_name: str, scalar):
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    zero, one = scalar(0.0), scalar(1.0)
    three_pi = scalar(3.0 * 3.141592653589793)

    @wp.func
    def drag_factor(re_p: scalar) -> scalar:
        f = one + scalar(0.15) * wp.pow(re_p, scalar(0.687))
        if re_p > scalar(1000.0):
            f = scalar(0.44) * re_p / scalar(24.0)
        return f

    @wp.kernel(module="unique")
    def bed_drag(grid: wp.uint64, x: wp.array(dtype=vec), x_base: wp.array(dtype=vec),
                 v: wp.array(dtype=vec), phase: wp.array(dtype=wp.int32),
                 kind: wp.array(dtype=wp.int32), phase_viscosity: wp.array(dtype=scalar),
                 grain: wp.array(dtype=scalar), n_fluid: int, re: scalar, coef: scalar,
                 inv_volume: scalar, step: wp.array(dtype=wp.float64),
                 x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec)):
        i = wp.tid()
        vi = v[i]
        if kind[phase[i]] != LIQUID:
            v_out[i] = vi
            x_out[i] = x_base[i]
            return
        nu = phase_viscosity[phase[i]]
        k_sum = zero
        ku_sum = vec()
        for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
            if j >= n_fluid:
                d = grain[phase[j]]
                w = ops.pair_weight(x, i, j, re)
                if d > zero and w > zero:
                    du = v[j] - vi
                    f = drag_factor(wp.length(du) * d / wp.max(nu, scalar(1e-30)))
                    k = three_pi * nu * d * f * inv_volume * w  # c_ij w_ij / rho_i
                    k_sum += k
                    ku_sum += k * v[j]
        dt = scalar(step[0])
        k_sum = k_sum * coef
        vn = (vi + ku_sum * (coef * dt)) / (one + dt * k_sum)
        v_out[i] = vn
        x_out[i] = x_base[i] + dt * (vn - vi)

    return bed_drag
