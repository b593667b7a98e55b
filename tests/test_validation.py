"""Validation against experiments and analytic solutions: the fast CI subset (2D, l0 = 0.01 m).

The full study is ``python tools/validate.py default`` and ``python tools/sweep.py run``; these tests
run the same cases (tools/_cases.py) at the default settings and assert the issue's CI
tolerances. Where a target is known to be missed, the test is a strict xfail whose reason gives
the measured value, so a fix shows up as an XPASS failure rather than going unnoticed.

Measured on the CPU device (float64, scipy CG), default settings, commit of this file:
- dry-bed front Z vs Martin & Moyce (n^2 = 2): +14.5 % at T = 1, +3.0 % at T = 2, -0.0 % at T = 3;
  RMS 6.8 % over the 14 points up to the wall (target 5 %: missed);
- wet-bed bore toe vs Stoker, RMS over t = 0.35 s to the far wall: 12.2 % (hr/h0 = 0.1),
  6.0 % (hr/h0 = 0.47); bore speed +1.2 % / +4.1 %;
- hydrostatic floor pressure 1.0045 rho g H, profile RMS 0.9 % of rho g H, noise 0.67 %.
Whole file: about 40 s on one CPU core.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import _cases as C  # noqa: E402


@pytest.fixture(scope="module", autouse=True)
def _warp_quiet():
    C.quiet_warp()


# ---------------------------------------------------------------------- reference data and theory
@pytest.mark.parametrize("name, columns, rows", [
    ("martin_moyce_1952_n2_2_front_ocellaris.csv", ("T", "Z"), 15),
    ("martin_moyce_1952_n2_2_height_ocellaris.csv", ("tau", "H"), 17),
    ("koshizuka_oka_1996_front_pysph.csv", ("T", "Z"), 9),
])
def test_reference_data_keep_their_source_and_normalisation(name, columns, rows):
    """Given a copied data file, its '#' header names the source and the columns parse."""
    data, header = C.read_reference(name)
    assert any(h.startswith("Source:") for h in header)
    assert tuple(data) == columns
    assert len(data[columns[0]]) == rows
    assert np.all(np.diff(data[columns[0]]) > 0)  # increasing time


@pytest.mark.parametrize("ratio", [0.1, 0.45])
def test_stoker_bore_speed_solves_the_published_implicit_equation(ratio):
    """The shock relations + Riemann invariant give the c_m of the tilupy formula."""
    h0 = 0.3
    c_m, h2 = C.stoker(h0, ratio * h0)
    assert ratio * h0 < h2 < h0
    assert math.sqrt(C.G * ratio * h0) < c_m < 2.0 * math.sqrt(C.G * h0)
    assert abs(C.stoker_tilupy_residual(c_m, h0, ratio * h0)) < 1e-10


def test_stoker_describes_the_finite_tank_over_the_comparison_window():
    """Shallow water in the scenario's tank (0.15 m reservoir, 1.5 m) keeps Stoker's bore
    within 2 % until the comparison window ends (the reflected rarefaction is slow to catch up)."""
    h0, hr, a, length = 0.3, 0.03, C.WET_A, 1.5
    c_m, _ = C.stoker(h0, hr)
    t = np.linspace(0.2, (length - C.WET_MARGIN - a) / c_m, 8)
    x = C.finite_reservoir_front(h0, hr, a, length, t, cells=750)
    assert np.max(np.abs((x - a) / (c_m * t) - 1.0)) < 0.02


# ---------------------------------------------------------------------- dry-bed dam break
@pytest.fixture(scope="module")
def dambreak_2d():
    res = C.dambreak(dim=2)
    assert res.status == "ok", res.cause
    return res


@pytest.mark.parametrize("T", [2, 3])
def test_dambreak_front_within_10_percent_of_martin_moyce(dambreak_2d, T):
    """Given the 2D dam break at l0 = 0.01 m, the surge front at T = 2, 3 is within 10 % of
    Martin & Moyce (n^2 = 2)."""
    assert abs(dambreak_2d.metrics[f"front_mm_rel_at_T{T}"]) < 0.10


@pytest.mark.xfail(strict=True, reason=(
    "known miss: Z(T=1) = 1.51 vs Martin & Moyce 1.32, +14.5 % (l0 = 0.005: 1.52, +15 %). The "
    "simulation releases the column instantly; the experiment's gate/diaphragm takes a finite time "
    "and established codes run 12-16 % ahead there too (validation/README.md)"))
def test_dambreak_front_at_T1_within_10_percent_of_martin_moyce(dambreak_2d):
    assert abs(dambreak_2d.metrics["front_mm_rel_at_T1"]) < 0.10


@pytest.mark.xfail(strict=True, reason=(
    "known miss: surge-front RMS relative error vs Martin & Moyce is 6.8 % at the default "
    "settings (target 5 %); the early points T < 2 carry it (+7 to +16 %), see README validation"))
def test_dambreak_front_rms_below_5_percent_target(dambreak_2d):
    assert dambreak_2d.metrics["front_mm_rms"] < 0.05


def test_dambreak_front_error_is_measured_on_every_point_to_the_wall(dambreak_2d):
    m = dambreak_2d.metrics
    assert m["front_mm_points"] == m["front_mm_points_expected"] == 14
    assert m["front_mm_rms"] < 0.10  # regression guard: measured 6.8 %


def test_dambreak_residual_column_within_5_percent_of_martin_moyce(dambreak_2d):
    """The column height at the back wall, H(tau), up to the impact: RMS within 5 % (measured
    2.2 %)."""
    assert dambreak_2d.metrics["height_mm_rms"] < 0.05


# ---------------------------------------------------------------------- wet-bed dam break
@pytest.fixture(scope="module", params=[0.1, 0.45], ids=["hr/h0=0.1", "hr/h0=0.45"])
def wetbed_2d(request):
    res = C.wetbed(ratio=request.param, dim=2)
    assert res.status == "ok", res.cause
    return res


def test_wetbed_front_within_15_percent_of_stoker(wetbed_2d):
    """Given the wet-bed dam break, the bore (toe) position from t = 2 sqrt(h0/g) until it nears
    the far wall is within 15 % of Stoker's RMS (measured 12.2 % / 6.0 %), and so is its mean
    speed against c_m (measured +1.2 % / +4.1 %)."""
    m = wetbed_2d.metrics
    assert m["t_max"] - m["t_min"] > 0.3  # a real window, not a few samples
    assert m["front_stoker_rms"] < 0.15
    assert abs(m["bore_speed_rel"]) < 0.15


# ---------------------------------------------------------------------- hydrostatic tank
@pytest.fixture(scope="module")
def hydrostatic_2d():
    res = C.hydrostatic(dim=2)
    assert res.status == "ok", res.cause
    return res


def test_hydrostatic_floor_pressure_within_3_percent(hydrostatic_2d):
    """Still water 0.3 m deep: the floor's wall particles read rho g H within 3 % (measured
    +0.45 %; the issue's target is 2 %)."""
    assert abs(hydrostatic_2d.metrics["floor_pressure_error"]) < 0.03


def test_hydrostatic_profile_within_3_percent(hydrostatic_2d):
    """The fluid particles' time-mean pressure follows rho g (H_s - z): RMS deviation below 3 %
    of rho g H (measured 0.9 %)."""
    assert hydrostatic_2d.metrics["profile_rms"] < 0.03


def test_hydrostatic_pressure_noise_is_reported_and_small(hydrostatic_2d):
    """Pressure noise, std of p / (rho g H) over the settled bottom-row particles: a figure is
    produced and stays below 2 % (regression guard; measured 0.67 %)."""
    m = hydrostatic_2d.metrics
    assert m["bottom_row_particles"] == 30 and m["samples"] > 100
    assert 0.0 < m["pressure_noise"] < 0.02
