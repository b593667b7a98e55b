"""Solids beyond the tank and prescribed motions (issue 13): the lattice painting of slopes and
boxes, the scene's refusals, a piston at rest is today's wall bitwise, a moving wall conserves
the liquid's volume, restarts with a moving piston are bitwise, a gate lifts as prescribed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mpmps_warp import (DampingZone, FluidBlock, Gate, Numerics, Phase, PistonWavemaker, Scene,
                        ScenarioError, Slope, SolidBox, Tank, WaterGauge, WaveBreaking, waves)
from mpmps_warp.motion import LinearMotion
from mpmps_warp.geometry import build_particles, dummy_layer_count, moving_bodies
from mpmps_warp.io import checkpoint
from mpmps_warp.stepper import Simulation

L0 = 0.02


def flume(dim=2, length=0.8, depth=0.2, height=0.4, **kw) -> Scene:
    lo = (0.0,) * dim
    block_up = (length,) + (0.1,) * (dim - 2) + (depth,)
    tank_up = (length,) + (0.1,) * (dim - 2) + (height,)
    return Scene(name="solids", dim=dim,
                 phases=[Phase("water", "liquid", 1000.0, 1e-6), Phase("wall", "solid", 1000.0)],
                 blocks=[FluidBlock("water", lo, block_up)], tank=Tank(lo, tank_up), t_end=1.0,
                 numerics=Numerics(l0=L0), **kw)


def _lattice_index(p, scene):
    return np.rint((p[:, : scene.dim] - np.asarray(scene.tank.lower)) / L0 - 0.5).astype(int)


def _chebyshev_open_neighbour(idx, open_set, dim):
    offsets = np.stack(np.meshgrid(*[[-1, 0, 1]] * dim, indexing="ij"), -1).reshape(-1, dim)
    return np.array([any(tuple(i + o) in open_set for o in offsets) for i in idx])


# ---------------------------------------------------------------------- slope discretisation
def test_slope_is_a_staircase_below_its_line_with_the_wall_layer_next_to_the_liquid():
    """Given a 1:4 slope from x = 0.2 m, when the particles are painted, then every slope
    particle's centre lies below the line and every liquid centre above it (the removed liquid
    is exactly the lattice points under the line), the wall layer is the slope points with a
    liquid (or open) lattice neighbour, diagonals included, and the dummies lie at most
    wall_layers - 1 further in."""
    s = flume(solids=[Slope(0.2, 0.25)]).validate()
    p, plain = build_particles(s), build_particles(flume().validate())
    nf, nw = p.n_fluid, p.n_wall
    line = lambda x: 0.25 * (x - 0.2)  # noqa: E731
    fluid = p.positions[:nf]
    assert np.all((fluid[:, 0] <= 0.2) | (fluid[:, 1] >= line(fluid[:, 0])))
    under = plain.positions[: plain.n_fluid]
    under = (under[:, 0] > 0.2) & (under[:, 1] < line(under[:, 0]))
    assert plain.n_fluid - nf == under.sum() > 0
    tank_walls = plain.n_wall
    slope_wall = p.positions[nf + tank_walls: nf + nw]
    slope_dummy = p.positions[nf + nw + plain.n_dummy:]
    for q in (slope_wall, slope_dummy):
        assert np.all((q[:, 0] > 0.2) & (q[:, 1] < line(q[:, 0])) & (q[:, 1] > 0))
    open_set = {tuple(i) for i in _lattice_index(fluid, s)}
    assert _chebyshev_open_neighbour(_lattice_index(slope_wall, s), open_set, 2).all()
    assert not _chebyshev_open_neighbour(_lattice_index(slope_dummy, s), open_set, 2).any()
    depth_below = line(slope_dummy[:, 0]) - slope_dummy[:, 1]
    assert depth_below.max() < (1 + dummy_layer_count(s)) * L0 * math.sqrt(2)
    # no two particles closer than the lattice spacing
    assert _min_distance(p.positions) == pytest.approx(L0, rel=1e-9)


def _min_distance(x):
    from scipy.spatial import cKDTree

    d, _ = cKDTree(x).query(x, k=2)
    return d[:, 1].min()


def test_a_box_obstacle_in_3d():
    """A box on the floor: liquid inside it is removed, its wall layer wraps its faces that
    touch liquid (not its bottom on the floor), the order stays [fluid | wall | dummy]."""
    box = SolidBox((0.3, 0.02, 0.0), (0.42, 0.08, 0.1))
    s = flume(dim=3, length=0.6, solids=[box]).validate()
    p, plain = build_particles(s), build_particles(flume(dim=3, length=0.6).validate())
    inside = lambda q: np.all((q[:, :3] > box.lower) & (q[:, :3] < box.upper), axis=1)  # noqa
    assert not inside(p.positions[: p.n_fluid]).any()
    assert plain.n_fluid - p.n_fluid == inside(plain.positions[: plain.n_fluid]).sum() == 90
    box_wall = p.positions[p.n_fluid + plain.n_wall: p.n_fluid + p.n_wall]
    assert inside(box_wall).all()
    # 6 x 3 x 5 points; walls: all but the 4 x 1 x 4 core (x inside, the middle y row, the
    # bottom four z rows: the floor under them is no liquid)
    assert len(box_wall) == 6 * 3 * 5 - 4 * 1 * 4
    assert _min_distance(p.positions) == pytest.approx(L0, rel=1e-9)


def test_the_piston_is_the_left_wall_and_the_bed_continues_behind_it_in_3d():
    """The piston is the tank's left wall above the floor between the side walls (all its
    layers); the floor and side walls are continued behind it over its half stroke, with the
    floor's top row in the wall layer there; no two particles closer than l0."""
    s = flume(dim=3, length=0.6, wavemaker=PistonWavemaker(0.03, 1.0)).validate()
    p = build_particles(s)
    body = moving_bodies(s, p.positions, p.n_fluid)[0]
    x = p.positions[body.indices]
    layers = 1 + dummy_layer_count(s)
    assert len(body.indices) == layers * round(0.1 / L0) * round(0.4 / L0)
    assert (x[:, 0] < 0).all() and (x[:, 2] > 0).all() and (x[:, 1] > 0).all() \
        and (x[:, 1] < 0.1).all()
    a = body.parameters[0]
    walls = p.positions[p.n_fluid: p.n_fluid + p.n_wall]
    under = walls[(walls[:, 0] < 0) & (walls[:, 1] > 0) & (walls[:, 1] < 0.1)
                  & (walls[:, 2] < 0)]
    assert np.allclose(under[:, 2], -0.5 * L0)  # the floor's top row behind the piston: walls
    assert under[:, 0].min() < -a - (layers - 0.5) * L0
    assert len(under) == (layers + math.ceil(a / L0) + 1) * round(0.1 / L0)
    assert _min_distance(p.positions) == pytest.approx(L0, rel=1e-9)


