"""Issue 10, Deliver point 8: a catalogue of numerical extremes, each with its measured outcome.

Every case ends in one of three ways, asserted here and tabled in docs/reliability.md:

- ``runs``: it reaches its end time and passes a stated physical check;
- ``stops``: a guard rail stops it with a named cause (SimulationError), and the failing state is
  written to a failure checkpoint;
- ``refused``: the scene is refused before the run (ScenarioError naming the setting).

The runs use the Python API on small 2D scenes (the dam break at l0 = 0.02 m unless stated), so
the catalogue stays in seconds; where the outcome depends on the resolution, the table says so.
"""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
import warp as wp
from helpers import ROOT

from mpmps_warp.errors import ScenarioError, SimulationError
from mpmps_warp.io.checkpoint import CheckpointWriter
from mpmps_warp.scenario import load_scene
from mpmps_warp.scene import FluidBlock, Numerics, Phase, Scene, Tank
from mpmps_warp.stepper import Simulation

DAMBREAK = ROOT / "scenarios" / "dambreak.py"
HYDROSTATIC = ROOT / "scenarios" / "hydrostatic.py"
L02 = ["numerics.l0=0.02"]


def radii(r):
    return [f"numerics.re_{k}={r}" for k in ("number_density", "gradient", "laplacian")]


class Record:
    """Largest speed and the energies of a run (StepInfo.energy: kinetic + potential)."""

    def __init__(self):
        self.max_speed = 0.0
        self.max_residual = 0.0
        self.energy = []

    def on_step(self, sim, info):
        self.max_speed = max(self.max_speed, info.max_speed)
        self.max_residual = max(self.max_residual, info.ppe.residual)
        self.energy.append(info.energy)

    def on_finish(self, sim, error):
        pass


class InjectNaN:
    """Sets one fluid particle's velocity to NaN after step ``at`` (a corrupted value)."""

    def __init__(self, at: int, particle: int):
        self.at, self.particle = at, particle

    def on_step(self, sim, info):
        if info.step == self.at:
            v = sim.state.velocities.numpy()
            v[self.particle, 0] = np.nan
            wp.copy(sim.state.velocities, wp.array(v, dtype=sim.state.velocities.dtype,
                                                   device=sim.device))

    def on_finish(self, sim, error):
        pass


def thrown_block(speed: float = 50.0) -> Scene:
    """A 0.1 m water block thrown at the right wall of a 0.4 m tank at ``speed`` m/s."""
    return Scene(name="thrown-block-2d", dim=2,
                 phases=[Phase("water", "liquid", 1000.0, 1.0e-6), Phase("wall", "solid", 1000.0)],
                 blocks=[FluidBlock("water", (0.1, 0.0), (0.2, 0.1), velocity=(speed, 0.0))],
                 tank=Tank((0.0, 0.0), (0.4, 0.4)), t_end=0.02, numerics=Numerics(l0=0.02))


def run(tmp_path, scene, t_end, extra=()):
    """``(sim, record, error)``: the run to ``t_end`` with a failure checkpoint writer."""
    sim = Simulation(scene, "cpu")
    rec = Record()
    writer = CheckpointWriter(sim, failed=tmp_path / "case.failed.h5")
    try:
        sim.run(t_end, observers=[rec, *extra, writer])
    except SimulationError as exc:
        return sim, rec, exc
    return sim, rec, None


def dambreak(*sets):
    return load_scene(DAMBREAK, dim=2, overrides=sets)


def assert_stopped(tmp_path, error, cause: str):
    """Stopped with ``cause`` named, and the failing state in the failure checkpoint."""
    assert error is not None, "the run was expected to stop"
    assert cause in error.cause, error
    with h5py.File(tmp_path / "case.failed.h5", "r") as f:
        assert f.attrs["failed"] and f.attrs["step"] == error.step
        assert cause in f.attrs["error"]


def sqrt_2gh(scene) -> float:
    return math.sqrt(2 * 9.81 * scene.fluid_height)


# ------------------------------------------------------------------ time step
def test_courant_0_5_stops_on_energy_growth_today(tmp_path):
    # measured: 2D dam break at l0 = 0.02 m, step 31, t = 0.125 s, 1.72 x the start energy. At
    # l0 = 0.01 m the same Courant number runs to t = 1 s (max Courant 0.62). Issue 9 is expected
    # to make it run at every resolution: this test then fails and the table is to be updated.
    sim, _, error = run(tmp_path, dambreak(*L02, "numerics.courant=0.5"), 0.5)
    assert_stopped(tmp_path, error, "total energy grew to")
    assert error.time < 0.2


