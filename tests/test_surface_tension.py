"""Surface tension (kernels/surface_tension.py): the curvature of a circle and a sphere on the
lattice, the balance of a static droplet, the potential model's pair forces, the phase-region
probes and the refusals."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from mpmps_warp import (Circularity, FluidBlock, FluidSphere, Numerics, Phase, PhaseCentroid,
                        Physics, RiseVelocity, Scene, ScenarioError, Tank)
from mpmps_warp.kernels.surface_tension import potential, potential_coefficient, wall_factor
from mpmps_warp.probes import circularity
from mpmps_warp.stepper import Simulation

R = 0.25


def droplet(n: int, dim: int = 2, gas: bool = True, model: str = "csf", sigma=1.0, **physics):
    lo, up = (0.0,) * dim, (1.0,) * dim
    phases = [Phase("water", "liquid", 1000.0, 0.01), Phase("air", "gas", 1.0, 0.01),
              Phase("wall", "solid", 1000.0)]
    blocks = ([FluidBlock("air", lo, up)] if gas else []) + [FluidSphere("water", (0.5,) * dim, R)]
    return Scene("droplet", dim, phases, blocks, Tank(lo, up, open_top=not gas), t_end=1.0,
                 numerics=Numerics(l0=1.0 / n, surface_tension_model=model),
                 physics=Physics(gravity=(0.0,) * dim, surface_tension=sigma, **physics))


def curvature_at_t0(sim):
    """The csf stage's colour gradient and curvature at the initial lattice."""
    for s in sim.stages:
        if s.name == "surface tension":
            s.launch()
    g, kappa, _ = (a.numpy() for a in sim.context.extra["surface_tension"])
    return g, kappa


@pytest.mark.parametrize("dim, n", [(2, 40), (3, 16)])
def test_curvature_of_a_circle_and_a_sphere_on_the_lattice(dim, n):
    # Given a disc / ball of radius 0.25 m painted on the lattice inside gas
    sim = Simulation(droplet(n, dim), "cpu")
    g, kappa = curvature_at_t0(sim)
    band = np.linalg.norm(g, axis=1) * sim.model.l0 >= 0.1
    weight = np.linalg.norm(g[band], axis=1)
    # then the band's curvature, weighted by |grad C|, is (d - 1) / R within 3 %
    # (measured: 2D l0 = R/10 +0.57 %, 3D l0 = R/4 -0.25 %)
    mean = float((kappa[band] * weight).sum() / weight.sum())
    assert mean == pytest.approx((dim - 1) / R, rel=0.03)
    assert band.sum() > 2 * math.pi * R * n  # a band of about two layers on each side


def test_a_static_droplet_holds_the_laplace_pressure_and_stays_still():
    # Given a circular droplet (R = 5 l0) in gas, sigma = 1 N/m, no gravity, after 12 steps
    sim = Simulation(droplet(20), "cpu")
    for _ in range(12):
        info = sim.step()
    m = sim.model
    x = sim.fluid_positions()[:, :2]
    p = sim.state.pressure.numpy()[: m.n_fluid]
    r = np.linalg.norm(x - 0.5, axis=1)
    r_eff = math.sqrt(m.liquid.sum() / math.pi) * m.l0
    dp = p[m.liquid & (r < 0.5 * R)].mean() - p[~m.liquid & (r > 1.5 * R) & (r < 0.45)].mean()
    # the pressure jump is the Laplace jump sigma / R within 10 % (measured +1.6 %), the
    # surface-tension force is balanced: the currents stay below 1 cm/s (measured 6.8 mm/s)
    assert dp == pytest.approx(1.0 / r_eff, rel=0.10)
    assert info.max_speed < 0.01
    assert circularity(sim.liquid_positions(), m.l0) > 0.99


