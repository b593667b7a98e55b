"""Tank containment: fluid centres beyond a wall's inner face are put back and reflected."""

from __future__ import annotations

import numpy as np
import warp as wp

from mpmps_warp.kernels.containment import make_containment_kernel


def _apply(x, v, lower, upper, dim, restitution=0.2, over_rim=False):
    """The kernel on an open tank; returns x, v, the corrections (and those above the rim)."""
    k = make_containment_kernel(wp.float64)
    vec = wp.types.vector(3, wp.float64)
    xa = wp.array(np.asarray(x, float), dtype=vec, device="cpu")
    va = wp.array(np.asarray(v, float), dtype=vec, device="cpu")
    count = wp.zeros(2, dtype=int, device="cpu")
    wp.launch(k, dim=len(x), device="cpu",
              inputs=[xa, va, vec(*lower), vec(*upper), dim - 1, dim - 1,
                      wp.float64(restitution)],
              outputs=[count])
    n = count.numpy()
    return (xa.numpy(), va.numpy(), int(n[0])) + ((int(n[1]),) if over_rim else ())


def test_particles_inside_are_untouched():
    x = [[0.1, 0.1, 0.05], [0.3, 0.01, 0.64]]
    v = [[1.0, -2.0, 0.5], [0.0, 0.0, -1.0]]
    x2, v2, n = _apply(x, v, (0, 0, 0), (0.6, 0.15, 0.7), dim=3)
    np.testing.assert_array_equal(x2, x)
    np.testing.assert_array_equal(v2, v)
    assert n == 0


def test_penetrating_particles_are_put_back_and_reflected_3d():
    # one through the floor, one through the far side wall (y), one through the end wall (x)
    x = [[0.3, 0.07, -0.02], [0.3, 0.16, 0.2], [0.61, 0.07, 0.2]]
    v = [[0.5, 0.0, -2.0], [0.0, 1.0, 0.0], [3.0, 0.0, 0.0]]
    x2, v2, n = _apply(x, v, (0, 0, 0), (0.6, 0.15, 0.7), dim=3)
    assert n == 3
    np.testing.assert_allclose(x2, [[0.3, 0.07, 0.0], [0.3, 0.15, 0.2], [0.6, 0.07, 0.2]])
    np.testing.assert_allclose(v2, [[0.5, 0.0, 0.4], [0.0, -0.2, 0.0], [-0.6, 0.0, 0.0]])


def test_the_open_top_is_not_a_wall_2d():
    x = [[0.3, 0.9, 0.0], [-0.01, 0.1, 0.0]]
    v = [[0.0, 2.0, 0.0], [-1.0, 0.0, 0.0]]
    x2, v2, n = _apply(x, v, (0, 0, 0), (0.6, 0.45, 0), dim=2)
    assert n == 1
    np.testing.assert_allclose(x2[0], x[0])  # above the rim: free
    np.testing.assert_allclose(x2[1], [0.0, 0.1, 0.0])
    np.testing.assert_allclose(v2[1], [0.2, 0.0, 0.0])


def test_spray_above_the_rim_is_put_back_and_counted_apart_3d():
    # Given an open 0.6 x 0.15 x 0.7 m tank: one particle through a side wall below the rim, two
    # spray particles crossing the side walls' planes above it (where the tank has no wall)
    x = [[0.3, 0.16, 0.5], [0.3, -0.01, 0.75], [0.62, 0.07, 1.1]]
    v = [[0.0, 1.0, 0.0], [0.0, -1.0, 2.0], [1.0, 0.0, -1.0]]
    x2, v2, n, over = _apply(x, v, (0, 0, 0), (0.6, 0.15, 0.7), dim=3, over_rim=True)
    # then all three are put back on the faces' planes, and the two above the rim counted apart
    assert (n, over) == (3, 2)
    np.testing.assert_allclose(x2, [[0.3, 0.15, 0.5], [0.3, 0.0, 0.75], [0.6, 0.07, 1.1]])
    # a particle that is only above the rim, inside the planes, is no correction at all
    assert _apply([[0.3, 0.07, 1.2]], [[0, 0, 1.0]], (0, 0, 0), (0.6, 0.15, 0.7), dim=3,
                  over_rim=True)[2:] == (0, 0)


# --- in a run ----------------------------------------------------------------------------------
import pytest  # noqa: E402

from mpmps_warp import FluidBlock, Numerics, Phase, Scene, Tank  # noqa: E402
from mpmps_warp.stepper import Simulation  # noqa: E402


def _small_tank(containment: bool) -> Scene:
    return Scene(
        name="splash", dim=2,
        phases=[Phase("water", "liquid", 1000.0, 1e-6), Phase("wall", "solid", 1000.0)],
        blocks=[FluidBlock("water", (0.0, 0.0), (0.06, 0.1))],
        tank=Tank((0.0, 0.0), (0.2, 0.2)), t_end=0.02,
        numerics=Numerics(l0=0.01, wall_containment=containment),
    )


