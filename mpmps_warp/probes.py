"""Probes: the time series a run reports every step, evaluated from the scene's list.

Three kinds, one registry (:class:`ProbeSet`, built once from the scene):

- run series, always there, from the step's report: total and kinetic energy, max speed, Courant
  number, dt, PPE iterations and residual, free-surface count (:data:`RUN_SERIES`);
- device probes of the scene (sensors.py: PressureSensor, WaterGauge), evaluated by the "probes"
  stage (kernels/probes.py) into the step's report, so they cost no extra read-back;
- host probes of the scene (SurgeFront, ColumnHeight), evaluated from host copies of the fluid
  positions only when an output asks for the step's values.

``ProbeSet.values(sim, info)`` gives ``{name: value}`` for a step (cached per step, so several
outputs share one evaluation); ``ProbeSet.specs`` gives ``(name, unit, description)`` in order.

Host functions below (front position, column height) also serve the validation cases.

Surge front: a particle stands for a cell of width l0, so the liquid's edge is its centre plus
l0 / 2 (the initial column edge is then exactly the block face). ``front_position`` is the edge of
the liquid connected to the bulk: walking along x through the sorted particle positions, the first
gap wider than ``gap`` (default 2 l0) ends the bulk, so isolated splashes ahead do not count.
``front_position(..., connected=False)`` is the plain maximum.
"""

from __future__ import annotations

import re

import numpy as np

from .sensors import (PHASE_PROBES, Circularity, ColumnHeight, MaxSpeed, PhaseCentroid,
                      PressureSensor, RiseVelocity, SurgeFront, WaterGauge)


def front_position(x_fluid: np.ndarray, l0: float, axis: int = 0, connected: bool = True,
                   gap: float | None = None) -> float:
    xs = np.sort(np.asarray(x_fluid)[:, axis])
    if xs.size == 0:
        return float("nan")
    if connected:
        gap = 2.0 * l0 if gap is None else gap
        jumps = np.flatnonzero(np.diff(xs) > gap)
        if jumps.size:
            xs = xs[: jumps[0] + 1]
    return float(xs[-1] + 0.5 * l0)


def column_height(x_fluid: np.ndarray, l0: float, wall_x: float, dim: int,
                  width: float | None = None) -> float:
    """Height of the liquid at the wall behind the column (Martin & Moyce's residual height):
    top edge of the particles within ``width`` (default 2 l0) of the wall at ``wall_x``."""
    width = 2.0 * l0 if width is None else width
    x = np.asarray(x_fluid)
    near = x[:, 0] < wall_x + width
    if not near.any():
        return 0.0
    return float(x[near, dim - 1].max() + 0.5 * l0)


def colour_field(x_region: np.ndarray, l0: float, spacing: float | None = None,
                 radius: float = 3.0):
    """(xs, ys, C): the colour of a 2D region of particles on a grid of ``spacing`` (default
    l0/4) around it, C = sum_j w(|g - x_j|; R) / n_R with the Shakibaeinia-Jin weight,
    R = ``radius`` l0 (3: a lattice disc of radius 10 l0 or more reads 0.9965-1.001, 2 l0 gave
    0.984-0.991) and n_R the same sum over the full l0 lattice (so C = 1 inside, 0 outside
    and 1/2 half a spacing beyond the last particle centre, on the lattice)."""
    from scipy.spatial import cKDTree

    from .kernels.weights import weight_numpy
    from .geometry import lattice_offsets

    h, R = spacing or 0.25 * l0, radius * l0
    lo, up = x_region.min(axis=0) - R - h, x_region.max(axis=0) + R + h
    xs, ys = np.arange(lo[0], up[0], h), np.arange(lo[1], up[1], h)
    g = np.stack(np.meshgrid(xs, ys, indexing="ij"), axis=-1).reshape(-1, 2)
    pairs = cKDTree(g).sparse_distance_matrix(cKDTree(x_region), R, output_type="coo_matrix")
    c = np.bincount(pairs.row, weights=weight_numpy("shakibaeinia_jin", pairs.data, R),
                    minlength=len(g))
    lattice = np.vstack([lattice_offsets(2, radius), [[0.0, 0.0]]]) * l0
    n_R = weight_numpy("shakibaeinia_jin", np.linalg.norm(lattice, axis=1), R).sum()
    return xs, ys, (c / n_R).reshape(len(xs), len(ys))


