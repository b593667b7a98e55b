"""Time-varying arrays of a run.

Every array has one entry per particle (ordered ``[fluid | wall | dummy]``) unless noted:

=============== ============ ====== ==============================================
name            dtype        unit   meaning
=============== ============ ====== ==============================================
positions       vec3 (f32/64) m     particle centres (z = 0 in 2D)
velocities      vec3         m/s
pressure        scalar       Pa     first n_pressure entries (fluid + wall)
number_density  scalar       -      at the predicted positions x*, first n_pressure entries
free_surface    int32        -      1 where n* < beta n0 (Dirichlet p = 0), first n_pressure
phase           int32        -      index into the scene's phase table (constant)
=============== ============ ====== ==============================================

``time`` [s], ``step`` and ``dt`` [s] (the last step's size) travel with the arrays so a checkpoint
of a State is enough to continue a run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp


@dataclass
class State:
    positions: wp.array
    velocities: wp.array
    pressure: wp.array
    number_density: wp.array
    free_surface: wp.array
    phase: wp.array
    time: float = 0.0
    step: int = 0
    dt: float = 0.0

    def numpy(self) -> dict:
        """Host copies of all fields (positions and velocities as (N, 3) float64)."""
        return {
            "positions": self.positions.numpy().astype(np.float64),
            "velocities": self.velocities.numpy().astype(np.float64),
            "pressure": self.pressure.numpy().astype(np.float64),
            "number_density": self.number_density.numpy().astype(np.float64),
            "free_surface": self.free_surface.numpy(),
            "phase": self.phase.numpy(),
        }


def make_state(positions: np.ndarray, velocities: np.ndarray, phase: np.ndarray, n_pressure: int,
               vec, scalar, device) -> State:
    return State(
        positions=wp.array(positions, dtype=vec, device=device),
        velocities=wp.array(velocities, dtype=vec, device=device),
        pressure=wp.zeros(n_pressure, dtype=scalar, device=device),
        number_density=wp.zeros(n_pressure, dtype=scalar, device=device),
        free_surface=wp.zeros(n_pressure, dtype=wp.int32, device=device),
        phase=wp.array(phase, dtype=wp.int32, device=device),
    )