def _push_into_floor(sim, k: int = 0, depth: float = 0.004) -> None:
    """Move fluid particle k below the floor's inner face, into the wall layer, moving down."""
    x, v = sim.state.positions.numpy(), sim.state.velocities.numpy()
    x[k, 1], v[k, 1] = -depth, -1.0
    sim.state.positions.assign(x)
    sim.state.velocities.assign(v)


def test_containment_puts_a_forced_penetration_back_and_counts_it():
    # Given a resting column one of whose bottom particles is pushed into the floor mid-run
    sim = Simulation(_small_tank(True), "cpu")
    assert "tank containment" in sim.stage_names
    infos = [sim.step() for _ in range(3)]
    assert sum(i.contained for i in infos) == 0
    _push_into_floor(sim)
    # when the run goes on, the containment stage puts it back on the floor's face (and counts
    # it), and the run's statistics carry the count
    info = sim.step()
    assert info.contained >= 1
    x = sim.fluid_positions()
    assert (x[:, 0] >= 0.0).all() and (x[:, 0] <= 0.2).all() and (x[:, 1] >= 0.0).all()
    infos.append(info)
    infos += [sim.step() for _ in range(5)]
    assert sum(i.contained for i in infos) == sim.stats.containment_corrections >= 1


def test_without_containment_a_forced_penetration_stays_below_the_floor():
    sim = Simulation(_small_tank(False), "cpu")
    for _ in range(3):
        sim.step()
    _push_into_floor(sim)
    info = sim.step()
    assert info.contained == 0 and sim.stats.containment_corrections == 0
    assert sim.fluid_positions()[0, 1] < 0.0


def test_without_containment_the_stage_does_not_exist_and_results_are_unchanged():
    on, off = Simulation(_small_tank(True), "cpu"), Simulation(_small_tank(False), "cpu")
    assert "tank containment" not in off.stage_names
    for _ in range(20):
        a, b = on.step(), off.step()
    # nothing penetrated in this gentle collapse, so the stage changed nothing, bitwise
    assert on.stats.containment_corrections == 0
    np.testing.assert_array_equal(on.fluid_positions(), off.fluid_positions())


def test_every_observer_is_finished_even_if_one_fails():
    sim = Simulation(_small_tank(True), "cpu")
    finished = []

    class Bad:
        def on_step(self, sim, info):
            pass

        def on_finish(self, sim, error):
            finished.append("bad")
            raise OSError("disk full")

    class Good(Bad):
        def on_finish(self, sim, error):
            finished.append("good")

    with pytest.raises(OSError, match="disk full"):
        sim.run(observers=[Bad(), Good()], max_steps=2)
    assert finished == ["bad", "good"]


# ---------------------------------------------------------------------- wall collision distance
L0_COLLIDE = 0.01


def _fall_onto(gap: float, count: int, fluid: float, wall: float, pressure: float = 0.0,
               pressureless_only: int = 0) -> float:
    """Particle 0 falling at 1 m/s onto particle 1 at rest 'gap' l0 below it; the first ``count``
    particles are fluid (count = 1: particle 1 is a wall). Returns particle 0's new vertical
    velocity after the collision kernel with the fluid and wall distances ``fluid``, ``wall``
    (l0); equal densities, restitution 0.2."""
    from mpmps_warp.kernels.collision import make_collision_kernel

    s, l0 = wp.float64, L0_COLLIDE
    vec = wp.types.vector(3, s)
    pos = np.array([[0.0, 0.0, gap * l0], [0.0, 0.0, 0.0]])
    x = wp.array(pos, dtype=vec, device="cpu")
    v = wp.array(np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 0.0]]), dtype=vec, device="cpu")
    grid = wp.HashGrid(8, 8, 8, device="cpu")
    grid.build(wp.array(pos.astype(np.float32), dtype=wp.vec3, device="cpu"), 2 * l0)
    phase = wp.array(np.array([0, 0 if count == 2 else 1], dtype=np.int32), device="cpu")
    density = wp.array(np.array([1000.0, 1000.0]), dtype=s, device="cpu")
    step = wp.array(np.array([1e-3]), dtype=wp.float64, device="cpu")
    p = wp.array(np.array([pressure, 0.0]), dtype=s, device="cpu")
    x_out, v_out = wp.zeros_like(x), wp.zeros_like(v)
    wp.launch(make_collision_kernel(s, "rows"), dim=count, device="cpu",
              inputs=[grid.id, count, x, v, phase, density, s(fluid * l0), s(wall * l0),
                      p, pressureless_only, s(0.2), step, x_out, v_out, 0, 1])
    return float(v_out.numpy()[0, 2])