def contour_length(xs: np.ndarray, ys: np.ndarray, c: np.ndarray, level: float = 0.5) -> float:
    """Length of the ``level`` contour of the grid field ``c`` (marching squares, linear
    interpolation along cell edges; a saddle cell is split by its centre value)."""
    a = c >= level
    v = [c[:-1, :-1], c[1:, :-1], c[1:, 1:], c[:-1, 1:]]  # corners 00, 10, 11, 01
    inside = [a[:-1, :-1], a[1:, :-1], a[1:, 1:], a[:-1, 1:]]
    x0, y0 = np.meshgrid(xs[:-1], ys[:-1], indexing="ij")
    hx, hy = xs[1] - xs[0], ys[1] - ys[0]
    corner = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
    points, crossed = [], []
    for k in range(4):  # edge k runs from corner k to corner k+1
        m = (k + 1) % 4
        t = np.clip((level - v[k]) / np.where(v[m] != v[k], v[m] - v[k], 1.0), 0.0, 1.0)
        px = x0 + hx * (corner[k][0] + t * (corner[m][0] - corner[k][0]))
        py = y0 + hy * (corner[k][1] + t * (corner[m][1] - corner[k][1]))
        points.append((px, py))
        crossed.append(inside[k] != inside[m])

    def seg(e1, e2, mask):
        d = np.hypot(points[e1][0] - points[e2][0], points[e1][1] - points[e2][1])
        return float(d[mask].sum())

    n = sum(cr.astype(int) for cr in crossed)
    two = n == 2
    total = 0.0
    for e1 in range(4):
        for e2 in range(e1 + 1, 4):
            total += seg(e1, e2, two & crossed[e1] & crossed[e2])
    saddle = n == 4
    centre_in = 0.25 * sum(v) >= level
    same = saddle & (centre_in == inside[0])  # corner 00's side connects through the centre
    total += seg(0, 1, same) + seg(2, 3, same)  # cut off corners 10 and 01
    total += seg(3, 0, saddle & ~same) + seg(1, 2, saddle & ~same)  # cut off corners 00, 11
    return total


def circularity(x_region: np.ndarray, l0: float) -> float:
    """Hysing et al. (2009): pi d_a / P_b, d_a = the diameter of the circle of the region's area
    (particles x l0^2), P_b the perimeter of the region's 0.5 colour contour (2D)."""
    if len(x_region) == 0:
        return float("nan")
    perimeter = contour_length(*colour_field(x_region[:, :2], l0))
    return float(2.0 * np.sqrt(np.pi * len(x_region) * l0 * l0) / perimeter)


def phase_probe(p, x: np.ndarray, v: np.ndarray, phase: np.ndarray, scene_phases, model):
    """Value of a phase-region probe (sensors.PHASE_PROBES) from host copies of the fluid's
    positions, velocities and phase ids."""
    sel = (np.ones(len(x), bool) if p.phase is None
           else phase == [q.name for q in scene_phases].index(p.phase))
    if not sel.any():
        return float("nan")
    up = model.dim - 1
    if isinstance(p, PhaseCentroid):
        return float(x[sel, up].mean())
    if isinstance(p, RiseVelocity):
        return float(v[sel, up].mean())
    if isinstance(p, Circularity):
        return circularity(x[sel], model.l0)
    return float(np.sqrt((v[sel] ** 2).sum(axis=1).max()))  # MaxSpeed


def particle_mass(density: float, l0: float, dim: int) -> float:
    """Mass of one particle, rho l0^d (kg in 3D; kg/m in 2D, per unit thickness)."""
    return density * l0 ** dim


def _energy_unit(dim: int) -> str:
    return "J" if dim == 3 else "J/m"


# name -> (unit, description) of the series every run has; "energy" units depend on dim
RUN_SERIES = {
    "total_energy": ("energy", "kinetic + potential energy of the liquid (potential from the "
                               "tank floor; per unit thickness in 2D)"),
    "kinetic_energy": ("energy", "kinetic energy of the liquid (per unit thickness in 2D)"),
    "max_speed": ("m/s", "largest liquid particle speed"),
    "courant": ("1", "Courant number dt |u|max / l0"),
    "dt": ("s", "time step"),
    "ppe_iterations": ("1", "PPE CG iterations"),
    "ppe_residual": ("1", "PPE relative residual ||b - A p|| / ||b||"),
    "free_surface_count": ("1", "fluid particles flagged free surface (walls not counted)"),
}
NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


