"""Time-varying arrays of a run (the State) and the step's work buffers (the Scratch).

The State holds one device array per non-constant field of the field registry (fields.py:
positions, velocities, pressure, number_density, free_surface; each field's unit, meaning and
extent are there) plus ``time`` [s], ``step`` and ``dt`` [s] (the last step's size), so a
checkpoint of a State is enough to continue a run. Constant per-particle fields (phase, role)
live in the Model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import warp as wp

from .fields import INT, STATE_FIELDS, VEC, length
from .kernels.diagnostics import REPORT_SIZE


class State:
    """Device arrays named by the field registry, plus time, step and dt."""

    def __init__(self, model, positions: np.ndarray, velocities: np.ndarray):
        initial = {"positions": positions, "velocities": velocities}
        for spec in STATE_FIELDS:
            dtype = {VEC: model.vec, INT: wp.int32}.get(spec.kind, model.scalar)
            if spec.name in initial:
                arr = wp.array(initial[spec.name], dtype=dtype, device=model.device)
            else:
                arr = wp.zeros(length(spec, model), dtype=dtype, device=model.device)
            setattr(self, spec.name, arr)
        self.time = 0.0
        self.step = 0
        self.dt = 0.0

    def arrays(self) -> dict:
        """{field name: device array} in registry order."""
        return {spec.name: getattr(self, spec.name) for spec in STATE_FIELDS}

    def numpy(self) -> dict:
        """Host copies of every field (floating-point fields as float64, which holds a float32
        run's values exactly)."""
        out = {}
        for name, arr in self.arrays().items():
            host = arr.numpy()
            out[name] = host.astype(np.float64) if host.dtype.kind == "f" else host.copy()
        return out


@dataclass
class Scratch:
    """Work buffers of a step: predicted states, the step's dt, the report and backups."""

    x_pred: wp.array  # (N,) vec, x* after the explicit step; solid entries hold the walls
    v_pred: wp.array
    x_coll: wp.array | None  # after the collision model (None without collisions)
    v_coll: wp.array | None
    grid_points: wp.array | None  # float32 positions for the hash grid of a float64 run
    step: wp.array  # float64 [dt, 1/dt^2], filled by the time-step controller
    last_speed: wp.array  # float64 [|u|max] after the last step, read by the controller
    speed2: wp.array  # scalar [max |u|^2]
    counts: wp.array  # int [non-finite, escaped]
    free_surface_count: wp.array  # int [flagged fluid particles]
    contained: wp.array  # int [containment corrections, of them above an open tank's rim]
    energy: wp.array  # float64 [total, kinetic] energy of the fluid, J (J/m in 2D)
    report: wp.array  # float64, kernels/diagnostics.py layout
    no_iterations: wp.array  # int [0]: the report's CG fields when the host solved the PPE
    no_residual: wp.array  # scalar [0]
    backup_x: wp.array  # fluid positions, velocities and pressure at the start of the step
    backup_v: wp.array
    backup_p: wp.array

    @classmethod
    def allocate(cls, model, state: State, collision: bool, probes: int = 0) -> Scratch:
        """``probes``: device probe values that follow the report's fixed fields."""
        dev, s, nf = model.device, model.scalar, model.n_fluid
        return cls(
            x_pred=wp.clone(state.positions), v_pred=wp.clone(state.velocities),
            x_coll=wp.clone(state.positions) if collision else None,
            v_coll=wp.clone(state.velocities) if collision else None,
            grid_points=(None if s is wp.float32
                         else wp.zeros(model.n_total, dtype=wp.vec3, device=dev)),
            step=wp.zeros(2, dtype=wp.float64, device=dev),
            last_speed=wp.zeros(1, dtype=wp.float64, device=dev),
            speed2=wp.zeros(1, dtype=s, device=dev), counts=wp.zeros(3, dtype=int, device=dev),
            free_surface_count=wp.zeros(1, dtype=int, device=dev),
            contained=wp.zeros(2, dtype=int, device=dev),
            energy=wp.zeros(2, dtype=wp.float64, device=dev),
            report=wp.zeros(REPORT_SIZE + probes, dtype=wp.float64, device=dev),
            no_iterations=wp.zeros(1, dtype=int, device=dev),
            no_residual=wp.zeros(1, dtype=s, device=dev),
            backup_x=wp.empty(nf, dtype=model.vec, device=dev),
            backup_v=wp.empty(nf, dtype=model.vec, device=dev),
            backup_p=wp.empty(model.n_pressure, dtype=s, device=dev))

    def copy_solids_from(self, state: State) -> None:
        """The predicted-state buffers carry the solid particles' positions: refresh them."""
        for x, v in ((self.x_pred, self.v_pred), (self.x_coll, self.v_coll)):
            if x is not None:
                wp.copy(x, state.positions)
                wp.copy(v, state.velocities)
