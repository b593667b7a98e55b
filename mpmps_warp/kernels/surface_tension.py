"""Surface tension (method.md section 5: the last term of paper Eq. 9 and 16), two formulations
chosen by ``numerics.surface_tension_model``. Both add dt a_i to the predicted velocity u*
and dt^2 a_i to the predicted position x* (after the number density and the density smoothing,
before the PPE, so that the pressure solve balances them), only for scenes with
``physics.surface_tension = sigma``. Without the position term the correction's displacement
dt u' = -dt^2 a of a balanced interface would push it out by dt^2 a every step (a static droplet
at l0 = R/10 and dt = 0.44 of the capillary limit held 89 % of the Laplace jump instead of
99 %).

**csf**: the continuum surface force of Brackbill, Kothe & Zemach (1992, J. Comput. Phys.
100:335) with MPS operators, the form the seed paper cites (after Gotoh et al. 2002). The
colour C is 1 on liquid and 0 on gas particles; all sums use the Laplacian radius r_e and its
lattice constant n0:

    g_i = d/n0 sum_{j fluid} (C_j - C_i) r_ij / |r_ij|^2 w_ij        (liquid-gas interface)
    g_i = d/n0 sum_{j all}  r_ij / |r_ij|^2 w_ij                     (free surface: no gas)

(the second is the colour gradient with every particle at C = 1 and C = 0 beyond the liquid;
solids count as liquid there, a neutral wall, and are left out with gas). It is smoothed once,
g~_i = sum_j s_ij g_j / sum_j s_ij with s = (1 - (r/r_e)^2)^3 (j = i included). The interface
band is |g~_i| l0 >= BAND (BAND_FREE on a free surface, where the band is one-sided); there the
unit normal into the liquid is m_i = g~_i / |g~_i| and the curvature is kappa_i = -div m, taken as
the divergence in the band's tangent plane, normalised on the band's own neighbourhood
(P_i = I - m_i m_i^T; exact, (d - 1) / R, on a circle or sphere):

    kappa_i = -(d - 1) sum_{j band} (m_j - m_i) . P_i r_ij w_ij / |r_ij|^2
                       / sum_{j band} |P_i r_ij|^2 w_ij / |r_ij|^2,

then smoothed over the band, kappa~_i = sum_{j band} s_ij |g~_j| kappa_j / sum_{j band} s_ij
|g~_j|, for every particle within r_e of the band. On a free surface the band lies inside the
liquid, whose surface is about l0/2 farther out, so each kappa_j is first moved there,
kappa_j / (1 + kappa_j l0 / (2 (d - 1))) (a sphere's curvature at radius r + l0/2); across a
liquid-gas interface the band straddles the interface and is left as it is (its liquid side
carries kappa R = 1.04, its gas side 0.95 on a droplet of R = 10 l0: moving each side by an
estimated distance to the interface, (C~ - 1/2) / |g~|, overshot on the second layers).

The force sigma kappa grad C per unit volume is applied with the pressure gradient's own
operator (kernels/correction.py ``pressure_funcs``: pmin, cmps or plain, the wall boundary's
variant, the PPE's pair densities 2 / (rho~_i + rho~_j) with gas, the gradient radius) acting on
the Laplace pressure of i's neighbourhood, sigma kappa~_i C: the balanced-force principle of
Francois et al. (2006, J. Comput. Phys. 213:141),

    a_i = (d/n0) <grad (sigma kappa~_i C)>_i / rho,

so that the Laplace jump p = sigma kappa C + const cancels it particle by particle. On a free
surface C is 0 on the free-surface particles (where the PPE sets p = 0) and 1 inside. With
``numerics.csf_colour = "density"`` (a liquid-gas interface only) the colour of the force is the
smoothed density's, C~_i = (rho~_i - rho_g) / (rho_l - rho_g) clipped to [0, 1] (rho~ of
kernels/multiphase.py, rho_l the densest liquid phase, rho_g the lightest gas phase): the
density smoothing spreads the solved pressure over the first gas shells (0.14-0.18 and 0.07-0.08
of the jump at R .. R + l0/2 and R + l0/2 .. R + l0 on the 3D droplet), which a sharp C cannot
balance, so the pmin gradient of the liquid next to the interface needs a liquid pressure above
sigma kappa (3D droplet +5.8 % / +7.0 % at R = 4 / 6 l0); with C~ the force's Laplace field has
the same diffuse profile (+3.1 % / +1.0 %; docs/validation.md, issue 12). It is not the default:
Hysing's rising bubble (case 1, l0 = 1/40) rises faster with it (V_max +33 % against +20 %). Where
kappa~_i < 0 the field is sigma |kappa~_i| (1 - C), equal up to a constant, so that a
minimum-based gradient takes the minimum of the pressure field itself.

**potential**: the inter-particle force of Kondo, Koshizuka & Takimoto (2007, "Surface tension
model using inter-particle force in particle method", ASME/JSME FEDSM2007-37215): liquid
particles attract at l0 < r < r_e and repel below l0,

    F_ij = C_ij (r - l0)(r_e - r) r_ij / r,   the force of the potential
    P(r) = (r - 3/2 l0 + 1/2 r_e)(r - r_e)^2 / 3     (E_ij = -C_ij P(r_ij), E(r_e) = 0),

with C fixed by the work of separating two half-lattices, 2 sigma per unit area:
C = 2 sigma l0^(d-1) / S, S = sum_{k, k_z > 0} k_z P(|k| l0) over the lattice offsets k within
r_e (``potential_coefficient``). Liquid-liquid pairs take C, liquid-solid pairs C (1 + cos
theta) / 2 (Young's relation, theta = ``physics.contact_angle``), gas pairs none;
a_i = sum_j F_ij / (rho_i l0^d). The pair forces are equal and opposite (momentum is conserved
between liquid particles), and no normal or curvature is needed.
"""

