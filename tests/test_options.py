"""The enhanced-MPS options (issue "Accurate wall pressure") and the stage registry's promise that
a switched-off term has no stage, no kernel and no launch."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from mpmps_warp import PressureSensor
from mpmps_warp.geometry import lattice_offsets
from mpmps_warp.kernels.weights import (hl_weight_numpy, make_hl_weight,
                                        make_weight_derivative, weight_derivative_numpy,
                                        weight_numpy)
from mpmps_warp.model import hl_coefficient
from mpmps_warp.stepper import Simulation

from helpers import scenario

KERNELS = ("koshizuka_oka", "shakibaeinia_jin")


@pytest.mark.parametrize("kernel", KERNELS)
def test_weight_derivative_matches_a_finite_difference(kernel):
    re = 0.031
    r = np.linspace(0.004, 0.030, 27)
    h = 1e-7
    fd = (weight_numpy(kernel, r + h, re) - weight_numpy(kernel, r - h, re)) / (2 * h)
    np.testing.assert_allclose(weight_derivative_numpy(kernel, r, re), fd, rtol=1e-6)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", [2, 3])
def test_device_weight_functions_agree_with_numpy(kernel, dim):
    re = 0.031
    r = np.linspace(0.0, 0.035, 36)
    d, k = make_weight_derivative(kernel, wp.float64), make_hl_weight(kernel, wp.float64, dim)

    @wp.kernel(module="unique")
    def evaluate(r: wp.array(dtype=wp.float64), re: wp.float64,
                 out: wp.array(dtype=wp.float64, ndim=2)):
        i = wp.tid()
        out[i, 0] = d(r[i], re)
        out[i, 1] = k(r[i], re)

    out = wp.zeros((len(r), 2), dtype=wp.float64)
    wp.launch(evaluate, dim=len(r), inputs=[wp.array(r, dtype=wp.float64), re], outputs=[out])
    got = out.numpy()
    inside = r > 1e-3
    np.testing.assert_allclose(got[inside, 0], weight_derivative_numpy(kernel, r, re)[inside],
                               rtol=1e-12)
    np.testing.assert_allclose(got[inside, 1], hl_weight_numpy(kernel, r, re, dim)[inside],
                               rtol=1e-12)


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("dim", [2, 3])
def test_higher_order_laplacian_is_exact_for_a_quadratic_on_the_lattice(kernel, dim):
    l0, ratio = 0.01, 3.1
    k = lattice_offsets(dim, ratio) * l0
    r = np.linalg.norm(k, axis=1)
    c = hl_coefficient(dim, kernel, ratio, l0)
    # phi = x^2 + 2 y^2 (+ 3 z^2): lap phi = 6 (12 in 3D); phi_ij = phi(r_ij) - phi(0)
    phi = k[:, 0] ** 2 + 2 * k[:, 1] ** 2 + 3 * k[:, 2] ** 2 if dim == 3 else \
        k[:, 0] ** 2 + 2 * k[:, 1] ** 2
    assert c * np.sum(phi * hl_weight_numpy(kernel, r, ratio * l0, dim)) == \
        pytest.approx(6.0 if dim == 2 else 12.0, rel=1e-12)


def _hydrostatic(*overrides, dim=2):
    sc = scenario("hydrostatic", dim=dim)
    from mpmps_warp.overrides import apply_override

    for o in overrides:
        apply_override(sc, o)
    sc.probes = [PressureSensor("floor", (0.15, 0.0))]
    return sc.validate()


OPTIONS = [
    ("numerics.wall_boundary='wet_wall'",), ("numerics.wall_boundary='mirror'",),
    ("numerics.wall_boundary='wet_layer'",), ("numerics.free_surface='asymmetry'",),
    ("numerics.shifting='lind2012'",),
    ("numerics.source_term='hs'",), ("numerics.source_term='ecs'",),
    ("numerics.gradient_correction=True",), ("numerics.laplacian='hl'",),
]


@pytest.mark.parametrize("option", OPTIONS, ids=lambda o: o[0].split("=")[1])
def test_each_option_holds_still_water_for_its_first_steps(option):
    # Given still water with an enhanced-MPS option, after 100 steps (82 ms)
    sim = Simulation(_hydrostatic(*option), "cpu")
    for _ in range(100):
        info = sim.step()
    # the floor sensor reads rho g H within 5 % and the liquid barely moves
    rgh = 1000.0 * 9.81 * 0.3
    assert abs(info.probes["floor"] / rgh - 1.0) < 0.05
    assert info.max_speed < 0.1


def test_mirror_boundary_solves_for_the_liquid_only_and_extrapolates_the_wall():
    sim = Simulation(_hydrostatic("numerics.wall_boundary='mirror'"), "cpu")
    m = sim.model
    assert sim.ppe.n_rows == m.n_fluid and "wall pressure" in sim.stage_names
    for _ in range(50):
        sim.step()
    x, p = sim.state.positions.numpy(), sim.state.pressure.numpy()
    floor = np.arange(m.n_fluid, m.n_pressure)
    floor = floor[(x[floor, 1] < 0) & (x[floor, 0] > 0.05) & (x[floor, 0] < 0.25)]
    # wall particles half a spacing below the floor: rho g (H_eff + l0/2), H_eff = H - l0/2
    np.testing.assert_allclose(p[floor], 1000.0 * 9.81 * 0.3, rtol=0.03)


@pytest.mark.parametrize("wall", ["wet_wall", "wet_layer"])
def test_wet_walls_are_never_dirichlet_beside_liquid(wall):
    sim = Simulation(_hydrostatic(f"numerics.wall_boundary='{wall}'"), "cpu")
    sim.step()
    m = sim.model
    x, fs = sim.state.positions.numpy(), sim.state.free_surface.numpy()
    wall = np.arange(m.n_fluid, m.n_pressure)
    beside = wall[x[wall, 1] < 0.28]  # the side walls below the surface and the floor
    dry = wall[x[wall, 1] > 0.35]  # side walls above the water (0.3 m) by more than r_e
    assert (fs[beside] == 0).all() and (fs[dry] == 1).all()


def test_wet_layer_walls_above_still_water_keep_the_density_test():
    # wet_wall keeps every wall within r_e of any liquid; wet_layer only those within r_e of
    # submerged (unflagged) liquid: the side walls just above the 0.3 m surface (z = 0.305 m)
    # see only the free-surface row within r_e = 2.1 l0, so they stay Dirichlet there (on the
    # wet_wall rule the wall column up to 2 l0 above still water carried 130-430 Pa)
    flags = {}
    for wall in ("wet_wall", "wet_layer"):
        sim = Simulation(_hydrostatic(f"numerics.wall_boundary='{wall}'"), "cpu")
        sim.step()
        m = sim.model
        x, fs = sim.state.positions.numpy(), sim.state.free_surface.numpy()
        walls = np.arange(m.n_fluid, m.n_pressure)
        above = walls[(x[walls, 1] > 0.30) & (x[walls, 1] < 0.31)]
        below = walls[x[walls, 1] < 0.28]
        flags[wall] = fs[above], fs[below]
        assert len(above) == 2 and (fs[below] == 0).all()
    assert (flags["wet_wall"][0] == 0).all() and (flags["wet_layer"][0] == 1).all()


def test_wet_wall_counts_the_floor_twice_and_wet_layer_once():
    # wet_wall's dummies carry p_i + rho g . r_ij (a Neumann condition dp/dn = rho g . n in the
    # PPE) while the source already sees the liquid falling into the wall at rest (the
    # divergence of u* = -g dt against u = 0): the first solve carries the column's weight twice,
    # and the floor row is then lifted until its number-density deficit cancels the extra
    # source. wet_layer keeps the wall layer's rows of wall_layer (dummies without pressure).
    rgh = 1000.0 * 9.81 * 0.3
    l0 = 0.01
    out = {}
    for wall in ("wet_wall", "wet_layer"):
        sim = Simulation(_hydrostatic(f"numerics.wall_boundary='{wall}'",
                                      "numerics.reorder_interval=0"), "cpu")  # ids stay put
        m = sim.model
        x0 = sim.state.positions.numpy()
        floor = np.arange(m.n_fluid, m.n_pressure)
        floor = floor[(x0[floor, 1] < 0) & (x0[floor, 0] > 0.0) & (x0[floor, 0] < 0.3)]
        bottom = np.nonzero(x0[: m.n_fluid, 1] < l0)[0]
        sim.step()
        first = sim.state.pressure.numpy()[floor].mean() / rgh
        for _ in range(299):
            sim.step()
        lift = sim.state.positions.numpy()[bottom, 1].mean() - 0.5 * l0
        n = sim.state.number_density.numpy()[bottom].mean() / m.n0
        out[wall] = first, lift / l0, n
    (first_w, lift_w, n_w), (first_l, lift_l, n_l) = out["wet_wall"], out["wet_layer"]
    # measured: 1.94 and 0.95 rho g H; +0.038 and -0.011 l0; n / n0 0.971 and 0.998
    assert 1.8 < first_w < 2.1 and 0.9 < first_l < 1.05
    assert lift_w > 0.03 and abs(lift_l) < 0.02
    assert n_w < 0.98 and n_l > 0.99


def test_asymmetry_test_keeps_an_expanded_interior_particle_wet():
    # Given still water whose interior is stretched (every spacing 8 % larger), the density
    # test flags the interior (n* < 0.97 n0) but the neighbour-distribution test does not
    flags = {}
    for test in ("number_density", "asymmetry"):
        sim = Simulation(_hydrostatic(f"numerics.free_surface='{test}'"), "cpu")
        m = sim.model
        x = sim.state.positions.numpy()
        x[: m.n_fluid, :2] = (x[: m.n_fluid, :2] - 0.15) * 1.08 + 0.15
        sim.state.positions.assign(x)
        sim.scratch.copy_solids_from(sim.state)
        sim._update_number_density()
        fs = sim.state.free_surface.numpy()[: m.n_fluid]
        xf = x[: m.n_fluid]
        interior = (np.abs(xf[:, 0] - 0.15) < 0.08) & (np.abs(xf[:, 1] - 0.15) < 0.08)
        flags[test] = fs[interior].mean()
    assert flags["number_density"] > 0.9 and flags["asymmetry"] == 0.0


def test_shifting_leaves_a_perfect_lattice_alone_and_evens_out_a_cluster():
    sim = Simulation(_hydrostatic("numerics.shifting='lind2012'",
                                  "physics.gravity=(0.0, 0.0)", "blocks.0.velocity=(1e-9, 0.0)"),
                     "cpu")
    shift = next(s for s in sim.stages if s.name == "particle shifting")
    m = sim.model
    x0 = sim.state.positions.numpy().copy()
    sim.grid.build(sim.state.positions)
    shift.launch()
    np.testing.assert_allclose(sim.state.positions.numpy(), x0, atol=1e-15)
    # one interior particle pushed 0.3 l0 towards its right neighbour: the shift moves it back
    k = int(np.argmin(np.linalg.norm(x0[: m.n_fluid, :2] - [0.155, 0.155], axis=1)))
    x = x0.copy()
    x[k, 0] += 0.003
    sim.state.positions.assign(x)
    sim.grid.build(sim.state.positions)
    shift.launch()
    assert sim.state.positions.numpy()[k, 0] < x[k, 0]


def test_a_switched_off_term_has_no_stage_no_kernel_and_no_launch(monkeypatch):
    # Given a scene with viscosity, collision, clamp and containment off
    sc = scenario("dambreak", dim=2)
    sc.physics.viscosity = sc.physics.collision = False
    sc.numerics.clamp_negative_pressure = sc.numerics.wall_containment = False
    sim = Simulation(sc.validate(), "cpu")
    names = sim.stage_names
    for absent in ("viscosity + gravity", "collision", "clamp negative pressure",
                   "tank containment", "particle shifting", "probes", "wall pressure"):
        assert absent not in names
    kernels = {k.key for k in sim.kernels}
    assert not any(key.startswith(("make_collision_kernel", "make_clamp_kernel",
                                   "make_containment_kernel", "make_viscosity_gravity_kernel"))
                   for key in kernels)
    # when a step runs, every launch is of one of the stages' kernels, none belongs to a
    # switched-off term
    launched = []
    real = wp.launch

    def counting(kernel, *args, **kwargs):
        launched.append(kernel.key)
        return real(kernel, *args, **kwargs)

    monkeypatch.setattr(wp, "launch", counting)
    sim.step()
    # each stage kernel exactly once (the PPE solve runs on the host with SciPy here)
    assert sorted(launched) == sorted(kernels)


def test_gradient_correction_leaves_free_surface_particles_on_the_plain_normalisation():
    # Given the same still-water step with and without the corrective matrix (the PPE is the
    # same: the option acts in the pressure correction only), the flagged free-surface particles
    # move exactly as without it, while the interior moves differently (one-sided neighbourhoods
    # make C_i ill-conditioned; corrected there, the 3D dam break at l0 = 0.015 m threw a jet out
    # of the domain at t = 0.67 s)
    runs = {}
    for gc in (False, True):
        sim = Simulation(_hydrostatic(f"numerics.gradient_correction={gc}"), "cpu")
        sim.step()
        runs[gc] = sim
    m = runs[True].model
    fs = runs[True].state.free_surface.numpy()[: m.n_fluid] != 0
    v = {gc: s.state.velocities.numpy()[: m.n_fluid] for gc, s in runs.items()}
    np.testing.assert_array_equal(runs[False].state.pressure.numpy(),
                                  runs[True].state.pressure.numpy())
    assert fs.sum() > 10 and (~fs).sum() > 100
    np.testing.assert_array_equal(v[True][fs], v[False][fs])
    assert np.abs(v[True][~fs] - v[False][~fs]).max() > 1e-6


# the gradient correction, the fluid pairs' collision distance 0.8 l0, the surface value and an
# artificial compressibility of 1e-8 1/Pa together (docs/validation.md, "Particle pairing and the
# collision distance"): at l0 = 0.01 m this holds issue 9's still-water targets in 2D for 10 s in
# three of three runs (floor within 1.6-1.8 % of rho g H after 0.5 s, 2.1-2.3 mm/s at 10 s)
STILL_WATER_SET = ("numerics.gradient_correction=True", "numerics.collision_distance=0.8",
                   "numerics.surface_pressure='hydrostatic'", "numerics.compressibility=1e-8")


def test_the_still_water_set_calms_ten_seconds_of_still_water():
    """The validation case hydrostatic-10s-2d at l0 = 0.02 m (H = 15 l0, 6,066 steps). Measured
    2026-12-22: the default's floor sensor swings over 0.62-1.40 rho g H after 0.5 s and the
    liquid's mean speed is 56 mm/s at 10 s; with the four settings 0.96-1.06 and 2.7 mm/s (at this
    coarse l0 the floor misses the +-2 % that l0 = 0.01 m meets). The bounds: issue 9's 5 mm/s,
    and a floor within 10 % (the default is at 40 %)."""
    from mpmps_warp.validation.pressure import hydrostatic_long

    res = hydrostatic_long(dim=2, overrides=STILL_WATER_SET + ("numerics.l0=0.02",), t_end=10.0)
    assert res.status == "ok", res.cause
    m = res.metrics
    assert m["floor_max_deviation"] < 0.1, m  # the default: 0.398
    assert m["mean_speed_end"] < 0.005, m  # the default: 0.056 m/s