# ---------------------------------------------------------------------- refusals
@pytest.mark.parametrize("change, field", [
    ({"solids": [SolidBox((0.5, 0.0), (0.9, 0.1))]}, "solids[0]"),
    ({"solids": [Slope(0.2, -0.1)]}, "solids[0].gradient"),
    ({"solids": [Slope(1.2, 0.1)]}, "solids[0].x_start"),
    ({"solids": [Gate(0.9, 1.0)]}, "solids[0].x"),
    ({"solids": [SolidBox((0.0, 0.0), (0.8, 0.3))]}, "solids"),
    ({"solids": ["box"]}, "solids[0]"),
    ({"wavemaker": PistonWavemaker(0.18, 1.0)}, "wavemaker.wave_height"),
    ({"wavemaker": PistonWavemaker(0.02, -1.0)}, "wavemaker.period"),
    ({"absorber": DampingZone(0.6, 1.2)}, "absorber"),
    ({"breaking": WaveBreaking()}, "breaking"),
])
def test_bad_solids_are_refused_in_one_line(change, field):
    with pytest.raises(ScenarioError) as err:
        flume(**change).validate()
    assert err.value.field == field
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("wall", ["mirror", "wet_wall"])
@pytest.mark.parametrize("change", [{"wavemaker": PistonWavemaker(0.02, 1.0)},
                                    {"solids": [Gate(0.3, 1.0)]},
                                    {"solids": [SolidBox((0.5, 0.0), (0.6, 0.05),
                                                         motion=LinearMotion((0.0, 0.1)))]}])
