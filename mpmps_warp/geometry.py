"""Particles from a scene: lattice fill of fluid blocks, wall and dummy layers (2D and 3D).

Particles are ordered ``[fluid | wall | dummy]`` so that every stage can tell a particle's role
from its index, and the pressure unknowns are exactly the first ``n_fluid + n_wall`` particles:

- fluid particles are integrated by the momentum equation;
- wall particles (the layer next to the fluid) take part in the pressure Poisson equation, their
  pressure is what a wall sensor reads (method.md section 6);
- dummy particles (the outer layers) only complete the number density of wall-adjacent particles.

Lattice points sit at ``lower + (i + 1/2) l0``, so the wall layer is one ``l0`` from the first
fluid layer. Positions are returned as (N, 3) float64 arrays; 2D scenes have z = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scene import Scene

FLUID, WALL, DUMMY = 0, 1, 2


@dataclass
class ParticleSet:
    positions: np.ndarray  # (N, 3) m
    velocities: np.ndarray  # (N, 3) m/s
    phase: np.ndarray  # (N,) int32 index into scene.phases
    n_fluid: int
    n_wall: int
    n_dummy: int
    wall_layers: int  # 1 wall layer + dummy layers


def dummy_layer_count(scene: Scene) -> int:
    """Dummy layers needed so that no kernel support reaches past the wall's outer face."""
    n = scene.numerics
    r_max = max(n.re_number_density, n.re_gradient, n.re_laplacian)
    return max(int(math.floor(r_max + 1e-9)), 1)


def _axis_points(lo: float, up: float, l0: float) -> np.ndarray:
    count = max(int(round((up - lo) / l0)), 1)
    return lo + (np.arange(count) + 0.5) * l0


def _block_points(lower, upper, l0) -> np.ndarray:
    axes = [_axis_points(lo, up, l0) for lo, up in zip(lower, upper)]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def _wall_points(scene: Scene, layers: int):
    """Lattice points of the walls around an open-top box and their layer index (0 = wall)."""
    l0 = scene.numerics.l0
    t = scene.tank
    dim = scene.dim
    coords, layer_of = [], []
    for a in range(dim):
        inner = _axis_points(t.lower[a], t.upper[a], l0)
        below = t.lower[a] - (np.arange(layers) + 0.5) * l0
        c = [below[::-1], inner]
        lay = [np.arange(layers)[::-1], np.full(inner.size, -1)]
        if a < dim - 1:  # the top (last axis) is open
            above = t.upper[a] + (np.arange(layers) + 0.5) * l0
            c.append(above)
            lay.append(np.arange(layers))
        coords.append(np.concatenate(c))
        layer_of.append(np.concatenate(lay))
    grid = np.meshgrid(*coords, indexing="ij")
    lgrid = np.meshgrid(*layer_of, indexing="ij")
    pts = np.stack([g.ravel() for g in grid], axis=1)
    layer = np.max(np.stack([g.ravel() for g in lgrid], axis=1), axis=1)
    keep = layer >= 0
    return pts[keep], layer[keep]


def build_particles(scene: Scene) -> ParticleSet:
    l0 = scene.numerics.l0
    dim = scene.dim
    fluid, fluid_v, fluid_phase = [], [], []
    for b in scene.blocks:
        pts = _block_points(b.lower, b.upper, l0)
        fluid.append(pts)
        vel = np.zeros_like(pts)
        if b.velocity is not None:
            vel[:] = np.asarray(b.velocity, dtype=np.float64)
        fluid_v.append(vel)
        fluid_phase.append(np.full(len(pts), scene.phase_index(b.phase), dtype=np.int32))
    fluid = np.concatenate(fluid)
    fluid_v = np.concatenate(fluid_v)
    fluid_phase = np.concatenate(fluid_phase)

    layers = 1 + dummy_layer_count(scene)
    walls, layer = _wall_points(scene, layers)
    wall_phase = scene.phase_index(scene.tank.phase)
    wall_pts, dummy_pts = walls[layer == 0], walls[layer > 0]

    pos = np.concatenate([fluid, wall_pts, dummy_pts])
    vel = np.concatenate([fluid_v, np.zeros((len(wall_pts) + len(dummy_pts), dim))])
    if dim == 2:
        pos = np.concatenate([pos, np.zeros((len(pos), 1))], axis=1)
        vel = np.concatenate([vel, np.zeros((len(vel), 1))], axis=1)
    phase = np.concatenate([fluid_phase, np.full(len(wall_pts) + len(dummy_pts), wall_phase,
                                                 dtype=np.int32)])
    return ParticleSet(pos, vel, phase, len(fluid), len(wall_pts), len(dummy_pts), layers)


def lattice_offsets(dim: int, radius: float) -> np.ndarray:
    """Offsets (in units of l0) of the ideal square/cubic lattice within ``radius`` of the origin,
    excluding the origin itself: the neighbourhood of a fully surrounded particle."""
    m = int(math.ceil(radius))
    rng = np.arange(-m, m + 1)
    grid = np.meshgrid(*([rng] * dim), indexing="ij")
    k = np.stack([g.ravel() for g in grid], axis=1).astype(np.float64)
    r = np.linalg.norm(k, axis=1)
    return k[(r > 0) & (r < radius)]
