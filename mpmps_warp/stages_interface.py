"""Stage factories of the interface terms (issue 12), listed in ``stages.FACTORIES``: surface
tension (kernels/surface_tension.py) and bed roughness (kernels/bed.py). They live here rather
than in stages.py to keep that file under the project's 600-line limit; each returns ``None``
when the scene does not ask for its term, so such a scene has no stage, kernel or launch.

==================  ==============================================================================
bed drag            after the interphase forces, on u* and x* (a solid phase with grain_diameter)
surface tension     after the density smoothing, on u* and x* before the PPE (physics.surface_tension)
==================  ==============================================================================
"""

from __future__ import annotations

import numpy as np
import warp as wp

from .kernels.bed import make_bed_drag_kernel
from .kernels.correction import make_pressure_minimum_kernel
from .kernels.surface_tension import (BAND, BAND_FREE, make_csf_kernels, make_potential_kernel,
                                      potential_coefficient, wall_factor)
from .scene import pressure_boundary


def _launch(kernel, dim, ctx, inputs, outputs):
    wp.launch(kernel, dim=dim, inputs=inputs, outputs=list(outputs), device=ctx.model.device)


def grain_diameters(scene) -> np.ndarray:
    """(P,) grain diameter of every phase, m (0: smooth or not a solid)."""
    return np.array([float(p.grain_diameter or 0.0) if p.kind == "solid" else 0.0
                     for p in scene.phases], dtype=np.float64)


def bed_drag(ctx):
    """Liquid-bed drag of the rough solid phases on u* (and x*), from the neighbours of x^n."""
    from .stages import Stage, grid_stage

    grains = grain_diameters(ctx.scene)
    if not (grains > 0).any():
        return None
    m, st, sc = ctx.model, ctx.state, ctx.scratch
    s, a = m.scalar, m.arrays
    k = make_bed_drag_kernel(m.kernel, s)
    grain = wp.array(grains, dtype=s, device=m.device)
    x_in, v_in = ctx.x_star, ctx.v_star
    x_out, v_out = wp.clone(x_in), wp.clone(v_in)
    ctx.x_star, ctx.v_star = x_out, v_out
    ctx.extra["bed"] = (x_in, v_in, x_out, v_out)
    re, coef, inv_volume = s(m.re_gradient), s(m.gradient_coefficient), s(1.0 / m.l0 ** 3)
    stages = []
    if not ctx.scene.physics.viscosity:  # the drag needs the neighbours of x^n
        stages.append(grid_stage(ctx, "neighbour grid at x^n (bed)", lambda: st.positions))
    stages.append(Stage("bed drag", lambda: _launch(k, m.n_total, ctx, [
        ctx.grid.id, st.positions, x_in, v_in, a.phase, a.phase_kind, a.phase_viscosity, grain,
        m.n_fluid, re, coef, inv_volume, sc.step], [x_out, v_out]),
        ("positions", "x*", "u*", "grid", "dt"), ("x*", "u*"), (k,)))
    return stages


def surface_tension(ctx):
    """sigma kappa grad C (csf) or Kondo's pair potential on u*, at x* (the PPE's neighbours and
    densities), so that the pressure solve balances it."""
    from .stages import Stage

    sigma = ctx.scene.physics.surface_tension
    if sigma is None:
        return None
    m, num, ph = ctx.model, ctx.scene.numerics, ctx.scene.physics
    s, a, step = m.scalar, m.arrays, ctx.scratch.step
    x, v_in = ctx.x_star, ctx.v_star
    x_out, v_out = wp.clone(x), wp.clone(v_in)
    ctx.x_star, ctx.v_star = x_out, v_out
    re = s(m.re_laplacian)
    if num.surface_tension_model == "potential":
        k = make_potential_kernel(m.kernel, s)
        c = potential_coefficient(sigma, m.dim, m.l0, num.re_laplacian)
        consts = [m.n_fluid, re, s(m.l0), s(c), s(c * wall_factor(ph.contact_angle)),
                  s(1.0 / m.l0 ** m.dim), step]
        return Stage("surface tension", lambda: _launch(k, m.n_total, ctx, [
            ctx.grid.id, x, v_in, a.phase, a.phase_kind, a.phase_density, *consts],
            [x_out, v_out]), ("x*", "u*", "grid", "dt"), ("x*", "u*"), (k,))
    free = not ctx.scene.has_gas
    density_colour = num.csf_colour == "density" and not free and m.variable_density
    variants = (pressure_boundary(num.wall_boundary), num.pressure_gradient, m.variable_density,
                density_colour,
                num.interface_pressure, bool(num.gradient_correction))
    kernels = make_csf_kernels(m.kernel, s, free, *variants)
    kg, ks, kk, kks, kc, kf = kernels
    nf, vec = m.n_fluid, m.vec
    g_raw, g = (wp.zeros(nf, dtype=vec, device=m.device) for _ in range(2))
    k_raw, kappa, c, c_min, cbar, cbar_min = (wp.zeros(nf, dtype=s, device=m.device)
                                               for _ in range(6))
    ctx.extra["surface_tension"] = (g, kappa, c)  # colour gradient, curvature, colour
    rho = ctx.extra.get("rho", a.ppe_density)
    coef, re_g = s(m.dim / m.laplacian_lattice.n0), s(m.re_gradient)
    band = s((BAND_FREE if free else BAND) / m.l0)
    fluids = [p for p in ctx.scene.phases if p.kind != "solid"]
    rho_gas = s(min([p.density for p in fluids if p.kind == "gas"], default=0.0))
    rho_liquid = s(max([p.density for p in fluids if p.kind == "liquid"], default=1.0))
    extra = ()
    if num.pressure_gradient == "cmps":  # the pair term needs the neighbours' minimum
        kmin = make_pressure_minimum_kernel(m.kernel, s, pressure_boundary(num.wall_boundary))
        extra = (kmin,)

    def launch():
        grid = ctx.grid.id
        _launch(kg, nf, ctx, [grid, x, a.phase, a.phase_kind, nf, re, coef], [g_raw])
        _launch(ks, nf, ctx, [grid, x, g_raw, nf, re], [g])
        _launch(kk, nf, ctx, [grid, x, g, nf, re, band, m.dim], [k_raw])
        _launch(kks, nf, ctx, [grid, x, g, k_raw, nf, re, band, s(0.5 * m.l0), m.dim], [kappa])
        _launch(kc, nf, ctx, [a.phase, a.phase_kind, ctx.state.free_surface, rho, rho_gas,
                              rho_liquid], [c, cbar])
        for field, low in ((c, c_min), (cbar, cbar_min)) if extra else ():
            _launch(kmin, nf, ctx, [grid, nf, x, field, a.phase, a.phase_density, nf, re_g,
                                    vec()], [low])
        _launch(kf, m.n_total, ctx, [grid, x, v_in, c, c_min, cbar, cbar_min, kappa, rho, a.phase,
                                     a.phase_density, nf, re_g, s(m.gradient_coefficient),
                                     s(sigma), step, ctx.state.free_surface, m.dim],
                [x_out, v_out])

    return Stage("surface tension", launch, ("x*", "u*", "grid", "rho~", "free_surface", "dt"),
                 ("colour gradient", "curvature", "x*", "u*"), kernels + extra)
