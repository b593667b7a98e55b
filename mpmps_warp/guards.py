"""Guard rails: the checks after every step that stop a run going unphysical.

Each failure raises :class:`~mpmps_warp.errors.SimulationError` naming the step, the time, the
particles concerned and the likely cause. They read the step's report (kernels/diagnostics.py)
and, only on failure, host copies of the state to name the particles.
"""

from __future__ import annotations

import collections

import numpy as np

from .errors import SimulationError


def total_energy(model, positions: np.ndarray, velocities: np.ndarray) -> float:
    """Kinetic + potential energy of the fluid (J; J/m in 2D), as the diagnostics kernel sums it:
    sum m (|u|^2 / 2 - g . (x - x_ref)), x_ref the tank's lower corner."""
    nf = model.n_fluid
    x = np.asarray(positions, dtype=np.float64)[:nf]
    v = np.asarray(velocities, dtype=np.float64)[:nf]
    e = 0.5 * np.einsum("ij,ij->i", v, v) - (x - model.tank_lower) @ model.gravity
    return float(np.dot(model.fluid_mass, e))


class RunGuards:
    """The guards that look at more than one step: energy growth over the run's start and the
    share of containment corrections over a window of steps (numerics.energy_growth_limit,
    containment_limit, containment_window). ``worst_*`` keep the largest values seen, for the
    run summary."""

    def __init__(self, model, numerics, energy_start: float, velocity_scale: float):
        self.model, self.numerics = model, numerics
        self.energy_start = float(energy_start)
        floor = 0.5 * float(model.fluid_mass.sum()) * velocity_scale ** 2
        self.energy_scale = self.energy_start if self.energy_start > 0 else floor
        self.window = collections.deque(maxlen=int(numerics.containment_window))
        self.worst_energy_growth = 0.0  # max (E - E0) / E0 seen
        self.worst_containment_share = 0.0  # max corrections / particle-steps over a window

    def check(self, state, energy: float, contained: int) -> None:
        num, nf = self.numerics, self.model.n_fluid
        growth = (energy - self.energy_start) / self.energy_scale
        self.worst_energy_growth = max(self.worst_energy_growth, growth)
        self.window.append(int(contained))
        share = sum(self.window) / (nf * self.window.maxlen) if nf else 0.0
        if len(self.window) == self.window.maxlen:
            self.worst_containment_share = max(self.worst_containment_share, share)
        if num.energy_growth_limit is not None and growth > num.energy_growth_limit:
            raise SimulationError(
                f"total energy grew to {1 + growth:.3g} x its start ({energy:.4g} against "
                f"{self.energy_start:.4g}; limit numerics.energy_growth_limit = "
                f"{num.energy_growth_limit:g})", state.step, state.time,
                hint="the scheme is injecting energy: reduce numerics.courant or numerics.dt, or "
                     "go back to the default radii and kernel")
        if (num.containment_limit is not None and len(self.window) == self.window.maxlen
                and share > num.containment_limit):
            raise SimulationError(
                f"walls do not hold the liquid: containment put back {sum(self.window)} "
                f"particle-steps in the last {self.window.maxlen} steps ({100 * share:.3g} % of "
                f"the fluid particle-steps; limit numerics.containment_limit = "
                f"{num.containment_limit:g})", state.step, state.time,
                hint="reduce numerics.courant or refine numerics.l0; the wall boundary is "
                     "failing")


def stability_hint(numerics, courant: float) -> str:
    if numerics.dt is not None:
        return (f"fixed dt = {numerics.dt:g} s (Courant {courant:.2g} at the end): reduce "
                "numerics.dt or unset it for Courant-limited steps")
    return (f"pressure blow-up at Courant {courant:.2g}: reduce numerics.courant "
            f"(now {numerics.courant}) or numerics.dt_max")


def _fastest(state, n_fluid: int) -> list:
    v = state.velocities.numpy()[:n_fluid]
    return np.argsort(-np.linalg.norm(v, axis=1))[:5].tolist()


