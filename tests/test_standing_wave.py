"""The standing-wave diagnostic (scenarios/standing_wave.py, validation/sloshing.py): the
cosine-topped fluid region, the mode-amplitude measures, the damped-sine fit, and the first
mode's period at a coarse resolution against linear theory."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mpmps_warp import FluidWaveBlock, Numerics, Phase, Scene, ScenarioError, Tank
from mpmps_warp.regions import _contains as region_contains
from mpmps_warp.regions import paint
from mpmps_warp.validation import sloshing

PHASES = [Phase("water", "liquid", density=1000.0, kinematic_viscosity=1e-6),
          Phase("wall", "solid", density=1000.0)]


def _scene(amplitude=0.02, l0=0.01, wavelength=None, tank_top=0.3, dim=2):
    lower, upper = (0.0,) * dim, (0.4,) + (0.1,) * (dim - 2) + (0.2,)
    return Scene(name="wave-block", dim=dim, phases=PHASES,
                 blocks=[FluidWaveBlock("water", lower, upper, amplitude=amplitude,
                                        wavelength=wavelength)],
                 tank=Tank(lower, upper[:-1] + (tank_top,)), t_end=1.0,
                 numerics=Numerics(l0=l0)).validate()


@pytest.mark.parametrize("amplitude", [0.02, -0.013, 0.0])
def test_wave_block_columns_follow_the_cosine(amplitude):
    """Every l0 column of the block holds round(z_top(x_c) / l0) lattice points from the floor
    up (a point belongs when its centre lies below z_top), on the tank's lattice."""
    l0 = 0.01
    s = _scene(amplitude, l0)
    pts, vel, _ = paint(s)
    b = s.blocks[0]
    cols = np.round(pts[:, 0] / l0 - 0.5).astype(int)
    assert np.allclose(pts / l0 - 0.5, np.round(pts / l0 - 0.5), atol=1e-9)  # on the lattice
    assert np.all(vel == 0)
    for c in range(40):
        z = np.sort(pts[cols == c, 1])
        xc = (c + 0.5) * l0
        expected = int(np.sum((np.arange(40) + 0.5) * l0 < b.top(xc)))
        assert len(z) == expected == round(b.top(xc) / l0)
        assert np.allclose(z, (np.arange(len(z)) + 0.5) * l0)
    # the region's membership test agrees with what it painted (later regions use it)
    axes = [(np.arange(40) + 0.5) * l0, (np.arange(30) + 0.5) * l0]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    assert int(region_contains(b, grid, l0).sum()) == len(pts)


def test_wave_block_volume_and_first_mode():
    """The cosine integrates to zero over the tank: the volume is L h up to the lattice's
    rounding; the first-mode amplitude of the painted particles (centre of mass and surface fit)
    is the one asked for, within the l0/2 steps of the columns."""
    l0, a = 0.005, 0.02
    pts, _, _ = paint(_scene(a, l0))
    assert len(pts) * l0 ** 2 == pytest.approx(0.4 * 0.2, abs=40 * l0 ** 2 / 4)
    assert sloshing.mode_amplitude_cm(pts[:, 0], 0.2, 0.4) == pytest.approx(a, rel=0.03)
    assert sloshing.mode_amplitude_surface(pts, l0, 0.4) == pytest.approx(a, rel=0.03)


def test_wave_block_wavelength_and_3d():
    """A given wavelength sets the cosine (one full wave in the tank: a crest at both ends);
    in 3D every y row is the same."""
    s = _scene(0.02, 0.01, wavelength=0.4)
    b = s.blocks[0]
    assert b.top(0.0) == pytest.approx(0.22) and b.top(0.2) == pytest.approx(0.18)
    assert b.top(0.4) == pytest.approx(0.22)
    s3 = _scene(0.02, 0.02, dim=3)
    pts, _, _ = paint(s3)
    rows = {round(y / 0.02 - 0.5): pts[np.isclose(pts[:, 1], y)] for y in np.unique(pts[:, 1])}
    assert len(rows) == 5
    counts = [len(r) for r in rows.values()]
    assert len(set(counts)) == 1 and counts[0] * 5 == len(pts)


