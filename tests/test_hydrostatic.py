"""Still water: hydrostatic pressure, no escaping particles, conserved volume (2D, CPU)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import scenario

from mpmps_warp.stepper import Simulation

RHO, G, H = 1000.0, 9.81, 0.3


@pytest.fixture(scope="module")
def settled():
    # Given 0.3 m of still water in a 0.3 m tank at l0 = 0.01 m (900 fluid particles)
    sim = Simulation(scenario("hydrostatic", dim=2), "cpu")
    m = sim.model
    x0 = sim.fluid_positions()
    floor_p, bottom_p, speeds = [], [], []
    # When it runs for 0.5 s and we sample the second half
    while sim.state.time < 0.5:
        info = sim.step()
        speeds.append(info.max_speed)
        if sim.state.time > 0.25:
            s = sim.state.numpy()
            x, p = s["positions"], s["pressure"]
            wall = np.arange(m.n_fluid, m.n_pressure)
            floor = wall[(x[wall, 1] < 0) & (x[wall, 0] > 0.05) & (x[wall, 0] < 0.25)]
            floor_p.append(p[floor].mean())
            fl = np.arange(m.n_fluid)
            bottom = fl[(x[fl, 1] < m.l0) & (x[fl, 0] > 0.05) & (x[fl, 0] < 0.25)]
            bottom_p.append(p[bottom] / (RHO * G * H))
    return sim, x0, np.array(floor_p), np.array(bottom_p), np.array(speeds)


def test_floor_pressure_is_rho_g_h_within_3_percent(settled):
    sim, _, floor_p, _, _ = settled
    # The floor's wall layer lies l0/2 below the floor and the effective free surface l0/2 below
    # the top layer's edge, so the floor sensor reads rho g H.
    ratio = floor_p.mean() / (RHO * G * H)
    assert abs(ratio - 1.0) < 0.03, ratio


def test_pressure_profile_is_linear_in_depth(settled):
    sim, _, _, _, _ = settled
    s = sim.state.numpy()
    m = sim.model
    x, p, fs = s["positions"][: m.n_fluid], s["pressure"][: m.n_fluid], s["free_surface"][: m.n_fluid]
    inner = (fs == 0) & (x[:, 0] > 0.05) & (x[:, 0] < 0.25) & (x[:, 1] < H - 3 * m.l0)
    expected = RHO * G * (H - 0.5 * m.l0 - x[inner, 1])
    err = np.abs(p[inner] - expected) / (RHO * G * H)
    assert err.max() < 0.05 and err.mean() < 0.02, (err.max(), err.mean())


def test_pressure_noise_is_small(settled):
    _, _, _, bottom_p, _ = settled
    noise = np.mean([b.std() for b in bottom_p])
    assert noise < 0.02, noise


def test_water_stays_still_and_in_place(settled):
    sim, x0, _, _, speeds = settled
    x = sim.fluid_positions()
    # no particle lost, none escaped (the guard rails would have raised), and barely moved
    assert len(x) == len(x0) == 900
    # Spurious currents are a known MPS weakness: they start at the corners where the surface
    # meets the walls. Measured (l0 = 0.01 m, 0.5 s): mean |u| 0.013 m/s, max 0.14 m/s, bounded
    # (max 0.28 m/s at 2 s). This guards against a regression to an unstable tank.
    v = sim.state.numpy()["velocities"][: sim.model.n_fluid]
    assert np.linalg.norm(v, axis=1).mean() < 0.02 * np.sqrt(G * H)
    assert speeds.max() < 0.15 * np.sqrt(G * H), speeds.max()
    moved = np.linalg.norm(x - x0, axis=1)
    assert np.median(moved) < 0.2 * sim.model.l0  # the bulk stays near its site (0.13 l0)
    assert moved.max() < sim.model.l0  # corner particles drift (measured 0.9 l0), none swaps
    # volume: the interior number density stays at n0
    s = sim.state.numpy()
    fs = s["free_surface"][: sim.model.n_fluid] == 1
    ratio = s["number_density"][: sim.model.n_fluid][~fs].mean() / sim.model.n0
    assert abs(ratio - 1.0) < 0.01, ratio