def test_moving_solids_are_refused_with_the_boundaries_that_assume_walls_at_rest(wall, change):
    """mirror / wet_wall give solid neighbours p_i + rho g . r_ij: no wall acceleration
    (wet_layer, which gives them no pressure, takes moving solids)."""
    import dataclasses

    scene = flume(**change)
    scene = dataclasses.replace(scene, numerics=dataclasses.replace(scene.numerics,
                                                                    wall_boundary=wall))
    with pytest.raises(ScenarioError) as err:
        scene.validate()
    assert err.value.field == "numerics.wall_boundary"
    assert "wall_layer" in str(err.value) and "\n" not in str(err.value)
    flume(**change).validate()  # the default wall_layer takes them
    # and so does wet_layer, which solves the wall layer as wall_layer does
    dataclasses.replace(scene, numerics=dataclasses.replace(scene.numerics,
                                                            wall_boundary="wet_layer")).validate()


def test_a_piston_pushes_the_liquid_on_wet_layer_walls():
    """wet_layer with a moving piston: the liquid is pushed (none behind the piston, the front
    of the piston wetted and never Dirichlet) and the run stays within the guard rails."""
    import dataclasses

    s = flume(wavemaker=PistonWavemaker(0.03, 4.0, ramp_periods=0.0))
    s = dataclasses.replace(s, numerics=dataclasses.replace(s.numerics, wall_boundary="wet_layer"))
    sim = Simulation(s)
    sim.run(t_end=0.3)
    x = sim.fluid_positions()
    a = moving_bodies(s, sim.model.initial_positions, sim.model.n_fluid)[0].parameters[0]
    piston = waves.piston_motion(sim.state.time, a, 4.0, 0.0)[0]
    assert piston > 0.01 and x[:, 0].min() > piston
    assert sim.stats.containment_corrections == 0


# ---------------------------------------------------------------------- moving walls
def test_a_piston_at_rest_is_todays_wall_bitwise():
    """A wavemaker of height 0 adds the moving-solids stage; the run is bitwise the fixed
    tank's (positions, velocities and pressure after 25 steps)."""
    fixed, rest = Simulation(flume()), Simulation(flume(wavemaker=PistonWavemaker(0.0, 1.0)))
    assert "moving solids" in rest.stage_names and "moving solids" not in fixed.stage_names
    fixed.run(max_steps=25)
    rest.run(max_steps=25)
    for name in ("positions", "velocities", "pressure"):
        assert getattr(fixed.state, name).numpy().tobytes() == \
            getattr(rest.state, name).numpy().tobytes(), name


def _column_volume(x, l0, x_from, x_to):
    """Liquid area (m^2) under the free surface between x_from and x_to: the mean over l0-wide
    columns of the top edge of their highest particle, times the width."""
    cols = np.floor((x[:, 0] - x_from) / l0).astype(int)
    tops = [x[cols == c, 1].max() + 0.5 * l0 for c in range(int(np.ceil((x_to - x_from) / l0)))
            if np.any(cols == c)]
    return float(np.mean(tops)) * (x_to - x_from)


def test_a_moving_piston_conserves_the_liquid_volume():
    """Given 0.8 m x 0.2 m of water and a piston pushing in by 0.054 m (0.6 s of a 4 s motion
    without ramp: 6.7 % of the liquid's area displaced), then the area under the free surface
    between the piston and the far wall equals that of the same tank with the piston at rest
    (which settles by 1 % meanwhile) within a fifth of the displaced area (measured: 0.65 % of
    the liquid, a tenth of the displaced area, short), and no liquid crosses the piston."""
    still = Simulation(flume(wavemaker=PistonWavemaker(0.0, 4.0, ramp_periods=0.0)))
    s = flume(wavemaker=PistonWavemaker(0.03, 4.0, ramp_periods=0.0))
    sim = Simulation(s)
    a = moving_bodies(s, sim.model.initial_positions, sim.model.n_fluid)[0].parameters[0]
    assert a == pytest.approx(0.03 / waves.biesel_height_to_stroke(
        waves.wavenumber(4.0, 0.2) * 0.2) / 2, rel=1e-12)
    sim.run(t_end=0.6)
    still.run(t_end=0.6)
    x = sim.fluid_positions()
    piston = waves.piston_motion(sim.state.time, a, 4.0, 0.0)[0]
    assert x[:, 0].min() > piston
    volume = _column_volume(x, L0, piston, 0.8)
    reference = _column_volume(still.fluid_positions(), L0, 0.0, 0.8)
    displaced = piston * 0.2
    assert displaced / (0.8 * 0.2) > 0.065
    assert abs(volume - reference) < 0.2 * displaced


