"""Probes a scene asks for: pressure sensors, wave gauges, the surge front and the column height.

Declarative, like the rest of the scene (no Warp here); ``Scene(probes=[...])`` lists them and
probes.py evaluates them every step. Each probe's time series goes to the Rerun recording
(``/series/<name>``), to HDF5 (``/series/<name>``, with its unit) and, with ``--series OUT.csv``,
to a CSV file. Names must be unique identifiers (letters, digits, ``_``), as they become column
and dataset names.

- :class:`PressureSensor` ``(name, position, radius=None)`` [Pa]: the pressure at a point on a wall
  or in the liquid, averaged over a footprint as a sensor face integrates it: the kernel average
  ``p_s = sum_j p_j w(|x_j - x_s|; R) / sum_j w(|x_j - x_s|; R)`` over the pressure-carrying
  particles j (liquid and wall layer) within R of the point, with the Shakibaeinia-Jin weight
  w = (1 - r/R)^3 (1 + r/R)^3. R = ``radius`` (m), default 2 l0. A sensor with no particle in
  reach reads 0 (dry).
- :class:`WaterGauge` ``(name, x)`` [m]: the free-surface elevation (the vertical coordinate, m) at
  ``x`` (2D) or at ``(x, y)`` (3D): the top edge (centre + l0/2) of the highest liquid particle
  whose centre lies within l0 of the gauge's vertical line; the floor's level where no liquid is.
  With ``spray_gap=g`` (in l0, e.g. 2) detached spray is not read: the gauge takes the top of the
  liquid column that starts at the lowest liquid under the line and ends at the first empty
  stretch of more than g l0 (in bins of l0; a conductance or capacitance wire gauge measures
  the connected water, not droplets flying past it). Without it, spray over the line counts:
  SPHERIC test 2's H2 read 0.4-1.4 m of splash (docs/waves.md). Only liquid fills the bins, so a
  gas pocket (or a solid) longer than the gap inside the water also ends the column there: an
  air cavity under a plunging jet, a bubble crossing the line.
- :class:`SurgeFront` [m]: the edge of the liquid connected to the bulk along x (probes.front_position).
- :class:`ColumnHeight` [m]: the liquid's height at the wall behind a collapsing column
  (Martin & Moyce's residual height; probes.column_height).
- Phase-region probes (a bubble, a droplet; Hysing et al. 2009, Int. J. Numer. Meth. Fluids
  60:1259): :class:`PhaseCentroid` [m], the vertical coordinate of the centre of mass of the
  particles of ``phase`` (equal volumes: their mean); :class:`RiseVelocity` [m/s], their mean
  vertical velocity (Hysing's U_c); :class:`Circularity` [1], 2D, pi d_a / P_b, d_a the diameter
  of the circle of the region's area (particle count x l0^2) and P_b the perimeter of the 0.5
  contour of the region's colour field (probes.circularity); :class:`MaxSpeed` [m/s], the
  largest particle speed of ``phase`` (all fluid particles for None): spurious currents.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PressureSensor:
    name: str
    position: tuple  # m, a point on a wall face or in the liquid
    radius: float | None = None  # m, footprint; None = 2 l0
    unit = "Pa"


@dataclass
class WaterGauge:
    name: str
    x: float | tuple  # m: x in 2D, (x, y) in 3D
    spray_gap: float | None = None  # l0; None: the highest liquid particle (see the module doc)
    unit = "m"


@dataclass
class SurgeFront:
    name: str = "front_position"
    unit = "m"


@dataclass
class ColumnHeight:
    name: str = "column_height"
    wall_x: float | None = None  # m, the wall behind the column; None = the tank's lower x face
    unit = "m"


@dataclass
class PhaseCentroid:
    name: str
    phase: str
    unit = "m"


@dataclass
class RiseVelocity:
    name: str
    phase: str
    unit = "m/s"


@dataclass
class Circularity:
    name: str
    phase: str
    unit = "1"


@dataclass
class MaxSpeed:
    name: str = "max_fluid_speed"
    phase: str | None = None  # None: every fluid particle (liquid and gas)
    unit = "m/s"


PHASE_PROBES = (PhaseCentroid, RiseVelocity, Circularity, MaxSpeed)
PROBE_TYPES = (PressureSensor, WaterGauge, SurgeFront, ColumnHeight) + PHASE_PROBES
