"""One step of every scenario file in scenarios/ (globbed: a new file is covered automatically).

Each file is loaded through the one scenario loader (``load_scene``, its default arguments), built
on the CPU and advanced by one step; the state must then be physical: finite, as many fluid
particles as the blocks' volume holds on the l0 lattice, time advanced by the step's dt, every
fluid particle still inside the tank, speeds no more than a step of gravity can give (plus the
blocks' initial velocities), and fluid pressures positive on average and below the hydrostatic
pressure of the deepest liquid.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mpmps_warp.geometry import dummy_layer_count
from mpmps_warp.geometry import inside as inside_solid
from mpmps_warp.motion import solid_boxes
from mpmps_warp.regions import _contains as region_contains
from mpmps_warp.scenario import load_scene
from mpmps_warp.stepper import Simulation

SCENARIOS = sorted((Path(__file__).resolve().parents[1] / "scenarios").glob("*.py"))


def test_the_scenarios_folder_is_found():
    assert len(SCENARIOS) >= 4


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.name for p in SCENARIOS])
def test_one_step_of_every_scenario_is_physical(path):
    scene = load_scene(path)
    sim = Simulation(scene, "cpu")
    m, d, l0 = sim.model, scene.dim, scene.numerics.l0
    info = sim.step()

    # fluid count = the tank's lattice cells inside the union of the regions (regions may overlap:
    # a later one replaces the earlier ones' particles, it never adds any where they overlap)
    t = scene.tank
    axes = [t.lower[a] + (np.arange(round((t.upper[a] - t.lower[a]) / l0)) + 0.5) * l0
            for a in range(d)]
    centres = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    inside = np.zeros(len(centres), bool)
    for b in scene.blocks:  # boxes and spheres (regions.py)
        inside |= region_contains(b, centres, l0)
    for solid in solid_boxes(scene, 1 + dummy_layer_count(scene)):  # solids take their cells
        inside &= ~inside_solid(scene, solid, centres)
    assert m.n_fluid == int(inside.sum())
    boxes = sum(math.prod(u - lo for lo, u in zip(b.lower, b.upper)) if hasattr(b, "lower")
                else math.pi ** (d / 2) / math.gamma(d / 2 + 1) * b.radius ** d
                for b in scene.blocks)
    assert m.n_fluid <= round(boxes / l0 ** d)

    # finite state, one step of dt > 0 taken from t = 0
    x, v = sim.fluid_positions(), sim.state.velocities.numpy()[: m.n_fluid].astype(np.float64)
    p = sim.state.pressure.numpy()[: m.n_fluid].astype(np.float64)
    assert np.isfinite(x).all() and np.isfinite(v).all() and np.isfinite(p).all()
    assert info.step == sim.state.step == 1
    assert info.dt > 0 and sim.state.time == pytest.approx(info.dt, rel=1e-12, abs=0)
    assert info.ppe.converged

    # every fluid centre inside the tank, about l0/2 from its walls and floor as it started
    lower, upper = np.asarray(scene.tank.lower), np.asarray(scene.tank.upper)
    assert (x[:, :d] - lower > 0.4 * l0).all()
    assert (upper[: d - 1] - x[:, : d - 1] > 0.4 * l0).all()
    assert info.contained == 0

    # from rest (or the blocks' velocities) one step of gravity and pressure changes the speed
    # by about g dt (measured at most 1.9 g dt, at the dam-break face; 1.75 g dt at the 3D
    # column's toe on its wet_layer walls; 3.42 there on wet_wall, whose first solve counts the
    # floor's weight twice, docs/method.md (M25))
    g = float(np.linalg.norm(scene.gravity))
    u0 = max([float(np.linalg.norm(b.velocity)) for b in scene.blocks if b.velocity] + [0.0])
    # (the liquid: a gas beside a collapsing liquid is driven by the liquid's pressure field)
    speed = np.linalg.norm(v, axis=1)
    assert speed.max() == pytest.approx(info.max_speed, rel=1e-6)
    rho = max(ph.density for ph in scene.phases if ph.kind == "liquid")
    sigma = scene.physics.surface_tension or 0.0  # surface tension: at most sigma / (rho l0^2)
    assert speed[m.liquid].max() <= u0 + 3.0 * (g + sigma / (rho * l0 ** 2)) * info.dt

    # pressures: the liquid carries its weight (mean > 0), and no fluid pressure exceeds the
    # hydrostatic pressure of the deepest liquid (measured at most 0.94 rho g h, in the still
    # tank, where rho g (h - l0) is the exact value)
    depth = max(b.upper[-1] if hasattr(b, "upper") else b.centre[-1] + b.radius
                for b in scene.blocks) - scene.tank.lower[-1]
    if g > 0:
        assert p.mean() > 0.0
    assert p.max() <= 1.05 * rho * g * depth + (d - 1) * sigma / l0  # + a Laplace jump


@pytest.mark.parametrize("name", ["wave_flume", "wave_breaking"])
def test_the_wave_scenarios_run_the_wave_numerics_unless_asked_for_the_defaults(name):
    from mpmps_warp import Numerics, ScenarioError

    root = Path(__file__).resolve().parents[1] / "scenarios" / f"{name}.py"
    waves = load_scene(root).numerics
    plain = load_scene(root, params=["scheme=default"]).numerics
    # the three settings of docs/waves.md's combination, nothing else changed
    assert (waves.gradient_correction, waves.free_surface, waves.re_gradient) == \
        (True, "asymmetry", 3.1)
    defaults = Numerics()
    assert (plain.gradient_correction, plain.free_surface, plain.re_gradient) == \
        (defaults.gradient_correction, defaults.free_surface, defaults.re_gradient)
    changed = {k for k in vars(waves) if getattr(waves, k) != getattr(plain, k)}
    assert changed == {"gradient_correction", "free_surface", "re_gradient"}
    with pytest.raises(ScenarioError, match="unknown scheme 'fast'"):
        load_scene(root, params=["scheme=fast"])
