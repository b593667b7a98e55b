"""Fluid regions painted onto the l0 lattice: FluidBlock boxes, FluidWaveBlock boxes with a
cosine top and FluidSphere discs/balls.

Regions are painted in the order of ``Scene.blocks``: the lattice points of a region replace
those of earlier regions that lie inside it (a bubble of gas in water, a droplet of water in air,
air above water). Lattice points sit at ``tank.lower + (i + 1/2) l0`` (geometry.py), so every
region's particles are on the walls' lattice; a block fills its box with the nearest whole number
of layers from its lower corner (as it always has), a sphere takes the lattice points within its
radius of its centre, a wave block the lattice points of its horizontal extent whose centres lie
above its floor and below its top z_top(x).

A phase all of whose particles are painted over is refused (ScenarioError): it cannot be meant.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ScenarioError
from .scene import FluidBlock, FluidSphere, FluidWaveBlock, Scene


def axis_points(lo: float, up: float, l0: float) -> np.ndarray:
    """Lattice coordinates lo + (i + 1/2) l0 of a whole number of layers from lo to up."""
    count = max(int(round((up - lo) / l0)), 1)
    return lo + (np.arange(count) + 0.5) * l0


def block_points(lower, upper, l0) -> np.ndarray:
    axes = [axis_points(lo, up, l0) for lo, up in zip(lower, upper)]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def wave_block_points(block: FluidWaveBlock, l0: float) -> np.ndarray:
    """Lattice points of ``block``'s horizontal extent (whole layers from its lower corner, as a
    FluidBlock) from its floor up to the crest whose centres lie below ``block.top(x)``."""
    crest = block.upper[-1] + abs(block.amplitude)
    pts = block_points(block.lower, tuple(block.upper[:-1]) + (crest,), l0)
    return pts[pts[:, -1] < block.top(pts[:, 0])]


def sphere_points(scene: Scene, sphere: FluidSphere) -> np.ndarray:
    """Tank-lattice points within the radius of the centre."""
    l0, lower = scene.numerics.l0, scene.tank.lower
    axes = []
    for a in range(scene.dim):
        first = math.floor((sphere.centre[a] - sphere.radius - lower[a]) / l0) - 1
        last = math.ceil((sphere.centre[a] + sphere.radius - lower[a]) / l0) + 1
        axes.append(lower[a] + (np.arange(first, last) + 0.5) * l0)
    grid = np.meshgrid(*axes, indexing="ij")
    pts = np.stack([g.ravel() for g in grid], axis=1)
    d = np.linalg.norm(pts - np.asarray(sphere.centre, dtype=np.float64), axis=1)
    return pts[d <= sphere.radius * (1.0 + 1e-12)]


def _contains(region, pts: np.ndarray, l0: float) -> np.ndarray:
    if isinstance(region, FluidSphere):
        d = np.linalg.norm(pts - np.asarray(region.centre, dtype=np.float64), axis=1)
        return d <= region.radius * (1.0 + 1e-12)
    lo = np.asarray(region.lower, dtype=np.float64)
    # the block's own points: from its lower corner, whole layers (as block_points fills it)
    count = np.maximum(np.round((np.asarray(region.upper) - lo) / l0), 1.0)
    up = lo + count * l0
    above, below = pts > lo - 1e-9 * l0, pts < up + 1e-9 * l0
    if isinstance(region, FluidWaveBlock):  # its top is the cosine, not the box's upper face
        return (np.all(above, axis=1) & np.all(below[:, :-1], axis=1)
                & (pts[:, -1] < region.top(pts[:, 0])))
    return np.all(above & below, axis=1)


def paint(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions (N, dim), velocities (N, dim), phase ids (N,)) of the fluid, painted in order."""
    l0 = scene.numerics.l0
    pts, vel, phase, owner = [], [], [], []
    for k, region in enumerate(scene.blocks):
        if isinstance(region, FluidWaveBlock):
            new = wave_block_points(region, l0)
        elif isinstance(region, FluidBlock):
            new = block_points(region.lower, region.upper, l0)
        else:
            new = sphere_points(scene, region)
        for i in range(len(pts)):
            keep = ~_contains(region, pts[i], l0)
            pts[i], vel[i], phase[i], owner[i] = (pts[i][keep], vel[i][keep], phase[i][keep],
                                                   owner[i][keep])
        v = np.zeros_like(new)
        if region.velocity is not None:
            v[:] = np.asarray(region.velocity, dtype=np.float64)
        pts.append(new)
        vel.append(v)
        phase.append(np.full(len(new), scene.phase_index(region.phase), dtype=np.int32))
        owner.append(np.full(len(new), k, dtype=np.int32))
    phase_all = np.concatenate(phase)
    for name in {r.phase for r in scene.blocks}:
        if not np.any(phase_all == scene.phase_index(name)):
            raise ScenarioError(f"phase {name!r} has no particles: every region of it is "
                                "painted over by later regions", field="blocks",
                                fix="reorder the regions (later ones replace earlier ones) or "
                                    "remove that phase's regions")
    return np.concatenate(pts), np.concatenate(vel), phase_all