import functools
import math

import numpy as np
import warp as wp

from .common import vec_type
from .correction import make_corrected_gradient, pressure_funcs
from .multiphase import GAS, LIQUID, SOLID
from .operators import make_operators

BAND = 0.1  # |grad C~| l0 at or above it: the interface band (csf, liquid-gas)
BAND_FREE = 0.2  # the same on a free surface (one-sided: about two particle layers)


def potential(r: np.ndarray, l0: float, re: float) -> np.ndarray:
    """Kondo et al.'s P(r) (m^3), 0 at and beyond r_e."""
    r = np.asarray(r, dtype=np.float64)
    return np.where(r < re, (r - 1.5 * l0 + 0.5 * re) * (r - re) ** 2 / 3.0, 0.0)


def potential_coefficient(sigma: float, dim: int, l0: float, re_over_l0: float) -> float:
    """C = 2 sigma l0^(d-1) / S: the lattice's work of separation across a plane is 2 sigma."""
    from ..geometry import lattice_offsets

    k = lattice_offsets(dim, re_over_l0)
    up = k[:, -1] > 0
    s = float(np.sum(k[up, -1] * potential(np.linalg.norm(k[up], axis=1) * l0, l0,
                                           re_over_l0 * l0)))
    return 2.0 * sigma * l0 ** (dim - 1) / s


def wall_factor(contact_angle_deg: float) -> float:
    """C_ls / C_ll = (1 + cos theta) / 2 (Young's relation)."""
    return 0.5 * (1.0 + math.cos(math.radians(contact_angle_deg)))


@functools.lru_cache(maxsize=None)
def make_csf_kernels(kernel_name: str, scalar, free_surface: bool, boundary: str = "wall_layer",
                     gradient: str = "pmin", variable_density: bool = False,
                     density_colour: bool = False, interface: str = "pair_density",
                     corrective_matrix: bool = False):
    """The csf model's kernels (``free_surface``: no gas), in launch order: colour gradient,
    its smoothing, curvature, curvature smoothing, colour field, force. ``boundary``,
    ``gradient``, ``variable_density`` and ``interface`` are the pressure gradient's variants
    (kernels/correction.py), which the force repeats on the colour field (a balanced force:
    the pressure and the surface force through one discrete gradient); ``density_colour``:
    the force's colour from the (smoothed) densities (``numerics.csf_colour = "density"``);
    ``corrective_matrix`` (``numerics.gradient_correction``): the force's gradient takes the
    pressure correction's C_i^-1 where the correction does (unflagged particles with a
    well-conditioned C_i), so that the balance holds with the corrected gradient too."""
    return (_make_curvature_kernels(kernel_name, scalar, free_surface)
            + _make_force_kernels(kernel_name, scalar, free_surface, boundary, gradient,
                                  variable_density, density_colour, interface,
                                  corrective_matrix))


@functools.lru_cache(maxsize=None)
def _csf_funcs(scalar):
    """The colour C_j, the smoothing weight s_ij and the curvature moved out to a surface."""
    vec = vec_type(scalar)
    zero, one = scalar(0.0), scalar(1.0)

    @wp.func
    def colour(kind: wp.array(dtype=wp.int32), phase: wp.array(dtype=wp.int32), j: int) -> scalar:
        if kind[phase[j]] == LIQUID:
            return one
        return zero

    @wp.func
    def smoothing(x: wp.array(dtype=vec), i: int, j: int, re: scalar) -> scalar:
        """(1 - q^2)^3, q = r / r_e: finite at r = 0, so a particle keeps its own value."""
        q = wp.length(x[j] - x[i]) / re
        a = wp.max(one - q * q, zero)
        return a * a * a

    @wp.func
    def at_surface(k: scalar, delta: scalar, dim: int) -> scalar:
        """A sphere's curvature k at a particle, moved a distance delta outwards to the
        surface: k / (1 + k delta / (d - 1)); 0 where that is ill-defined."""
        q = one + k * delta / scalar(dim - 1)
        out = zero
        if q > scalar(0.5):
            out = k / q
        return out

    return colour, smoothing, at_surface