def test_the_density_colour_brings_the_laplace_jump_of_the_smoothed_droplet_within_2_5_percent():
    # Given the circular droplet of R = 10 l0 in gas (density smoothing on, the default) with the
    # csf force's colour from the smoothed densities, run for 2 s (201 steps)
    sc = droplet(40)
    sc.numerics.csf_colour = "density"
    sim = Simulation(sc, "cpu")
    m = sim.model
    r_eff = math.sqrt(m.liquid.sum() / math.pi) * m.l0
    jumps, t = [], 0.0
    while t < 2.0:
        t = sim.step().time
        x = sim.fluid_positions()[:, :2]
        p = sim.state.pressure.numpy()[: m.n_fluid]
        r = np.linalg.norm(x - 0.5, axis=1)
        if t >= 1.0:
            jumps.append(p[m.liquid & (r < 0.5 * R)].mean()
                         - p[~m.liquid & (r > 1.5 * R) & (r < 0.45)].mean())
    # then the jump averaged over the second second is sigma / R within 2.5 % (measured +1.3 %;
    # the phase colour gives +3.6 %: the smoothing's pressure in the first gas shells, read by
    # the pmin gradient, docs/validation.md issue 12)
    assert float(np.mean(jumps)) == pytest.approx(1.0 / r_eff, rel=0.025)


def test_the_potential_model_conserves_momentum_and_has_the_lattice_tension():
    # The coefficient gives a work of separation of 2 sigma per area on the ideal lattice
    l0, re = 0.02, 3.1 * 0.02
    c = potential_coefficient(0.5, 2, l0, 3.1)
    k = np.array([(a, b) for a in range(-4, 5) for b in range(1, 5)], dtype=float)
    r = np.linalg.norm(k, axis=1) * l0
    assert c * np.sum(k[:, 1] * potential(r, l0, re)) == pytest.approx(2 * 0.5 * l0)
    assert wall_factor(90.0) == pytest.approx(0.5) and wall_factor(180.0) == pytest.approx(0.0)
    # and in a droplet the liquid pair forces are equal and opposite (no gas in the way)
    sim = Simulation(droplet(20, gas=False, model="potential"), "cpu")
    sim.scratch.step.assign(np.array([1e-3, 1e6]))
    v_in = sim.context.v_star.numpy().copy()  # (a CPU array's numpy() is a view)
    for s in sim.stages:
        if s.name in ("neighbour grid for the PPE", "surface tension"):
            s.launch()
    dv = (sim.context.v_star.numpy() - v_in)[: sim.model.n_fluid]
    assert np.abs(dv).max() > 0
    assert np.abs(dv.sum(axis=0)).max() <= 1e-12 * np.abs(dv).sum()


def test_surface_tension_switched_off_has_no_stage_and_zero_gravity_needs_it():
    names = Simulation(droplet(10, sigma=None, gas=True).__class__(
        "still", 2, [Phase("water", "liquid", 1000.0, 1e-6), Phase("wall", "solid", 1000.0)],
        [FluidBlock("water", (0.0, 0.0), (0.2, 0.1))], Tank((0.0, 0.0), (0.2, 0.2)), 1.0,
        Numerics(l0=0.02)), "cpu").stage_names
    assert "surface tension" not in names
    with pytest.raises(ScenarioError, match="nothing drives the flow"):
        droplet(10, sigma=None).validate()
    droplet(10).validate()  # a scene without gravity is valid when surface tension drives it


@pytest.mark.parametrize("change, text", [
    ({"sigma": -0.07}, "physics.surface_tension: must be > 0"),
    ({"sigma": 0.0}, "physics.surface_tension: must be > 0"),
    ({"contact_angle": 200.0}, "physics.contact_angle: must lie in"),
    ({"model": "vof"}, "numerics.surface_tension_model: unknown value 'vof'"),
])
def test_bad_surface_tension_settings_are_refused(change, text):
    with pytest.raises(ScenarioError, match=text):
        droplet(10, **change).validate()