def test_restart_with_a_moving_piston_is_bitwise(tmp_path):
    s = lambda: flume(wavemaker=PistonWavemaker(0.04, 1.0, ramp_periods=0.0))  # noqa: E731
    straight = Simulation(s())
    straight.run(max_steps=16)
    first = Simulation(s())
    first.run(max_steps=8)
    path = checkpoint.write_checkpoint(first, tmp_path / "piston.h5")
    second = Simulation(s())
    checkpoint.restore(second, path)
    second.run(max_steps=8)
    for name in ("positions", "velocities", "pressure"):
        assert getattr(straight.state, name).numpy().tobytes() == \
            getattr(second.state, name).numpy().tobytes(), name
    assert straight.state.time == second.state.time
    moved = straight.state.positions.numpy() - straight.model.initial_positions
    assert np.abs(moved[straight.model.n_fluid:, 0]).max() > 1e-3  # the piston did move


def test_a_gate_is_lifted_at_its_speed_and_the_clock_is_the_hosts_time():
    """The gate's particles sit at x0 + V t (t the host's time, computed by the device's own
    float64 clock), move at V, and liquid passes under the lifted gate."""
    s = flume(solids=[Gate(0.3, 1.5)])
    s.blocks = [FluidBlock("water", (0.0, 0.0), (0.3, 0.2))]
    sim = Simulation(s)
    sim.run(t_end=0.15)
    assert sim.context.extra["clock"].numpy()[0] == sim.state.time  # bitwise
    body = moving_bodies(s, sim.model.initial_positions, sim.model.n_fluid)[0]
    x, v = sim.state.positions.numpy(), sim.state.velocities.numpy()
    dy = x[body.indices, 1] - sim.model.initial_positions[body.indices, 1]
    assert dy == pytest.approx(np.full(dy.size, 1.5 * sim.state.time), abs=1e-12)
    assert np.all(v[body.indices, 1] == 1.5)
    assert sim.fluid_positions()[:, 0].max() > 0.3 + 4 * L0  # under the gate and beyond


def test_the_damping_zone_damps_only_inside():
    """Particles before the zone keep their velocities bitwise; inside, u = u* / (1 + c dt s^2)
    with the velocities the same run gives without the absorber stage."""
    zone = DampingZone(0.4, 0.8, coefficient=50.0)
    with_zone = Simulation(flume(absorber=zone, wavemaker=PistonWavemaker(0.03, 1.0, 0.0)))
    without = Simulation(flume(wavemaker=PistonWavemaker(0.03, 1.0, 0.0)))
    for sim in (with_zone, without):
        sim.run(max_steps=1)
    x = without.fluid_positions()
    vz, v0 = (s.state.velocities.numpy()[: s.model.n_fluid] for s in (with_zone, without))
    outside = x[:, 0] <= 0.4
    assert vz[outside].tobytes() == v0[outside].tobytes()
    sq = np.clip((x[~outside, 0] - 0.4) / 0.4, 0, 1) ** 2
    assert vz[~outside] == pytest.approx(v0[~outside] / (1 + 50.0 * with_zone.state.dt
                                                         * sq)[:, None], rel=1e-12)


def test_breaking_report_in_the_summary():
    from mpmps_warp.cli import summary

    s = flume(solids=[Slope(0.3, 0.2)], wavemaker=PistonWavemaker(0.04, 0.8, 1.0),
              probes=[WaterGauge("A", 0.2), WaterGauge("B", 0.5)], breaking=WaveBreaking())
    sim = Simulation(s)
    assert sim.stage_names[-1] == "wave breaking"
    assert [n for n, *_ in sim.probes.specs][-3:] == ["breaking_x", "breaking_depth",
                                                      "breaking_height"]
    sim.run(max_steps=3)
    assert "wave breaking    no complete wave" in summary(sim, 1.0)
