"""A 2D bubble rising in liquid: Hysing et al. (2009, Int. J. Numer. Meth. Fluids 60:1259)
test cases 1 and 2, set up from mpmps_warp/validation/data/hysing_2009_rising_bubble_parameters.csv
(a copy of the shared parameter file).

A bubble of radius 0.25 centred at (0.5, 0.5) in a closed 1 x 2 tank of liquid (rho_1 = 1000,
mu_1 = 10), g = 0.98, until t = 3: case 1 rho_2 = 100, mu_2 = 1, sigma = 24.5 (Re 35, Eo 10);
case 2 rho_2 = 1, mu_2 = 0.1, sigma = 1.96 (Re 35, Eo 125). The bubble is a gas phase of the
variable-density PPE; surface tension is ``physics.surface_tension`` (kernels/surface_tension.py).
The benchmark's walls: no-slip floor and lid, free-slip lateral walls (``Tank(free_slip=...)``;
until 2026-12-22 they were no-slip here, which slowed the bubble: docs/validation.md).
Probes: the bubble's centre of mass y_c, rise velocity v_c and circularity (sensors.py), and
the largest fluid speed.

    python -m mpmps_warp scenarios/rising_bubble.py --param case=1 --param l0=0.025
    python -m mpmps_warp scenarios/rising_bubble.py --dim 3 --param l0=0.05   # the 3D analogue
"""

import csv

from mpmps_warp import (Circularity, FluidBlock, FluidSphere, MaxSpeed, Numerics, Phase,
                        PhaseCentroid, Physics, RiseVelocity, Scene, Tank)
from mpmps_warp.validation.references import data_file

PARAMETERS = "hysing_2009_rising_bubble_parameters.csv"


def parameters(case: int) -> dict:
    """{quantity: value} of test case ``case`` (and of 'both') from the parameter file."""
    lines = [ln for ln in data_file(PARAMETERS).read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    out = {}
    for row in csv.DictReader(lines):
        if row["case"] in (str(case), "both"):
            out[row["quantity"]] = row["value"]
    return out


def scene(case: int = 1, l0: float = 0.025, dim: int = 2, dt_max: float | None = None) -> Scene:
    p = parameters(case)
    rho1, rho2 = float(p["rho1"]), float(p["rho2"])
    mu1, mu2, sigma, g = float(p["mu1"]), float(p["mu2"]), float(p["sigma"]), float(p["g"])
    width, height, radius = (float(p[k]) for k in ("domain_width", "domain_height",
                                                    "bubble_radius"))
    cx, cy = (float(c) for c in p["bubble_centre"].strip("()").split(","))
    side = (width,) * (dim - 1)
    centre = (cx,) * (dim - 1) + (cy,)
    lo, up = (0.0,) * dim, side + (height,)
    return Scene(
        name=f"rising-bubble-{case}-{dim}d",
        dim=dim,
        phases=[Phase("liquid", "liquid", density=rho1, kinematic_viscosity=mu1 / rho1),
                Phase("bubble", "gas", density=rho2, kinematic_viscosity=mu2 / rho2),
                Phase("wall", "solid", density=rho1)],
        blocks=[FluidBlock("liquid", lo, up), FluidSphere("bubble", centre, radius)],
        # the benchmark's lateral walls are free-slip, its floor and lid no-slip
        tank=Tank(lo, up, open_top=False,
                  free_slip=("x-", "x+") + (("y-", "y+") if dim == 3 else ())),
        t_end=float(p["end_time"]),
        # dt_max None: 0.2 l0 / max(sqrt(2 g H), capillary). Case 1 takes Hu & Adams' interface
        # pressure (with the csf force through the same gradient): V_max +10.7 / +10.0 % at l0 =
        # 1/40 / 1/60 against +19.9 / +25 % with the pair density, y_c(3) and c_min within a
        # point of it (docs/validation.md, "Hu & Adams with a balanced force"); case 2 keeps the
        # pair density, with which it lasts longer (t = 0.31 against 0.15 s at l0 = 1/40)
        # Case 1 also takes the gradient correction (the pressure and, balanced, the csf force
        # through C_i^-1): with the benchmark's side walls its late rise velocity goes from
        # +24.5 % to -1.0 % of the reference curve and y_c(3) from +10.1 to +0.2 % at l0 = 1/60
        # (docs/validation.md, "The gradient correction"); case 2 is unstable either way
        # (t = 0.25 s with it, 0.28 s without, l0 = 1/40)
        numerics=Numerics(l0=l0, dt_max=dt_max,
                          interface_pressure="hu_adams" if case == 1 else "pair_density",
                          gradient_correction=case == 1),
        physics=Physics(gravity=(0.0,) * (dim - 1) + (-g,), surface_tension=sigma),
        probes=[PhaseCentroid("y_c", "bubble"), RiseVelocity("v_c", "bubble"),
                MaxSpeed("max_fluid_speed")] + ([Circularity("circularity", "bubble")]
                                                if dim == 2 else []),
        description=f"Rising bubble, Hysing et al. 2009 test case {case}",
        reference="Hysing et al. 2009, Int. J. Numer. Meth. Fluids 60:1259 (TP2D reference "
                  "values in mpmps_warp/validation/data/hysing_2009_rising_bubble_reference.csv)",
    )