@pytest.mark.parametrize("setting", [
    # measured 2026-12-22: with the wall collision distance 0.9 l0 the same run reaches t = 1 s
    # (248 steps, max Courant 0.73, no containment correction); not the default (it lowers the
    # Buchner wall-pressure plateau, docs/validation.md)
    "numerics.wall_collision_distance=0.9",
    # measured 2026-12-22 (session after stop 26): with the gradient correction it reaches
    # t = 1 s at Courant 0.46, 0.48, 0.5, 0.52 and 0.54 (the default: 2 of 5;
    # results/pressure/courant05_2026-12-22_s26/); not the default (the dry front's RMS error
    # 9.8 % against 6.8 %, docs/validation.md)
    "numerics.gradient_correction=True",
    # measured 2026-12-22 (session after stop 27): the runs stop on particle pairing (pairs at
    # 0.55-0.75 l0 that the 0.5 l0 collision distance does not reach collapse the column
    # locally); with the fluid pairs' collision distance 0.8 l0 it reaches t = 1 s at Courant
    # 0.44-0.56 (7 of 7; the default 3 of 7) and at l0 = 0.01 m at 0.46-0.54 (5 of 5; the
    # default 2 of 5) (results/pressure/collision_2026-12-22_s27/); not the default (a lower
    # Buchner plateau, docs/validation.md)
    "numerics.collision_distance=0.8",
], ids=["wall_collision_distance", "gradient_correction", "collision_distance"])
def test_courant_0_5_runs_with(tmp_path, setting):
    sim, rec, error = run(tmp_path, dambreak(*L02, "numerics.courant=0.5", setting), 0.5)
    assert error is None
    assert sim.state.time >= 0.5 - 1e-9
    assert sim.stats.containment_corrections == 0


def test_courant_1_stops_on_energy_growth(tmp_path):
    sim, _, error = run(tmp_path, dambreak(*L02, "numerics.courant=1.0"), 0.5)
    assert_stopped(tmp_path, error, "total energy grew to")
    assert error.step <= 20


def test_fixed_dt_of_1e_6_runs_as_free_fall_at_the_start(tmp_path):
    sim, rec, error = run(tmp_path, dambreak(*L02, "numerics.dt=1e-6"), 1e-4)
    assert error is None and sim.state.step == 100
    # after 0.1 ms the column has barely moved: nothing faster than free fall g t, the energy
    # kept to 1e-6 of its start
    assert rec.max_speed <= 9.81 * 1e-4 * 1.01
    assert abs(rec.energy[-1] - rec.energy[0]) <= 1e-6 * abs(rec.energy[0])


def test_fixed_dt_of_1e_2_is_refused_up_front():
    with pytest.raises(ScenarioError, match=r"numerics\.dt: fixed dt = 0\.01 s gives Courant"):
        dambreak(*L02, "numerics.dt=0.01")


# ------------------------------------------------------------------ radii and viscosity
def test_radii_of_1_5_l0_stop_on_energy_growth(tmp_path):
    # l0 = 0.0125 m (the l0 = 0.01 m command is tests/test_reliability.py row 1)
    sim, _, error = run(tmp_path, dambreak("numerics.l0=0.0125", *radii(1.5)), 0.3)
    assert_stopped(tmp_path, error, "total energy grew to")


def test_radii_of_5_l0_stop_as_the_walls_fail(tmp_path):
    # measured at l0 = 0.02 m: containment put back > 1 % of the particle-steps by step 64
    sim, _, error = run(tmp_path, dambreak(*L02, *radii(5.0)), 0.3)
    assert_stopped(tmp_path, error, "walls do not hold the liquid")


def test_inviscid_and_very_viscous_water_run(tmp_path):
    scene0 = dambreak(*L02, "phases.0.kinematic_viscosity=0.0")
    sim0, rec0, error0 = run(tmp_path, scene0, 0.35)  # past the impact on the far wall
    scene1 = dambreak(*L02, "phases.0.kinematic_viscosity=1e-3")
    sim1, rec1, error1 = run(tmp_path, scene1, 0.35)
    assert error0 is None and error1 is None
    # neither gains energy; the viscous one (1000 x water) is slower and loses more
    assert max(rec0.energy) <= rec0.energy[0] * (1 + 1e-3)
    assert max(rec1.energy) <= rec1.energy[0] * (1 + 1e-3)
    assert rec1.max_speed < rec0.max_speed and rec1.max_speed < 1.05 * sqrt_2gh(scene1)
    assert rec1.energy[-1] < rec0.energy[-1]