@pytest.mark.parametrize("kwargs, field", [
    ({"amplitude": 0.2}, "blocks[0].amplitude"),           # empties the troughs
    ({"amplitude": 0.02, "tank_top": 0.21}, "blocks[0].amplitude"),  # crest above the tank
    ({"wavelength": -1.0}, "blocks[0].wavelength"),
])
def test_wave_block_refusals(kwargs, field):
    with pytest.raises(ScenarioError) as exc:
        _scene(**kwargs)
    assert exc.value.field == field


def test_mode_amplitude_cm_of_an_exact_profile():
    """Particles of equal mass filling z < h + a cos(kx) on a fine lattice: a_cm = a (the
    third mode is absent)."""
    h, L, a, dx = 0.2, 0.4, 0.01, 0.0005
    x = (np.arange(int(L / dx)) + 0.5) * dx
    z = (np.arange(int(0.3 / dx)) + 0.5) * dx
    X, Z = np.meshgrid(x, z, indexing="ij")
    inside = Z < h + a * np.cos(math.pi * X / L)
    assert sloshing.mode_amplitude_cm(X[inside], h, L) == pytest.approx(a, rel=2e-3)


def test_fit_damped_recovers_a_synthetic_decay():
    """A exp(-delta t) cos(omega t + phi) + c with noise: the fit returns T, delta and the
    damping per period; the extrema give the same damping."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.0, 5.0, 3000)
    T, delta = 0.75, 0.3
    a = 0.02 * np.exp(-delta * t) * np.cos(2 * math.pi * t / T) + 1e-4
    fit = sloshing.fit_damped(t, a + rng.normal(0, 2e-4, t.size), 0.8)
    assert fit["period"] == pytest.approx(T, rel=1e-3)
    assert fit["delta"] == pytest.approx(delta, rel=0.03)
    assert fit["damping_per_period"] == pytest.approx(1 - math.exp(-delta * T), rel=0.03)
    peaks = sloshing.peak_decay(t, a, T, 1e-4)
    assert peaks["damping_per_period"] == pytest.approx(1 - math.exp(-delta * T), rel=1e-2)


def test_linear_theory_of_the_tank():
    """omega^2 = g k tanh(kh), k = pi / L: T = 0.7474 s for h = 0.2 m, L = 0.4 m; the interior
    viscous loss 2 nu k^2 T is 9e-5 per period."""
    T = sloshing.linear_period(0.2, 0.4)
    k = math.pi / 0.4
    assert (2 * math.pi / T) ** 2 == pytest.approx(9.81 * k * math.tanh(k * 0.2), rel=1e-12)
    assert T == pytest.approx(0.7474, abs=1e-4)
    assert sloshing.viscous_damping_per_period(0.2, 0.4, 1e-6) == pytest.approx(9.2e-5, rel=0.01)


def test_standing_wave_period_and_first_half_period_at_10_per_depth():
    """The first mode at 10 particles per depth (200 liquid particles, 3 periods, a few seconds):
    the period within 5 % of linear theory (measured -2.6 % over 6 periods). The default scheme
    loses about half the amplitude in the first half period (measured at 10, 20 and 40 per
    depth, docs/waves.md "Standing-wave damping"); the gradient correction keeps clearly more
    of it (all of it as the correction was before a2f9f93, 77 % with the free-surface particles
    left uncorrected)."""
    params = {"per_depth": 10, "periods": 3.0}
    default = sloshing.run(params, keep_series=False)
    corrected = sloshing.run(params, ["numerics.gradient_correction=True"], keep_series=False)
    T0 = default["period_linear"]
    kept = {}
    for name, r in (("default", default), ("corrected", corrected)):
        assert r["status"] == "ok"
        assert abs(r["a_cm"]["fit"]["period"] / T0 - 1) < 0.05
        mags = r["a_cm"]["peaks"]["magnitudes"]
        kept[name] = mags[1] / mags[0]  # first extremum (t ~ T/2) over the initial amplitude
    assert kept["default"] < 0.65
    assert kept["corrected"] > kept["default"] + 0.15  # measured 0.77-1.05 against 0.48