def test_phase_probes_give_the_centroid_rise_velocity_and_circularity():
    sc = droplet(40)  # R = 10 l0
    sc.probes = [PhaseCentroid("yc", "water"), RiseVelocity("vc", "water"),
                 Circularity("circ", "water")]
    sc.blocks[1].velocity = (0.0, 0.01)
    sim = Simulation(sc, "cpu")
    values = sim.probes.values(sim, sim.last_info)
    assert values["yc"] == pytest.approx(0.5, abs=1e-12)
    assert values["vc"] == pytest.approx(0.01)
    assert values["circ"] == pytest.approx(1.0, abs=0.01)
    assert [s[0] for s in sim.probes.specs][-3:] == ["yc", "vc", "circ"]
    # an ellipse of axes 0.4 and 0.2 on a lattice of 0.0125 m: pi d_a / P = 0.734 (Ramanujan)
    g = (np.arange(160) + 0.5) * 0.0125
    x = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    x = x[((x[:, 0] - 1) / 0.4) ** 2 + ((x[:, 1] - 1) / 0.2) ** 2 <= 1]
    h = (0.2 / 0.6) ** 2
    perimeter = math.pi * 0.6 * (1 + 3 * h / (10 + math.sqrt(4 - 3 * h)))
    assert circularity(x, 0.0125) == pytest.approx(2 * math.pi * math.sqrt(0.08) / perimeter,
                                                   rel=0.01)
    with pytest.raises(ScenarioError, match="probes\\[0\\].phase"):
        sc.probes = [PhaseCentroid("yc", "wall")]
        sc.validate()


def test_hysings_reference_curve_agrees_with_its_table_and_scores_itself_zero():
    # Given the digitized case-1 curves and the TP2D table values of the same paper, then the
    # curve's largest V is the table's V_max (0.3 %, a digitization) near its time, and its last
    # y_c carried on at the last V reaches the table's y_c(3) (0.2 %)
    from mpmps_warp.validation.cases import CaseResult
    from mpmps_warp.validation.interface import _bubble_metrics, hysing_reference, hysing_series

    ref, curves = hysing_reference(1), hysing_series(1)
    tv, v = curves["V"]
    ty, y = curves["y_c"]
    assert len(tv) == len(ty) == 11 and np.all(np.diff(tv) > 0)
    assert abs(v.max() / ref["V_max"] - 1.0) < 3e-3
    assert abs(tv[np.argmax(v)] - ref["t_V_max"]) < 0.1
    assert abs((y[-1] + (3.0 - ty[-1]) * v[-1]) / ref["y_c_t3"] - 1.0) < 2e-3
    assert hysing_series(2) == {}
    # and a run whose V follows the curve scores 0 early and late (the metrics read V against it;
    # 1 %: the metric's 0.05 s running mean rounds the piecewise-linear curve's kinks)
    t = np.linspace(0.0, 3.0, 3001)
    vc = np.interp(t, np.concatenate([[0.0], tv, [3.0]]), np.concatenate([[0.0], v, [v[-1]]]))
    yc = 0.5 + np.concatenate([[0.0], np.cumsum(0.5 * (vc[1:] + vc[:-1]) * np.diff(t))])
    s = np.stack([t, yc, vc, np.full_like(t, np.nan), vc], axis=1)
    res = CaseResult("hysing1-2d")
    _bubble_metrics(res, 1, SimpleNamespace(numerics=SimpleNamespace(l0=0.025)), s)
    assert abs(res.metrics["V_early_rel"]) < 0.01 and abs(res.metrics["V_late_rel"]) < 0.01
    # and one 20 % too fast from t = 1 s on reads +20 % late and nothing early
    s[t >= 0.95, 2] *= 1.2
    _bubble_metrics(res, 1, SimpleNamespace(numerics=SimpleNamespace(l0=0.025)), s)
    assert abs(res.metrics["V_early_rel"]) < 0.01
    assert abs(res.metrics["V_late_rel"] - 0.2) < 0.01


def test_the_csf_force_takes_the_corrected_gradient_with_the_pressure():
    # Given the static droplet of R = 10 l0 with Hu & Adams' interface pressure and the gradient
    # correction (the pressure through C_i^-1), run to t = 2 s (502 steps, ~15 s), then the csf
    # force goes through the same corrected gradient and the balance holds: the Laplace jump
    # within 5 % (measured -2.8 %; -8.0 % while the force kept d/n0) and the currents below
    # 1.5 mm/s (0.87; 1.8 before)
    from mpmps_warp.validation.interface import droplet as laplace

    res = laplace(dim=2, model="csf", overrides=(
        "numerics.l0=0.025", "numerics.interface_pressure='hu_adams'",
        "numerics.gradient_correction=True"))
    assert res.status == "ok"
    assert abs(res.metrics["dp_rel"]) < 0.05, res.metrics["dp_rel"]
    assert res.metrics["u_spurious"] < 1.5e-3, res.metrics["u_spurious"]