@functools.lru_cache(maxsize=None)
def _make_curvature_kernels(kernel_name: str, scalar, free_surface: bool):
    """Colour gradient, its smoothing, the curvature and its smoothing over the band."""
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    zero = scalar(0.0)
    colour, smoothing, at_surface = _csf_funcs(scalar)

    @wp.kernel(module="unique")
    def colour_gradient(grid: wp.uint64, x: wp.array(dtype=vec), phase: wp.array(dtype=wp.int32),
                        kind: wp.array(dtype=wp.int32), n_fluid: int, re: scalar, coef: scalar,
                        out: wp.array(dtype=vec)):
        i = wp.tid()
        g = vec()
        if wp.static(free_surface):
            g = ops.concentration_gradient_sum(grid, x, re, i)
        else:
            ci = colour(kind, phase, i)
            for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
                if j < n_fluid:
                    g += ops.pair_gradient(x, i, j, re) * (colour(kind, phase, j) - ci)
        out[i] = g * coef

    @wp.kernel(module="unique")
    def smooth_gradient(grid: wp.uint64, x: wp.array(dtype=vec), g: wp.array(dtype=vec),
                        n_fluid: int, re: scalar, out: wp.array(dtype=vec)):
        """g~_i = sum_j s_ij g_j / sum_j s_ij over the fluid (j = i included, s_ii = 1)."""
        i = wp.tid()
        num = vec()
        den = zero
        for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
            if j < n_fluid:
                s = smoothing(x, i, j, re)
                num += g[j] * s
                den += s
        out[i] = num / den

    @wp.kernel(module="unique")
    def curvature(grid: wp.uint64, x: wp.array(dtype=vec), g: wp.array(dtype=vec), n_fluid: int,
                  re: scalar, band: scalar, dim: int, out: wp.array(dtype=scalar)):
        i = wp.tid()
        k = zero
        if wp.length(g[i]) >= band:
            mi = wp.normalize(g[i])
            num = zero
            den = zero
            for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
                r = x[j] - x[i]
                r2 = wp.dot(r, r)
                if j < n_fluid and r2 > zero and wp.length(g[j]) >= band:
                    w = ops.pair_weight(x, i, j, re) / r2
                    t = r - mi * wp.dot(mi, r)  # P_i r_ij
                    num += wp.dot(wp.normalize(g[j]) - mi, t) * w
                    den += wp.dot(t, t) * w
            if den > zero:
                k = -scalar(dim - 1) * num / den
        out[i] = k

    @wp.kernel(module="unique")
    def smooth_curvature(grid: wp.uint64, x: wp.array(dtype=vec), g: wp.array(dtype=vec),
                         kappa: wp.array(dtype=scalar), n_fluid: int, re: scalar, band: scalar,
                         half_l0: scalar, dim: int, out: wp.array(dtype=scalar)):
        """kappa~_i = sum_{j band} s_ij |g_j| K_j / sum_{j band} s_ij |g_j| for every particle
        within r_e of the band; K_j = kappa_j across a liquid-gas interface, kappa_j moved l0/2
        out to a free surface."""
        i = wp.tid()
        num = zero
        den = zero
        for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
            gj = zero
            if j < n_fluid:
                gj = wp.length(g[j])
            if gj >= band:
                k = kappa[j]
                if wp.static(free_surface):
                    k = at_surface(k, half_l0, dim)
                s = smoothing(x, i, j, re) * gj
                num += s * k
                den += s
        k = zero
        if den > zero:
            k = num / den
        out[i] = k

    return colour_gradient, smooth_gradient, curvature, smooth_curvature


