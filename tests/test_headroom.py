"""How far spray may fly above an open tank: ``Tank(headroom=...)`` (default one tank height).
A particle beyond it has left the domain, which stops the run with a message that names the
setting; a larger headroom lets the same splash fall back into the tank."""

from __future__ import annotations

import pytest

from mpmps_warp import FluidBlock, Numerics, Phase, Scene, Tank
from mpmps_warp.errors import ScenarioError, SimulationError
from mpmps_warp.stepper import Simulation


def jet(headroom=None, open_top=True, t_end=0.5) -> Scene:
    # a 2D slab of water thrown up at 4 m/s from the floor of a 0.2 m high tank: its top rises
    # v^2 / 2g = 0.82 m, past the default headroom (0.2 m above the rim)
    return Scene(
        name="jet", dim=2,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1e-6),
                Phase("wall", "solid", density=1000.0)],
        blocks=[FluidBlock("water", (0.04, 0.0), (0.16, 0.06), velocity=(0.0, 4.0))],
        tank=Tank((0.0, 0.0), (0.2, 0.2), open_top=open_top, headroom=headroom),
        t_end=t_end, numerics=Numerics(l0=0.01))


def run(scene):
    sim = Simulation(scene.validate(), "cpu")
    while sim.state.time < scene.t_end:
        sim.step()
    return sim


def test_default_headroom_is_one_tank_height_and_a_high_splash_stops_naming_it():
    sim = Simulation(jet().validate(), "cpu")
    assert sim.model.domain_upper[1] == pytest.approx(0.4)
    with pytest.raises(SimulationError, match=r"left the domain.*Tank\(headroom"):
        run(jet())


def test_enough_headroom_lets_the_splash_fall_back():
    sim = run(jet(headroom=1.5, t_end=0.5))
    assert sim.model.domain_upper[1] == pytest.approx(1.7)
    # the slab went up past the rim and is on its way down (|v| about 4.9 - 4.0 m/s downward)
    x = sim.fluid_positions()
    assert x[:, 1].max() > 0.3
    assert sim.state.velocities.numpy()[: sim.model.n_fluid, 1].mean() < -0.5


@pytest.mark.parametrize("kwargs,match", [
    (dict(headroom=-0.1), r"tank\.headroom"),
    (dict(headroom=0.5, open_top=False), r"tank\.headroom.*closed"),
])
def test_bad_headroom_is_refused(kwargs, match):
    with pytest.raises(ScenarioError, match=match):
        jet(**kwargs).validate()