# ------------------------------------------------------------------ pressure solve
def test_ppe_tolerance_1e_12_converges_with_scipy(tmp_path):
    scene = dambreak(*L02, "numerics.ppe_solver='scipy'", "numerics.ppe_tolerance=1e-12")
    sim, rec, error = run(tmp_path, scene, 0.2)
    assert error is None  # every step's true residual met 1e-12 (else the guard stops it)
    assert 0 < rec.max_residual <= 1e-12 and max(rec.energy) <= rec.energy[0] * (1 + 1e-3)


def test_ppe_tolerance_1e_1_runs_loosely(tmp_path):
    sim, rec, error = run(tmp_path, dambreak(*L02, "numerics.ppe_tolerance=0.1"), 0.5)
    assert error is None and sim.stats.ppe_iterations_max < 20 and rec.max_residual <= 0.1
    assert max(rec.energy) <= rec.energy[0] * (1 + 1e-3)
    assert rec.max_speed < 1.5 * sqrt_2gh(sim.scene)


def test_one_ppe_iteration_stops_as_not_converged(tmp_path):
    sim, _, error = run(tmp_path, dambreak(*L02, "numerics.ppe_max_iterations=1"), 0.5)
    assert_stopped(tmp_path, error, "PPE did not converge")
    assert error.step == 1


# ------------------------------------------------------------------ thin geometry
def test_a_one_particle_thick_layer_stays_a_layer(tmp_path):
    sim, rec, error = run(tmp_path, dambreak("blocks.0.upper=(0.6, 0.01)"), 0.5)
    assert error is None
    x = sim.state.numpy()["positions"][: sim.model.n_fluid]
    assert rec.max_speed < 0.2 and x[:, 1].max() < 0.03  # below 3 l0
    assert sim.stats.containment_corrections == 0


def test_a_one_particle_wide_column_stops_as_the_walls_fail(tmp_path):
    # l0 = 0.01 m: the column falls along the wall; containment passes its limit at t = 0.46 s
    sim, _, error = run(tmp_path, dambreak("blocks.0.upper=(0.01, 0.3)"), 0.5)
    assert_stopped(tmp_path, error, "walls do not hold the liquid")


# ------------------------------------------------------------------ impacts and corruption
def test_a_block_thrown_at_a_wall_at_50_m_s_stops_when_it_splashes_out(tmp_path):
    sim, _, error = run(tmp_path, thrown_block(50.0), 0.02)
    assert_stopped(tmp_path, error, "left the domain")
    assert error.particles  # named


def test_nan_injected_into_one_particle_stops_the_next_step_naming_it(tmp_path):
    sim, _, error = run(tmp_path, dambreak(*L02), 0.5, extra=[InjectNaN(5, 17)])
    assert_stopped(tmp_path, error, "non-finite position or velocity")
    assert error.step == 6 and 17 in error.particles


# ------------------------------------------------------------------ long still water
def test_ten_seconds_of_still_water(tmp_path):
    # 0.1 m of water at l0 = 0.02 m (5 layers), 1000 steps of at most 10 ms. Over 10 s this case
    # is chaotic: of four round-off variants (the reordering every 0 / 50 / 100 / 200 steps) the
    # one at 200 has a burst of motion that takes the energy 0.4 % over its start
    # (results/pressure/wet_layer_2026-12-22/still_water_energy_ensemble.log);
    # a change of round-off that fails the energy line below wants that log read first
    scene = load_scene(HYDROSTATIC, dim=2, overrides=[
        "numerics.l0=0.02", "blocks.0.upper=(0.1, 0.1)", "tank.upper=(0.1, 0.2)",
        "numerics.dt_max=0.01"])
    sim, rec, error = run(tmp_path, scene, 10.0)
    assert error is None and sim.state.time >= 10.0 - 1e-9
    st, m = sim.state.numpy(), sim.model
    nf = m.n_fluid
    x, p = st["positions"][:nf], st["pressure"][:nf]
    # stays in the tank, gains no energy, and the pressure of the bottom layer is hydrostatic
    assert sim.stats.containment_corrections == 0
    assert max(rec.energy) <= rec.energy[0] * (1 + 1e-3)
    bottom = x[:, 1] < 0.02  # the effective surface lies half a spacing below the top edge
    expected = 1000.0 * 9.81 * (0.1 - 0.5 * m.l0 - x[bottom, 1])
    assert abs(p[bottom].mean() / expected.mean() - 1) < 0.1  # measured -5 %
    # spurious currents (no particle shifting): their largest speed over the 10 s is chaotic.
    # Measured 0.23-0.44 sqrt(2 g H) for dt_max 0.0098-0.0102 s with the SciPy CG and with the
    # host CG (round-off alone moved dt_max = 0.01 from 0.23 to 0.29), so the bound sits above
    # that spread; the energy and containment checks above are the strict ones
    assert rec.max_speed < 0.5 * sqrt_2gh(scene)
