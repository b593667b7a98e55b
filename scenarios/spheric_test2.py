"""SPHERIC benchmark test 2: the MARIN 3D dam break with a box obstacle (Kleefsman et al. 2005,
J. Comput. Phys. 206:363-393).

Geometry from mpmps_warp/validation/data/spheric_test2_kleefsman2005_geometry.csv (a copy of
../shared/validation/, with its sources): tank 3.22 x 1.0 x 1.0 m (x from the wall on the box
side, y across, centred on 0, z up), water column 1.228 x 1.0 x 0.55 m against the far wall
(x = 1.992 .. 3.22), box 0.161 x 0.403 x 0.161 m at x = 0.6635 .. 0.8245 on the floor. Gauges H1-H4
(water height, the positions of the Lethe set-up; AQUAgpusph's are 0.032 m smaller, the file says
which is right is unresolved) and pressure sensors P1-P4 on the box's water-facing face, P5-P8 on
its top.

Lattice: the tank's closed extents (3.22 m, 1.0 m) must be multiples of l0, so l0 = 0.02 / n:
l0 = 0.01 m gives 675,400 liquid and about 1.1e6 particles in all, l0 = 0.02 / 3 m 2.28e6
liquid. The column's face (x = 1.992) is moved to the nearest lattice line (1.99 m at l0 = 0.01);
the box's faces off the lattice are represented by the lattice points inside it (at l0 = 0.01 the
water-facing face sits at 0.82 m instead of 0.8245 m). The default is the section y = 0 (2D,
6,765 liquid particles, CPU-sized, as the scenario tests run every file); the benchmark is
``--dim 3``:

    python -m mpmps_warp scenarios/spheric_test2.py --dim 3 --device cuda --series spheric2.csv
    python -m mpmps_warp scenarios/spheric_test2.py --dim 3 --param l0=0.02 --max-steps 5
"""

import csv

from mpmps_warp import Numerics, Phase, PressureSensor, Scene, SolidBox, Tank, WaterGauge
from mpmps_warp.scene import FluidBlock
from mpmps_warp.validation.references import data_file

GEOMETRY = "spheric_test2_kleefsman2005_geometry.csv"
# m above the 1 m rim that spray may reach before it counts as lost: the 3D run at l0 = 0.01 m
# threw a droplet past the default one tank height at t = 0.78 s (docs/waves.md); 3 m holds a
# droplet of up to 7.7 m/s, about 2.4 times the column's sqrt(2 g H)
SPRAY_HEADROOM = 3.0
# the gauges read the water column connected to the floor (an empty stretch of more than 2 l0
# ends it), not the splash over their lines: the first 3D run's H2 read 0.4-1.4 m of spray
SPRAY_GAP = 2.0


def _table() -> dict:
    lines = [ln for ln in data_file(GEOMETRY).read_text().splitlines() if not ln.startswith("#")]
    return {row["item"]: row for row in csv.DictReader(lines)}


def _range(text: str) -> tuple:
    lo, hi = text.split("..")
    return float(lo), float(hi)


def scene(l0: float = 0.01, dim: int = 2, t_end: float = 6.0) -> Scene:
    g = _table()
    length, width, height = (float(g[k]["value_m"]) for k in ("tank_length", "tank_width",
                                                               "tank_height"))
    water_x = _range(g["water_column_x_range"]["x_m"])
    water_h = float(g["water_column_height"]["value_m"])
    box_x, box_y = _range(g["box_x_range"]["x_m"]), _range(g["box_y_range"]["y_m"])
    box_h = float(g["box_height_z"]["value_m"])
    x_column = round(water_x[0] / l0) * l0
    y = (-0.5 * width, 0.5 * width)
    gauges = [("H1", "H1 (Lethe label)"), ("H2", "H2"), ("H3", "H3 (Lethe label)"), ("H4", "H4")]
    sensors = [f"P{k}" for k in range(1, 9)]
    if dim == 3:
        tank = Tank((0.0, y[0], 0.0), (length, y[1], height), headroom=SPRAY_HEADROOM)
        block = FluidBlock("water", (x_column, y[0], 0.0), (length, y[1], water_h))
        box = SolidBox((box_x[0], box_y[0], 0.0), (box_x[1], box_y[1], box_h))
        probes = [WaterGauge(name, (float(g[key]["x_m"]), float(g[key]["y_m"])),
                             spray_gap=SPRAY_GAP)
                  for name, key in gauges]
        probes += [PressureSensor(p, (float(g[p]["x_m"]), float(g[p]["y_m"]),
                                      float(g[p]["z_m"]))) for p in sensors]
    else:
        tank = Tank((0.0, 0.0), (length, height), headroom=SPRAY_HEADROOM)
        block = FluidBlock("water", (x_column, 0.0), (length, water_h))
        box = SolidBox((box_x[0], 0.0), (box_x[1], box_h))
        probes = [WaterGauge(name, float(g[key]["x_m"]), spray_gap=SPRAY_GAP)
                  for name, key in gauges]
        probes += [PressureSensor(p, (float(g[p]["x_m"]), float(g[p]["z_m"]))) for p in sensors]
    return Scene(
        name=f"spheric-test2-{dim}d", dim=dim,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1.0e-6),
                Phase("wall", "solid", density=1000.0)],
        blocks=[block], tank=tank, t_end=t_end,
        numerics=Numerics(l0=l0, ppe_preconditioner="multigrid"),
        probes=probes, solids=[box],
        description="SPHERIC test 2: 3D dam break (column 1.228 x 1 x 0.55 m) onto a box",
        reference="Kleefsman et al. 2005, J. Comput. Phys. 206:363-393; SPHERIC benchmark 2")
