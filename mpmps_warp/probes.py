"""Derived quantities of a state: surge front, residual column height, energies, wall pressure.

All take host arrays (``State.numpy()`` or the simulation) and return SI values.

Surge front: a particle stands for a cell of width l0, so the liquid's edge is its centre plus
l0 / 2 (the initial column edge is then exactly the block face). ``front_position`` is the edge of
the liquid connected to the bulk: walking along x through the sorted particle positions, the first
gap wider than ``gap`` (default 2 l0) ends the bulk, so isolated splashes ahead do not count.
``front_position(..., connected=False)`` is the plain maximum.
"""

from __future__ import annotations

import numpy as np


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


def kinetic_energy(v_fluid: np.ndarray, mass: float) -> float:
    """Total kinetic energy (J) with equal particle masses ``mass`` (kg)."""
    v = np.asarray(v_fluid)
    return float(0.5 * mass * np.einsum("ij,ij->", v, v))


def particle_mass(density: float, l0: float, dim: int) -> float:
    """Mass of one particle, rho l0^d (kg in 3D; kg/m in 2D, per unit thickness)."""
    return density * l0 ** dim