def gas_kick_hint(model, slots, phases, numerics) -> str | None:
    """The hint for a runaway whose fastest particles (fluid slots) are all of gas phases, or
    None. Measured (docs/validation.md, the 2D air dam break): air trapped between the liquid and
    a wall at an impact is kicked to 30-60 m/s in one step and slows down again within some
    twenty steps; a blow-up keeps growing."""
    if not phases or not len(slots):
        return None
    ph = model.arrays.phase.numpy()[np.asarray(slots, dtype=np.int64)]
    if any(phases[k].kind != "gas" for k in ph):
        return None
    names = ", ".join(sorted({phases[k].name for k in ph}))
    return (f"the fastest particles are all gas ({names}): light particles kicked by the "
            "liquid's pressure, e.g. air trapped against a wall at an impact. Such a kick may "
            "decay within some twenty steps (raise numerics.max_speed to see) or grow: then "
            f"reduce numerics.courant (now {numerics.courant}) or numerics.dt_max")


def check_step(model, state, numerics, counts, speed: float, courant: float, info,
               max_speed: float, ids=None, phases=None) -> None:
    """Raise SimulationError if the step just taken went unphysical. ``ids``: maps fluid slots
    to particle ids (reorder.py), so that the message names the particles as outputs do;
    ``phases``: the scene's phase list, to say when the runaway particles are all gas.

    ``counts`` = [non-finite, escaped] fluid particles; ``info`` the PPE's SolveInfo."""
    nf = model.n_fluid

    def fail(cause, particles=None, hint=None, detail=None):
        if particles is not None and ids is not None:
            particles = [int(k) for k in ids(particles)]
        raise SimulationError(cause, state.step, state.time, particles, hint, detail)

    if counts[0] > 0:
        x = state.positions.numpy()[:nf]
        v = state.velocities.numpy()[:nf]
        bad = np.flatnonzero(~(np.isfinite(x).all(1) & np.isfinite(v).all(1)))
        fail(f"{counts[0]} particle(s) have non-finite position or velocity (NaN/inf)",
             bad.tolist(), stability_hint(numerics, courant))
    if not info.converged:
        fail(f"PPE did not converge: relative residual {info.residual:.3g} > tolerance "
             f"{numerics.ppe_tolerance:g} after {info.iterations} iterations",
             hint="raise numerics.ppe_max_iterations, or loosen numerics.ppe_tolerance; "
                  "persistent failure means particle disorder: reduce dt / courant")
    if counts[1] > 0:
        x = state.positions.numpy()[:nf]
        out = np.flatnonzero(((x < model.domain_lower) | (x > model.domain_upper)).any(1))
        where = ", ".join(f"({', '.join(f'{c:.3g}' for c in x[i][: model.dim])})"
                          for i in out[:3])
        box = " -> ".join("(" + ", ".join(f"{c:.4g}" for c in b[: model.dim]) + ")"
                          for b in (model.domain_lower, model.domain_upper))
        fail(f"{counts[1]} fluid particle(s) left the domain {box}", out.tolist(),
             "particles passed through a wall (time step too large, Courant "
             f"{courant:.2g}) or splashed out of the open tank (above its rim: raise "
             "Tank(headroom=...), the height spray may reach; elsewhere raise its walls)",
             detail=f"at {where}")
    if speed > max_speed:
        fastest = _fastest(state, nf)
        fail(f"runaway velocity |u|max = {speed:.3g} m/s > limit {max_speed:.3g} m/s "
             "(numerics.max_speed)", fastest,
             gas_kick_hint(model, fastest, phases, numerics) or stability_hint(numerics, courant))
    if courant > 1.0:
        fail(f"Courant number {courant:.3g} > 1 (dt = {state.dt:.3g} s, |u|max = {speed:.3g} "
             "m/s)", _fastest(state, nf),
             "reduce numerics.dt, or leave it unset for Courant-limited steps "
             f"(numerics.courant = {numerics.courant})")
