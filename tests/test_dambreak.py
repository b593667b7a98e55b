"""Dam break on a dry bed (2D, l0 = 0.01 m, 450 fluid particles) against Martin & Moyce (1952).

Martin & Moyce n^2 = 2: T = t sqrt(2 g / a), Z = x_front / a, a = column width (0.15 m here).
Data: validation/martin_moyce_1952_n2_2_front_ocellaris.csv (copied from ../shared/validation
with its source header).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from helpers import scenario

from mpmps_warp.probes import front_position
from mpmps_warp.stepper import Simulation

A, G = 0.15, 9.81
DATA = Path(__file__).resolve().parents[1] / "validation" / "martin_moyce_1952_n2_2_front_ocellaris.csv"


def martin_moyce():
    rows = [r for r in DATA.read_text().splitlines() if r and not r.startswith("#")][1:]
    t, z = np.array([[float(v) for v in r.split(",")] for r in rows]).T
    return t, z


@pytest.fixture(scope="module")
def run():
    sim = Simulation(scenario("dambreak", dim=2), "cpu")
    m = sim.model
    x0 = sim.fluid_positions()
    fronts, interior_density = {}, []
    targets = [1.0, 2.0, 3.0]
    while targets:
        sim.step()
        big_t = sim.state.time * np.sqrt(2 * G / A)
        if big_t >= targets[0]:
            # interpolate between the last two steps is unnecessary: dt * sqrt(2g/a) < 0.01
            fronts[targets.pop(0)] = front_position(sim.fluid_positions(), m.l0) / A
        s = sim.state.numpy()
        fs = s["free_surface"][: m.n_fluid] == 1
        interior_density.append(s["number_density"][: m.n_fluid][~fs].mean() / m.n0)
    return sim, x0, fronts, np.array(interior_density)


def _relative_error(fronts, big_t):
    t, z = martin_moyce()
    ref = np.interp(big_t, t, z)
    return (fronts[big_t] - ref) / ref


def test_initial_front_is_the_column_face():
    sim = Simulation(scenario("dambreak", dim=2), "cpu")
    assert front_position(sim.fluid_positions(), sim.model.l0) == pytest.approx(A)


@pytest.mark.parametrize("big_t", [2.0, 3.0])
def test_front_within_10_percent_of_martin_moyce(run, big_t):
    _, _, fronts, _ = run
    err = _relative_error(fronts, big_t)
    assert abs(err) < 0.10, f"T={big_t}: Z={fronts[big_t]:.3f}, error {err:+.1%}"


@pytest.mark.xfail(strict=True, reason=(
    "measured Z(T=1) = 1.52 vs Martin & Moyce 1.32 (+15 %, also +15 % at l0 = 0.005): the "
    "experiment's finite release time is not modelled; established SPH codes run 12-16 % ahead "
    "too (../shared/validation/README.md)"))
def test_front_at_t1_within_10_percent_of_martin_moyce(run):
    _, _, fronts, _ = run
    err = _relative_error(fronts, 1.0)
    assert abs(err) < 0.10, f"T=1: Z={fronts[1.0]:.3f}, error {err:+.1%}"


def test_particle_count_and_liquid_volume_are_conserved(run):
    sim, x0, _, density = run
    x = sim.fluid_positions()
    assert x.shape == x0.shape == (450, 3)
    assert np.isfinite(x).all()
    # every particle is still inside the tank (walls at x = 0 and 0.6, floor at 0)
    assert (x[:, 0] > 0).all() and (x[:, 0] < 0.6).all() and (x[:, 1] > 0).all()
    # the volume of the interior liquid: number density stays at n0 within 2 % at every step
    assert np.abs(density - 1.0).max() < 0.02, np.abs(density - 1.0).max()
