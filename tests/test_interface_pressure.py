"""The pressure gradient across a liquid-gas interface (``numerics.interface_pressure``): where
still water under air puts its interface, from the liquid's pressure profile (tools/
pressure_rows.py does the same for a whole report), and the refusal of an unknown choice."""

from __future__ import annotations

import numpy as np
import pytest

from mpmps_warp.errors import ScenarioError
from mpmps_warp.scenario import load_scene
from mpmps_warp.stepper import Simulation

from helpers import ROOT

L0, WATER = 0.02, 0.2  # m: the scenario's water depth under 0.2 m of air


def interface_height(interface: str, t_end: float = 0.3) -> float:
    """Where the straight line through the liquid's interior rows (the middle 60 % of the tank,
    mean over the second half of the run) reaches p = 0, in m."""
    scene = load_scene(ROOT / "scenarios" / "still_water_air.py", dim=2)
    scene.numerics.l0 = L0
    scene.numerics.interface_pressure = interface
    sim = Simulation(scene.validate(), "cpu")
    m = sim.model
    liquid = m.arrays.ppe_density.numpy()[: m.n_fluid] > 500.0
    z_all, p_all = [], []
    while sim.state.time < t_end:
        sim.step()
        if sim.state.time > t_end / 2:
            x = sim.state.positions.numpy()[: m.n_fluid]
            p = sim.state.pressure.numpy()[: m.n_fluid]
            keep = liquid & (x[:, 0] > 0.06) & (x[:, 0] < 0.24)
            z_all.append(x[keep, 1])
            p_all.append(p[keep])
    z, p = np.concatenate(z_all), np.concatenate(p_all)
    rows = np.round(z / L0 - 0.5).astype(int)
    interior = (rows >= 2) & (rows <= rows.max() - 2)
    centres = [(r + 0.5) * L0 for r in np.unique(rows[interior])]
    means = [p[rows == r].mean() for r in np.unique(rows[interior])]
    slope, intercept = np.polyfit(centres, means, 1)
    assert slope == pytest.approx(-1000.0 * 9.81, rel=0.01)  # the liquid's weight is carried
    return -intercept / slope


def test_hu_adams_interface_pressure_puts_the_interface_where_it_is():
    # Given still water (0.2 m) under air in a closed tank, l0 = 0.02 m
    # Then with the inter-particle pressure of Hu & Adams the liquid's pressure reaches zero at
    # the physical interface (tools/pressure_rows.py over 0.2-0.4 s: +0.013 l0), while the
    # pair-density gradient puts it about half a spacing higher (+0.54 l0: the floor's +4.6 %)
    assert abs(interface_height("hu_adams") - WATER) < 0.1 * L0
    assert interface_height("pair_density") - WATER > 0.4 * L0


def test_unknown_interface_pressure_is_refused():
    scene = load_scene(ROOT / "scenarios" / "still_water_air.py", dim=2)
    scene.numerics.interface_pressure = "average"
    with pytest.raises(ScenarioError, match=r"numerics\.interface_pressure.*hu_adams"):
        scene.validate()


def test_the_two_layer_column_is_in_balance_only_with_the_own_density_minimum():
    """With the exact sharp-interface hydrostatic pressure on the initial lattice and no density
    smoothing, Hu & Adams' form (whose p_min term carries 1 / rho_i) leaves every row in balance;
    the default pair-density form does not: its p_min term (p_i - p_min,i) sum_j c_ij e_ij has
    c_ij = 2 / (rho_i + rho_j), whose sum does not vanish across the interface, and the first air
    row gets no support at all (docs/validation.md, "Why the interface sits high")."""
    from mpmps_warp.validation.balance import row_accelerations

    g = 9.81
    rows = row_accelerations(("numerics.interface_pressure='hu_adams'",
                              "numerics.density_smoothing=False"))
    assert len(rows) >= 10 and max(abs(a) for _, _, a in rows) < 1e-3 * g
    rows = row_accelerations(("numerics.density_smoothing=False",))
    first_gas = min((z, a) for z, kind, a in rows if kind == "gas")
    assert first_gas[1] < -0.9 * g
    assert max(abs(a) for z, kind, a in rows if abs(z - 0.2) > 0.04) < 1e-3 * g


def test_the_rising_bubble_takes_hu_adams_for_case_1_only():
    """Measured choice (docs/validation.md, "Hu & Adams with a balanced force"): case 1's V_max
    +10 % instead of +20-25 %; case 2 lasts longer with the pair density."""
    from helpers import scenario

    assert scenario("rising_bubble", case=1).numerics.interface_pressure == "hu_adams"
    assert scenario("rising_bubble", case=2).numerics.interface_pressure == "pair_density"
    # and case 1 the gradient correction (docs/validation.md: y_c(3) +0.2 % at l0 = 1/60)
    assert scenario("rising_bubble", case=1).numerics.gradient_correction is True
    assert scenario("rising_bubble", case=2).numerics.gradient_correction is False