class ProbeSet:
    """The probes of a run: run series, the scene's device probes and its host probes."""

    def __init__(self, scene, model):
        self.model = model
        probes = list(getattr(scene, "probes", []) or [])
        self.sensors = [p for p in probes if isinstance(p, PressureSensor)]
        self.gauges = [p for p in probes if isinstance(p, WaterGauge)]
        self.host = [p for p in probes if isinstance(p, (SurgeFront, ColumnHeight))]
        self.regions = [p for p in probes if isinstance(p, PHASE_PROBES)]  # host, per phase
        self._phases = list(getattr(scene, "phases", []))
        self.device = self.sensors + self.gauges  # report order
        self.sensor_radii = [float(p.radius) if p.radius is not None else 2.0 * model.l0
                             for p in self.sensors]
        # series a stage adds from its own device state (the breaking point, stages.py):
        # (name, unit, description, fn(sim, info) -> float)
        self.derived = []
        self._cache = (None, None)

    @property
    def device_names(self) -> list[str]:
        return [p.name for p in self.device]

    @property
    def specs(self) -> list[tuple[str, str, str]]:
        """(name, unit, description) of every series, in order."""
        unit_e = _energy_unit(self.model.dim)
        out = [(k, unit_e if u == "energy" else u, d) for k, (u, d) in RUN_SERIES.items()]
        for p in self.sensors:
            out.append((p.name, "Pa", f"pressure sensor at {tuple(p.position)} m, kernel "
                                      f"average over {self.sensor_radii[self.sensors.index(p)]:g} m"))
        for p in self.gauges:
            what = (f"top of the liquid column connected to the bed at {p.x} m (gaps up to "
                    f"{p.spray_gap:g} l0)" if p.spray_gap else f"free-surface elevation at {p.x} m")
            out.append((p.name, "m", what))
        for p in self.host:
            what = ("surge front (connected liquid edge along x)" if isinstance(p, SurgeFront)
                    else "liquid height at the wall behind the column")
            out.append((p.name, "m", what))
        for p in self.regions:
            what = {PhaseCentroid: "centre of mass height", RiseVelocity: "mean vertical velocity",
                    Circularity: "circularity pi d_a / P_b", MaxSpeed: "largest speed"}[type(p)]
            out.append((p.name, p.unit, f"{what} of the {p.phase or 'fluid'} particles"))
        out += [(name, unit, what) for name, unit, what, _ in self.derived]
        return out

    def values(self, sim, info) -> dict:
        """``{name: value}`` of every series at the step ``info`` describes (cached)."""
        if self._cache[0] == info.step and self._cache[1] is not None:
            return self._cache[1]
        out = {"total_energy": info.energy, "kinetic_energy": info.kinetic_energy,
               "max_speed": info.max_speed, "courant": info.courant, "dt": info.dt,
               "ppe_iterations": float(info.ppe.iterations), "ppe_residual": info.ppe.residual,
               "free_surface_count": float(info.free_surface_count)}
        out.update(info.probes)
        m, nf = self.model, self.model.n_fluid
        if self.host or self.regions:  # one read-back of the fluid positions for both
            x_fluid = sim.state.positions.numpy()[:nf].astype(np.float64)
        if self.host:
            x = x_fluid[m.liquid]
            for p in self.host:
                if isinstance(p, SurgeFront):
                    out[p.name] = front_position(x[:, : m.dim], m.l0)
                else:
                    wall = m.tank_lower[0] if p.wall_x is None else float(p.wall_x)
                    out[p.name] = column_height(x, m.l0, wall, m.dim)
        if self.regions:
            x = x_fluid
            v = sim.state.velocities.numpy()[:nf].astype(np.float64)
            for p in self.regions:
                out[p.name] = phase_probe(p, x, v, self.model.phase[:nf], self._phases,
                                          self.model)
        for name, _, _, value in self.derived:
            out[name] = value(sim, info)
        self._cache = (info.step, out)
        return out
