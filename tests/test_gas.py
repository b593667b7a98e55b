"""The gas phase: regions painted in order, the variable-density PPE, the interphase exchange
(momentum conservation, drag relaxation against its exponential), still water under air, and the
refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
import warp as wp

from mpmps_warp import (FluidBlock, FluidSphere, Numerics, Phase, Physics, PressureSensor, Scene,
                        ScenarioError, Tank)
from mpmps_warp.stepper import Simulation

from helpers import scenario

PHASES = [Phase("water", "liquid", 1000.0, 1e-6), Phase("air", "gas", 1.2, 1.5e-5),
          Phase("wall", "solid", 1000.0)]


def box(blocks, physics=None, l0=0.02, gravity=None, closed=True, **numerics):
    return Scene("gas-test", 2, PHASES, blocks, Tank((0.0, 0.0), (0.2, 0.2), open_top=not closed),
                 t_end=1.0, numerics=Numerics(l0=l0, **numerics),
                 physics=physics or Physics(gravity=gravity)).validate()


def test_a_later_region_replaces_the_particles_of_earlier_ones():
    # water fills the box, a bubble of air is painted into it
    sc = box([FluidBlock("water", (0.0, 0.0), (0.2, 0.2)),
              FluidSphere("air", (0.1, 0.1), 0.05)], gravity=(0.0, -9.81))
    sim = Simulation(sc, "cpu")
    m = sim.model
    x = sim.fluid_positions()[:, :2]
    gas = ~m.liquid
    # the lattice points of the disc are air (lattice centres 0.01 m off (0.1, 0.1): 4 at
    # 0.014 m, 8 at 0.032 m, 4 at 0.042 m; the next ring at 0.051 m is outside), the rest water,
    # and no point is lost or doubled
    inside = np.linalg.norm(x - 0.1, axis=1) <= 0.05
    assert m.n_fluid == 100 and (gas == inside).all() and gas.sum() == 16
    assert len(np.unique(np.round(x / 0.001), axis=0)) == m.n_fluid
    assert m.variable_density and "density smoothing" in sim.stage_names


@pytest.mark.parametrize("blocks, text", [
    ([FluidBlock("water", (0.0, 0.0), (0.2, 0.1)), FluidBlock("air", (0.0, 0.0), (0.2, 0.1))],
     "phase 'water' has no particles"),
    ([FluidBlock("water", (0.0, 0.0), (0.2, 0.1)), FluidSphere("air", (0.19, 0.1), 0.05)],
     "reaches outside the tank"),
    ([FluidBlock("air", (0.0, 0.0), (0.2, 0.1))], "no region of a liquid phase"),
    ([FluidBlock("wall", (0.0, 0.0), (0.2, 0.1))], "is solid"),
])
def test_regions_that_cannot_be_meant_are_refused(blocks, text):
    with pytest.raises(ScenarioError, match=text):
        sc = box(blocks, gravity=(0.0, -9.81))
        Simulation(sc, "cpu")


def test_interphase_forces_need_a_gas_and_a_liquid():
    with pytest.raises(ScenarioError, match="physics.drag: interphase forces act between"):
        box([FluidBlock("water", (0.0, 0.0), (0.2, 0.1))], physics=Physics(drag=True))


def test_the_two_density_ppe_is_symmetric():
    sim = Simulation(scenario("still_water_air", dim=2), "cpu")
    sim.step()
    a, _ = sim.ppe.to_scipy()
    asym = abs(a - a.T).max()
    assert asym <= 1e-12 * abs(a).max()
    # and couples liquid and gas: an air row next to the water has a water column
    m = sim.model
    rows = np.flatnonzero(~m.liquid)
    water = np.flatnonzero(m.liquid)
    assert a[rows][:, water].nnz > 0


def test_still_water_under_air_holds_the_two_layer_hydrostatic_pressure():
    # Given 0.2 m of water under 0.2 m of air in a closed tank (l0 = 0.01 m), after 0.2 s
    sim = Simulation(scenario("still_water_air", dim=2), "cpu")
    floors = []
    while sim.state.time < 0.2:
        floors.append(sim.step().probes["floor"])
    exact = 1000.0 * 9.81 * 0.2 + 1.2 * 9.81 * (0.2 - 0.005)
    # the floor sensor reads the two-layer column (measured +2.5 to +4 %: an O(l0) offset of the
    # discrete interface, docs/validation.md "Still water under air"), the interface stays
    # sharp, the water is still
    assert abs(np.mean(floors[-50:]) / exact - 1.0) < 0.05
    m = sim.model
    x = sim.fluid_positions()
    assert x[~m.liquid, 1].min() > 0.2 - 0.01 and x[m.liquid, 1].max() < 0.2
    v = sim.state.velocities.numpy()[: m.n_fluid]
    assert np.linalg.norm(v[m.liquid], axis=1).mean() < 0.01


def _interphase(sim):
    """The interphase stage (and the vorticity stage before it) on the current u* and x*."""
    for name in ("vorticity", "interphase forces"):
        for s in sim.stages:
            if s.name == name:
                s.launch()


def test_drag_lift_and_virtual_mass_conserve_total_momentum():
    # Given water and air regions in a closed box without gravity, random velocities,
    sc = box([FluidBlock("water", (0.0, 0.0), (0.2, 0.1), velocity=(0.1, 0.0)),
              FluidBlock("air", (0.0, 0.1), (0.2, 0.2))],
             physics=Physics(gravity=(0.0, 0.0), drag=True, lift=True, virtual_mass=True))
    sim = Simulation(sc, "cpu")
    m, sc_ = sim.model, sim.scratch
    rng = np.random.default_rng(3)
    v = np.zeros((m.n_total, 3))
    v[: m.n_fluid, :2] = rng.normal(0.0, 1.0, (m.n_fluid, 2))
    _, v_in, _, v_out = sim.context.extra["interphase"]
    v_in.assign(v)
    a = np.zeros((m.n_fluid, 3))
    a[:, :2] = rng.normal(0.0, 10.0, (m.n_fluid, 2))  # accelerations for the virtual mass
    sim.context.extra["acceleration"].assign(a)
    sc_.step.assign(np.array([1e-3, 1e6]))
    sim.grid.build(sim.state.positions)
    _interphase(sim)
    # when the exchange acts once, the momentum it adds sums to zero pair by pair
    out = v_out.numpy()[: m.n_fluid]
    mass = m.fluid_mass[:, None]
    added = (mass * (out - v[: m.n_fluid])).sum(axis=0)
    scale = (mass * np.abs(out - v[: m.n_fluid])).sum()
    assert scale > 0 and np.abs(added).max() <= 1e-12 * scale


def test_drag_relaxes_the_velocity_difference_exponentially():
    # Given one water and one air particle side by side (no gravity, no pressure solve: the
    # exchange stage alone), moving apart in y at 1e-7 m/s (Re ~ 1e-4, so f(Re) = 1)
    sc = box([FluidBlock("water", (0.08, 0.08), (0.1, 0.1), velocity=(0.0, 1e-7)),
              FluidBlock("air", (0.1, 0.08), (0.12, 0.1))],
             physics=Physics(gravity=(0.0, 0.0), drag=True), l0=0.02)
    sim = Simulation(sc, "cpu")
    m = sim.model
    dt = 1e-3
    sim.scratch.step.assign(np.array([dt, 1.0 / dt ** 2]))
    sim.grid.build(sim.state.positions)
    v = sim.state.velocities.numpy().copy()
    coef = m.gradient_coefficient
    w = float((1.0 - 1.0 / 2.1) ** 3 * (1.0 + 1.0 / 2.1) ** 3)  # w(l0) at r_e = 2.1 l0
    c = 18.0 * 1.2 * 1.5e-5 / 0.02 ** 2  # 18 mu_air / D^2, f = 1
    k = coef * c * w * (1.0 / 1000.0 + 1.0 / 1.2)
    steps = int(round(1.0 / (k * dt)))  # one e-folding
    _, v_in, _, v_out = sim.context.extra["interphase"]
    for _ in range(steps):
        v_in.assign(v)
        _interphase(sim)
        v[: m.n_fluid] = v_out.numpy()[: m.n_fluid]
    diff = v[0, 1] - v[1, 1]
    assert diff / 1e-7 == pytest.approx(math.exp(-k * dt * steps), rel=0.01)


def test_a_gas_dam_break_runs_in_ci_size():
    sc = scenario("dambreak_air", dim=2, l0=0.025)
    sim = Simulation(sc.validate(), "cpu")
    for _ in range(20):
        info = sim.step()
    assert info.ppe.converged and np.isfinite(sim.state.velocities.numpy()).all()
    assert "interphase forces" in sim.stage_names and sim.model.pressure_pin >= 0


@pytest.mark.parametrize("name", ["dambreak_air", "still_water_air"])
def test_the_air_scenarios_give_the_walls_0_9_l0_in_3d_only(name):
    """Measured choice (docs/validation.md, the gas phase): in 3D the walls' collision distance
    0.9 l0 removes the containment corrections at the interface; in 2D the scenarios keep 0.5 l0."""
    from mpmps_warp.stages import wall_collision_distance

    assert wall_collision_distance(scenario(name, dim=3).numerics) == 0.9
    assert wall_collision_distance(scenario(name, dim=2).numerics) == 0.5


def test_a_runaway_of_gas_particles_alone_gets_its_own_hint():
    """The runaway guard's hint names the gas phase when the fastest particles are all gas (the
    2D air dam break's one-step kicks at the impact, docs/validation.md), and keeps the
    stability hint when a liquid particle is among them."""
    from mpmps_warp.guards import gas_kick_hint

    sc = scenario("still_water_air", dim=2, overrides=("numerics.l0=0.05",))
    sim = Simulation(sc, "cpu")
    m = sim.model
    phase = m.arrays.phase.numpy()[: m.n_fluid]
    gas = [int(k) for k in np.flatnonzero(phase == 1)[:3]]
    liquid = int(np.flatnonzero(phase == 0)[0])
    hint = gas_kick_hint(m, gas, sc.phases, sc.numerics)
    assert hint is not None and "all gas (air)" in hint and "numerics.max_speed" in hint
    assert gas_kick_hint(m, gas + [liquid], sc.phases, sc.numerics) is None
    assert gas_kick_hint(m, gas, None, sc.numerics) is None


def test_a_filled_closed_tank_without_a_surface_test_flags_only_its_pin():
    # Given still water under air (l0 = 0.02 m) for 0.6 s, then the default number-density test
    # flags air particles that sag from the lid (n* < beta n0: Dirichlet p = 0 inside a tank the
    # fluids fill), and free_surface = "none" flags the pressure pin alone at every step
    counts = {}
    for test in ("number_density", "none"):
        sim = Simulation(scenario("still_water_air", dim=2,
                                  overrides=("numerics.l0=0.02", f"numerics.free_surface={test!r}")),
                         "cpu")
        seen = []
        while sim.state.time < 0.6:
            sim.step()
            seen.append(int(sim.state.free_surface.numpy()[: sim.model.n_fluid].sum()))
        counts[test] = seen
    assert max(counts["number_density"]) > 5
    assert set(counts["none"]) == {1}


@pytest.mark.parametrize("closed, blocks, text", [
    (False, [FluidBlock("water", (0.0, 0.0), (0.2, 0.1))], r"open tank"),
    (True, [FluidBlock("water", (0.0, 0.0), (0.2, 0.1))], r"fill 50\.0 % of its lattice sites"),
])
def test_no_surface_test_is_refused_where_the_fluids_leave_room(closed, blocks, text):
    with pytest.raises(ScenarioError, match=text):
        Simulation(box(blocks, closed=closed, free_surface="none"), "cpu")
    # and the filled tank is taken
    Simulation(box([FluidBlock("water", (0.0, 0.0), (0.2, 0.1)),
                    FluidBlock("air", (0.0, 0.1), (0.2, 0.2))], free_surface="none"), "cpu")
