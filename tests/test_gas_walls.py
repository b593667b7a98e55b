"""The walls of a closed two-phase tank (issue 11): a wall-layer particle beside the liquid-gas
interface carries the pressure of the fluid beside it, and the walls hold still water under air
without the containment guard.

Before the wall-layer particles took the density of the fluid around them (kernels/multiphase.py),
a fluid-wall pair of the variable-density PPE used the fluid particle's density: a wall row that
saw gas within the Laplacian radius coupled 830 times more strongly to the gas than to the liquid
and took the gas's pressure (2D, l0 = 0.02 m, step 3: 18 Pa at the top liquid row's height against
187 Pa in the liquid beside it), so the liquid and the gas at the contact line were pushed into the
wall (2D: 635 containment corrections in 1 s; 3D: 472 in 80 steps, 18,219 in 1 s).
"""

from __future__ import annotations

import numpy as np
import pytest

from mpmps_warp.stepper import Simulation

from helpers import scenario

L0 = 0.02  # m; the scenario's 0.2 m of water under 0.2 m of air, closed 0.3 m tank


def still_water_air(dim: int, *overrides):
    # the wall collision distance of the 3D scenario off, and the density test that it replaced
    # with free_surface = "none" (under which the pressure pin alone is Dirichlet and is pressed
    # 0.006 l0 into the lid in most steps, docs/validation.md): these tests are about the walls'
    # densities
    return scenario("still_water_air", dim=dim,
                    overrides=(f"numerics.l0={L0}", "numerics.containment_limit=1.0",
                               "numerics.wall_collision_distance=None",
                               "numerics.free_surface='number_density'", *overrides))


def test_the_wall_beside_the_interface_carries_the_liquids_pressure():
    # Given the 2D tank after 3 steps
    sim = Simulation(still_water_air(2), "cpu")
    for _ in range(3):
        sim.step()
    m = sim.model
    x, p = sim.state.positions.numpy(), sim.state.pressure.numpy()
    wall = np.arange(m.n_fluid, m.n_pressure)
    wall = wall[np.abs(x[wall, 0] + L0 / 2) < 1e-9]  # the left wall layer
    fluid = np.arange(m.n_fluid)
    fluid = fluid[np.abs(x[fluid, 0] - L0 / 2) < 0.3 * L0]  # the first fluid column beside it
    # When the wall particles at the heights of the liquid's top three rows are compared with the
    # fluid particles beside them
    gaps = []
    for z in (0.15, 0.17, 0.19):
        pw = p[wall[np.abs(x[wall, 1] - z) < 1e-9]]
        pf = p[fluid[np.abs(x[fluid, 1] - z) < 0.3 * L0]]
        assert len(pw) == 1 and len(pf) >= 1
        gaps.append(abs(pw[0] - pf.mean()))
    # Then they agree to a quarter of rho_w g l0 (196 Pa); the gas-dominated wall rows gave
    # 9, 34 and 169 Pa
    assert max(gaps) < 0.25 * 1000.0 * 9.81 * L0, gaps


@pytest.mark.parametrize("dim, steps, smoothing", [(2, 496, True), (2, 496, False), (3, 80, True)])
def test_the_walls_hold_still_water_under_air(dim, steps, smoothing):
    # Given still water under air in the closed tank (2D to t = 1 s; 3D 80 steps, 0.16 s),
    # density smoothing on or off
    sim = Simulation(still_water_air(dim, f"numerics.density_smoothing={smoothing}"), "cpu")
    # When it runs
    contained = 0
    for _ in range(steps):
        contained += sim.step().contained
    # Then the containment guard never has to put a particle back (before: 635 corrections in 2D
    # with smoothing, 1,852 without; 472 in 3D)
    assert contained == 0