def _collide(gap: float, wall_distance: float, pressure: float = 0.0,
             pressureless_only: int = 0) -> float:
    """One fluid particle 'gap' l0 above one wall particle (fluid pairs' distance 0.5 l0)."""
    return _fall_onto(gap, 1, 0.5, wall_distance, pressure, pressureless_only)


def test_the_wall_collision_distance_reaches_a_fluid_particle_the_fluid_distance_does_not():
    """At 0.8 l0 from a wall particle: untouched with the fluid pairs' 0.5 l0, and with a wall
    distance of 0.9 l0 its approach is cut by (1 + e) m_w / (m_f + m_w) = 0.6."""
    assert _collide(0.8, 0.5) == -1.0
    assert _collide(0.8, 0.9) == pytest.approx(-1.0 + 0.6, rel=1e-12)
    assert _collide(0.95, 0.9) == -1.0  # beyond the wall distance: untouched
    assert _collide(0.4, 0.5) == pytest.approx(-0.4, rel=1e-12)  # within both


def test_pressureless_wall_collision_spares_a_particle_that_carries_pressure():
    """numerics.wall_collision = "pressureless": the wall distance applies where the particle's
    last pressure is zero (free surface, clamped); one with pressure keeps the 0.5 l0."""
    assert _collide(0.8, 0.9, pressure=0.0, pressureless_only=1) == pytest.approx(-0.4)
    assert _collide(0.8, 0.9, pressure=50.0, pressureless_only=1) == -1.0
    assert _collide(0.8, 0.9, pressure=50.0, pressureless_only=0) == pytest.approx(-0.4)
    assert _collide(0.4, 0.9, pressure=50.0, pressureless_only=1) == pytest.approx(-0.4)


def _wall_scene(physics=None, **numerics) -> Scene:
    from mpmps_warp import Physics

    return Scene(name="w", dim=2, phases=[Phase("water", "liquid", 1000.0, 1e-6),
                                          Phase("wall", "solid", 1000.0)],
                 blocks=[FluidBlock("water", (0.0, 0.0), (0.1, 0.1))],
                 tank=Tank((0.0, 0.0), (0.2, 0.2)), t_end=0.1,
                 physics=physics or Physics(), numerics=Numerics(l0=0.01, **numerics))


@pytest.mark.parametrize("numerics, physics, field", [
    ({"wall_collision_distance": 1.0}, None, "numerics.wall_collision_distance"),
    ({"wall_collision_distance": -0.1}, None, "numerics.wall_collision_distance"),
    ({"wall_collision": "pressureless"}, None, "numerics.wall_collision"),
    ({"wall_collision": "some"}, None, "numerics.wall_collision"),
    ({"wall_collision_distance": 0.9}, {"collision": False}, "numerics.wall_collision_distance"),
])
def test_wall_collision_settings_that_cannot_be_meant_are_refused(numerics, physics, field):
    from mpmps_warp import Physics, ScenarioError

    with pytest.raises(ScenarioError) as err:
        _wall_scene(Physics(**physics) if physics else None, **numerics).validate()
    assert err.value.field == field and "\n" not in str(err.value)


def test_fluid_pairs_keep_their_distance_when_the_walls_have_a_larger_one():
    """Two fluid particles 0.8 l0 apart, approaching: untouched by a 0.9 l0 wall distance (the
    j >= count test), caught when the fluid distance reaches them."""
    assert _fall_onto(0.8, 2, 0.5, 0.9) == -1.0
    assert _fall_onto(0.8, 2, 0.85, 0.9) == pytest.approx(-0.4, rel=1e-12)


def test_wall_collisions_alone_keep_the_collision_stage():
    """collision_distance = 0 with a wall distance: the stage exists (walls only); both 0: none."""
    from mpmps_warp.stepper import Simulation

    walls_only = Simulation(_wall_scene(collision_distance=0.0, wall_collision_distance=0.9))
    assert "collision" in walls_only.stage_names
    none = Simulation(_wall_scene(collision_distance=0.0))
    assert "collision" not in none.stage_names



def test_the_summary_tells_walls_that_let_liquid_through_from_spray_over_the_rim():
    from mpmps_warp.cli import _containment_note
    from mpmps_warp.stepper import RunStats

    assert _containment_note(RunStats()) == ""
    walls = _containment_note(RunStats(containment_corrections=5))
    assert "walls alone did not hold" in walls
    spray = _containment_note(RunStats(containment_corrections=5, containment_over_rim=5))
    assert "all 5 above the rim" in spray and "did not hold" not in spray
    both = _containment_note(RunStats(containment_corrections=5, containment_over_rim=2))
    assert "3 below the rim" in both and "2 above the rim" in both