@functools.lru_cache(maxsize=None)
def _make_force_kernels(kernel_name: str, scalar, free_surface: bool, boundary: str,
                        gradient: str, variable_density: bool, density_colour: bool = False,
                        interface: str = "pair_density", corrective_matrix: bool = False):
    """The colour field C (and 1 - C) and the balanced force through the pressure gradient."""
    vec = vec_type(scalar)
    zero, one = scalar(0.0), scalar(1.0)
    colour = _csf_funcs(scalar)[0]
    _, gradient_sum = pressure_funcs(kernel_name, scalar, boundary, gradient, variable_density,
                                     interface)
    corrected = make_corrected_gradient(kernel_name, scalar)

    @wp.kernel(module="unique")
    def colour_field(phase: wp.array(dtype=wp.int32), kind: wp.array(dtype=wp.int32),
                     surface: wp.array(dtype=wp.int32), rho: wp.array(dtype=scalar),
                     rho_gas: scalar, rho_liquid: scalar, out: wp.array(dtype=scalar),
                     complement: wp.array(dtype=scalar)):
        """C_i: 1 on liquid, 0 on gas; on a free surface 1 inside, 0 on the surface particles
        (where the PPE sets p = 0); with the density colour (rho~_i - rho_g) / (rho_l - rho_g)
        in [0, 1]; and 1 - C_i."""
        i = wp.tid()
        c = colour(kind, phase, i)
        if wp.static(free_surface):
            if surface[i] != 0:
                c = zero
        elif wp.static(density_colour):
            c = wp.clamp((rho[i] - rho_gas) / (rho_liquid - rho_gas), zero, one)
        out[i] = c
        complement[i] = one - c

    @wp.kernel(module="unique")
    def csf_force(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                  c: wp.array(dtype=scalar), c_min: wp.array(dtype=scalar),
                  cbar: wp.array(dtype=scalar), cbar_min: wp.array(dtype=scalar),
                  kappa: wp.array(dtype=scalar), rho: wp.array(dtype=scalar),
                  phase: wp.array(dtype=wp.int32), phase_density: wp.array(dtype=scalar),
                  n_fluid: int, re: scalar, coef: scalar, sigma: scalar,
                  step: wp.array(dtype=wp.float64), surface: wp.array(dtype=wp.int32),
                  dim: int, x_out: wp.array(dtype=vec), v_out: wp.array(dtype=vec)):
        """u*_i += dt (coef / rho) <grad (sigma kappa~_i C)>_i, the pressure gradient's operator
        on the Laplace pressure sigma kappa~_i C of i's neighbourhood; for kappa~_i < 0 as
        sigma |kappa~_i| (1 - C), which differs by a constant, so that a minimum-based
        gradient takes the minimum of the pressure field itself."""
        i = wp.tid()
        if i >= n_fluid:
            v_out[i] = v[i]
            x_out[i] = x[i]
            return
        a = vec()
        k = kappa[i]
        if k != zero:
            grad = vec()
            if k > zero:
                grad = gradient_sum(grid, x, c, c_min, rho, n_fluid, n_fluid, re, vec(), i)
            else:
                grad = gradient_sum(grid, x, cbar, cbar_min, rho, n_fluid, n_fluid, re, vec(), i)
            r = phase_density[phase[i]]
            if wp.static(variable_density):
                r = one  # the pair densities are in the sum
            a = grad * (sigma * wp.abs(k) * coef / r)
            if wp.static(corrective_matrix):  # as kernels/correction.py pressure_correction
                a = corrected(grid, x, re, dim, i, grad, coef, surface[i], sigma * wp.abs(k) / r,
                              a)
        dt = scalar(step[0])
        v_out[i] = v[i] + a * dt
        x_out[i] = x[i] + a * (dt * dt)

    return colour_field, csf_force


@functools.lru_cache(maxsize=None)
def make_potential_kernel(kernel_name: str, scalar):
    """u* += dt sum_j C_ij (r - l0)(r_e - r) r_ij / r / (rho_i l0^d) (Kondo et al. 2007)."""
    vec = vec_type(scalar)
    ops = make_operators(kernel_name, scalar)
    zero = scalar(0.0)

    @wp.kernel(module="unique")
    def potential_force(grid: wp.uint64, x: wp.array(dtype=vec), v: wp.array(dtype=vec),
                        phase: wp.array(dtype=wp.int32), kind: wp.array(dtype=wp.int32),
                        phase_density: wp.array(dtype=scalar), n_fluid: int, re: scalar,
                        l0: scalar, c_liquid: scalar, c_solid: scalar, inv_volume: scalar,
                        step: wp.array(dtype=wp.float64), x_out: wp.array(dtype=vec),
                        v_out: wp.array(dtype=vec)):
        i = wp.tid()
        if i >= n_fluid or kind[phase[i]] != LIQUID:
            v_out[i] = v[i]
            x_out[i] = x[i]
            return
        f = vec()
        for j in wp.hash_grid_query(grid, ops.grid_point(x[i]), wp.float32(re)):
            if j != i:
                c = zero
                kj = kind[phase[j]]
                if j >= n_fluid or kj == SOLID:
                    c = c_solid
                elif kj != GAS:
                    c = c_liquid
                rij = x[j] - x[i]
                r = wp.length(rij)
                if c != zero and r < re and r > zero:
                    f += rij * (c * (r - l0) * (re - r) / r)
        dt = scalar(step[0])
        du = f * (dt * inv_volume / phase_density[phase[i]])
        v_out[i] = v[i] + du
        x_out[i] = x[i] + du * dt

    return potential_force
