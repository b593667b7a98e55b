"""The semi-implicit MPS time step and the run loop (method.md section 4, paper Fig. 2).

    Simulation(scene, device)         builds particles, model constants, state and kernels
    sim.step() -> StepInfo            advances one step
    sim.run(t_end, observers)         steps to t_end, calling observers after every step

The stage list is built once from the scene's physics switches: a switched-off term has no stage,
so it is neither compiled nor launched. Every step ends with one small read-back of diagnostics
(max speed, non-finite and escaped counts) that drives the Courant time-step control and the
guard rails; a run that goes unphysical stops with a :class:`~mpmps_warp.errors.SimulationError`
naming the step, the time, the particles and the likely cause.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from .errors import SimulationError
from .geometry import build_particles
from .kernels.mps import make_kernels
from .model import Model, build_model
from .scene import Scene
from .solvers.ppe import PressureSystem, SolveInfo, resolve_solver
from .state import State, make_state


@dataclass
class StepInfo:
    step: int  # index of the step just completed (1-based)
    time: float  # s, simulated time after the step
    dt: float  # s
    courant: float  # dt |u|max / l0 after the step
    max_speed: float  # m/s
    ppe: SolveInfo
    free_surface_count: int
    wall_time: float  # s spent in this step


@dataclass
class RunStats:
    steps: int = 0
    wall_time: float = 0.0
    ppe_iterations_total: int = 0
    ppe_iterations_max: int = 0
    max_courant: float = 0.0
    dt_min: float = math.inf
    dt_max: float = 0.0
    history: list = field(default_factory=list)


def _precision(name: str, device) -> type:
    if name == "auto":
        return wp.float32 if wp.get_device(device).is_cuda else wp.float64
    return {"float32": wp.float32, "float64": wp.float64}[name]


class Simulation:
    def __init__(self, scene: Scene, device: str | None = "cpu"):
        scene.validate()
        self.scene = scene
        self.device = wp.get_device(device)
        num = scene.numerics
        self.scalar = _precision(num.precision, self.device)
        self.kernels = make_kernels(num.kernel, self.scalar)
        self.vec = self.kernels.vec
        self.solver = resolve_solver(num.ppe_solver, self.device)

        self.particles = build_particles(scene)
        self.model: Model = build_model(scene, self.particles)
        m = self.model
        self.state: State = make_state(self.particles.positions, self.particles.velocities,
                                       self.particles.phase, m.n_pressure, self.vec, self.scalar,
                                       self.device)
        dev = self.device
        # predicted-state buffers; solid entries hold the (fixed) wall positions throughout
        self._x_pred = wp.clone(self.state.positions)
        self._v_pred = wp.clone(self.state.velocities)
        self._x_coll = wp.clone(self.state.positions) if self._collision_on else None
        self._v_coll = wp.clone(self.state.velocities) if self._collision_on else None
        self._grid_points = (None if self.scalar is wp.float32
                             else wp.zeros(m.n_total, dtype=wp.vec3, device=dev))
        self.grid = wp.HashGrid(*self._grid_dims(), device=dev)

        rho = m.phase_density[self.particles.phase[: m.n_pressure]].copy()
        rho[m.n_fluid:] = m.reference_density  # wall rows use the liquid's density
        self._rho_ppe = wp.array(rho, dtype=self.scalar, device=dev)
        self._phase_density = wp.array(m.phase_density, dtype=self.scalar, device=dev)
        self._phase_viscosity = wp.array(m.phase_viscosity, dtype=self.scalar, device=dev)
        self._gravity = self.vec(*m.gravity)
        self._lower = self.vec(*m.domain_lower)
        self._upper = self.vec(*m.domain_upper)
        capacity = int(1.5 * (m.laplacian_lattice.neighbours + 1)) + 1
        self.ppe = PressureSystem(m.n_pressure, capacity, self.scalar, dev)
        self._speed2 = wp.zeros(1, dtype=self.scalar, device=dev)
        self._counts = wp.zeros(3, dtype=int, device=dev)

        self.dt_max = num.dt_max if num.dt_max is not None else num.courant * m.l0 / scene.velocity_scale
        self.max_speed_limit = num.max_speed if num.max_speed is not None else 10.0 * scene.velocity_scale
        nu_max = float(m.phase_viscosity.max()) if scene.physics.viscosity else 0.0
        self.dt_viscous = num.viscous_number * m.l0 ** 2 / nu_max if nu_max > 0 else math.inf
        self.stages = self._stage_names()
        self.stats = RunStats()
        self._last_speed = float(np.abs(self.particles.velocities).max()) * math.sqrt(3)
        self._update_number_density(self.state.positions)  # n and flags at t = 0

    # ------------------------------------------------------------------ set-up helpers
    @property
    def _collision_on(self) -> bool:
        return self.scene.physics.collision and self.scene.numerics.collision_distance > 0

    def _stage_names(self) -> list[str]:
        names = ["explicit: viscosity + gravity" if self.scene.physics.viscosity else "explicit: gravity"]
        if self._collision_on:
            names.append("collision")
        names += ["number density + free surface", "PPE assembly", f"PPE solve ({self.solver})"]
        if self.scene.numerics.clamp_negative_pressure:
            names.append("clamp negative pressure")
        names += ["pressure gradient correction", "diagnostics"]
        return names

    def _grid_dims(self):
        m = self.model
        ext = m.domain_upper - m.domain_lower
        dims = [max(1, min(256, int(math.ceil(e / m.grid_cell)))) for e in ext]
        if m.dim == 2:
            dims[2] = 1
        return dims

    def _build_grid(self, x: wp.array) -> None:
        if self._grid_points is None:
            points = x
        else:
            wp.launch(self.kernels.to_grid_points, dim=self.model.n_total, inputs=[x],
                      outputs=[self._grid_points], device=self.device)
            points = self._grid_points
        self.grid.build(points, self.model.grid_cell)

    def _update_number_density(self, x: wp.array) -> None:
        m = self.model
        self._build_grid(x)
        wp.launch(self.kernels.number_density, dim=m.n_pressure, device=self.device,
                  inputs=[self.grid.id, x, self.scalar(m.re_number_density),
                          self.scalar(m.beta * m.n0)],
                  outputs=[self.state.number_density, self.state.free_surface])

    # ------------------------------------------------------------------ time step
    def choose_dt(self) -> float:
        num = self.scene.numerics
        if num.dt is not None:
            return float(num.dt)
        dt = min(self.dt_max, self.dt_viscous)
        if self._last_speed > 0:
            dt = min(dt, num.courant * self.model.l0 / self._last_speed)
        return dt

    def step(self) -> StepInfo:
        t0 = _time.perf_counter()
        m, k, s, dev = self.model, self.kernels, self.scalar, self.device
        st = self.state
        num = self.scene.numerics
        dt = self.choose_dt()
        nf = m.n_fluid

        # 1. explicit viscosity + gravity, prediction (Eq. 12, 13)
        if self.scene.physics.viscosity:
            self._build_grid(st.positions)
            wp.launch(k.explicit_viscosity_gravity, dim=nf, device=dev,
                      inputs=[self.grid.id, st.positions, st.velocities, st.phase,
                              self._phase_viscosity, s(m.re_laplacian), s(m.laplacian_coefficient),
                              self._gravity, s(dt)],
                      outputs=[self._x_pred, self._v_pred])
        else:
            wp.launch(k.explicit_gravity, dim=nf, device=dev,
                      inputs=[st.positions, st.velocities, self._gravity, s(dt)],
                      outputs=[self._x_pred, self._v_pred])
        x_star, v_star = self._x_pred, self._v_pred

        # 2. collision model (Koshizuka et al. 1998)
        if self._collision_on:
            self._build_grid(x_star)
            wp.launch(k.collision, dim=nf, device=dev,
                      inputs=[self.grid.id, x_star, v_star, st.phase, self._phase_density,
                              s(num.collision_distance * m.l0), s(num.restitution), s(dt)],
                      outputs=[self._x_coll, self._v_coll])
            x_star, v_star = self._x_coll, self._v_coll

        # 3. number density at x*, free surface (Eq. 19)
        self._update_number_density(x_star)

        # 4. PPE (Eq. 11): assemble, solve, optional clamp
        mixed = num.source_term == "mixed"
        self.ppe.assemble(k, self.grid.id, x_star, v_star, st.number_density, st.free_surface,
                          self._rho_ppe, n0=m.n0, lap_coef=m.laplacian_coefficient,
                          re=m.re_laplacian, dt=dt, compressibility=num.compressibility,
                          density_weight=num.source_relaxation if mixed else 1.0,
                          divergence_weight=1.0 if mixed else 0.0, re_div=m.re_gradient,
                          div_coef=m.gradient_coefficient)
        info = self.ppe.solve(st.pressure, self.solver, num.ppe_tolerance, num.ppe_max_iterations)
        if num.clamp_negative_pressure:
            wp.launch(k.clamp_negative, dim=m.n_pressure, inputs=[st.pressure], device=dev)

        # 5. pressure-gradient correction (Eq. 16, 17), written back into the state
        wp.launch(k.pressure_correction, dim=nf, device=dev,
                  inputs=[self.grid.id, x_star, v_star, st.pressure, st.phase, self._phase_density,
                          m.n_pressure, s(m.re_gradient), s(m.gradient_coefficient), s(dt)],
                  outputs=[st.positions, st.velocities])

        # 6. diagnostics and guard rails
        self._speed2.zero_()
        self._counts.zero_()
        wp.launch(k.diagnostics, dim=nf, device=dev,
                  inputs=[st.positions, st.velocities, self._lower, self._upper],
                  outputs=[self._speed2, self._counts])
        speed = math.sqrt(max(float(self._speed2.numpy()[0]), 0.0))
        counts = self._counts.numpy()
        st.time += dt
        st.step += 1
        st.dt = dt
        courant = dt * speed / m.l0
        self._last_speed = speed
        self._check(counts, speed, courant, info)

        wall = _time.perf_counter() - t0
        surface = int(np.count_nonzero(st.free_surface.numpy()))
        self._account(dt, courant, info, wall)
        return StepInfo(st.step, st.time, dt, courant, speed, info, surface, wall)

    def _account(self, dt, courant, info, wall):
        r = self.stats
        r.steps += 1
        r.wall_time += wall
        r.ppe_iterations_total += info.iterations
        r.ppe_iterations_max = max(r.ppe_iterations_max, info.iterations)
        r.max_courant = max(r.max_courant, courant)
        r.dt_min = min(r.dt_min, dt)
        r.dt_max = max(r.dt_max, dt)

    # ------------------------------------------------------------------ guard rails
    def _fail(self, cause, particles=None, hint=None, detail=None):
        raise SimulationError(cause, self.state.step, self.state.time, particles, hint, detail)

    def _check(self, counts, speed, courant, info: SolveInfo) -> None:
        m, num = self.model, self.scene.numerics
        nf = m.n_fluid
        if counts[0] > 0:
            x = self.state.positions.numpy()[:nf]
            v = self.state.velocities.numpy()[:nf]
            bad = np.flatnonzero(~(np.isfinite(x).all(1) & np.isfinite(v).all(1)))
            self._fail(f"{counts[0]} particle(s) have non-finite position or velocity (NaN/inf)",
                       bad.tolist(), self._stability_hint(courant))
        if not info.converged:
            self._fail(f"PPE did not converge: relative residual {info.residual:.3g} > tolerance "
                       f"{num.ppe_tolerance:g} after {info.iterations} iterations",
                       hint="raise numerics.ppe_max_iterations, or loosen numerics.ppe_tolerance; "
                            "persistent failure means particle disorder: reduce dt / courant")
        if counts[1] > 0:
            x = self.state.positions.numpy()[:nf]
            out = np.flatnonzero(((x < m.domain_lower) | (x > m.domain_upper)).any(1))
            where = ", ".join(f"({', '.join(f'{c:.3g}' for c in x[i][: m.dim])})" for i in out[:3])
            box = " -> ".join("(" + ", ".join(f"{c:.4g}" for c in b[: m.dim]) + ")"
                              for b in (m.domain_lower, m.domain_upper))
            self._fail(f"{counts[1]} fluid particle(s) left the domain {box}", out.tolist(),
                       "particles passed through a wall (time step too large, Courant "
                       f"{courant:.2g}) or splashed out of the open tank (raise its walls)",
                       detail=f"at {where}")
        if speed > self.max_speed_limit:
            v = self.state.velocities.numpy()[:nf]
            fast = np.argsort(-np.linalg.norm(v, axis=1))[:5]
            self._fail(f"runaway velocity |u|max = {speed:.3g} m/s > limit {self.max_speed_limit:.3g}"
                       " m/s (numerics.max_speed)", fast.tolist(), self._stability_hint(courant))
        if courant > 1.0:
            v = self.state.velocities.numpy()[:nf]
            fast = np.argsort(-np.linalg.norm(v, axis=1))[:5]
            self._fail(f"Courant number {courant:.3g} > 1 (dt = {self.state.dt:.3g} s, "
                       f"|u|max = {speed:.3g} m/s)", fast.tolist(),
                       "reduce numerics.dt, or leave it unset for Courant-limited steps "
                       f"(numerics.courant = {num.courant})")

    def _stability_hint(self, courant: float) -> str:
        num = self.scene.numerics
        if num.dt is not None:
            return (f"fixed dt = {num.dt:g} s (Courant {courant:.2g} at the end): reduce numerics.dt "
                    "or unset it for Courant-limited steps")
        return (f"pressure blow-up at Courant {courant:.2g}: reduce numerics.courant "
                f"(now {num.courant}) or numerics.dt_max")

    # ------------------------------------------------------------------ run loop
    def run(self, t_end: float | None = None, observers=(), max_steps: int | None = None):
        """Advance to ``t_end`` (default: the scene's). Observers get ``on_step(sim, info)``
        after every step and ``on_finish(sim, error)`` at the end (also on an error)."""
        t_end = self.scene.t_end if t_end is None else float(t_end)
        error = None
        try:
            while self.state.time < t_end - 1e-12:
                if max_steps is not None and self.stats.steps >= max_steps:
                    break
                info = self.step()
                for o in observers:
                    o.on_step(self, info)
        except BaseException as exc:  # noqa: BLE001 - observers must see every ending
            error = exc
            raise
        finally:
            for o in observers:
                finish = getattr(o, "on_finish", None)
                if finish is not None:
                    finish(self, error)
        return self.stats

    # ------------------------------------------------------------------ checkpoint support
    def controller_state(self) -> dict:
        """Host-side state beyond the arrays that decides the next steps (time-step control)."""
        return {"last_speed": float(self._last_speed)}

    def restore(self, arrays: dict, time: float, step: int, dt: float, controller: dict) -> None:
        """Continue from a checkpoint: ``arrays`` holds positions, velocities, pressure (as
        written by ``State.numpy()``); the result is bitwise the run that wrote it."""
        st, m = self.state, self.model
        for name in ("positions", "velocities", "pressure"):
            host = np.asarray(arrays[name])
            target = getattr(st, name)
            if host.shape[0] != target.shape[0]:
                raise ValueError(f"checkpoint {name} has {host.shape[0]} entries, this scene "
                                 f"needs {target.shape[0]}: the checkpoint belongs to another scene")
            wp.copy(target, wp.array(host, dtype=target.dtype, device=self.device))
        # the predicted-state buffers carry the solid particles' positions
        wp.copy(self._x_pred, st.positions)
        wp.copy(self._v_pred, st.velocities)
        if self._x_coll is not None:
            wp.copy(self._x_coll, st.positions)
            wp.copy(self._v_coll, st.velocities)
        st.time, st.step, st.dt = float(time), int(step), float(dt)
        self._last_speed = float(controller["last_speed"])
        self._update_number_density(st.positions)

    # ------------------------------------------------------------------ views
    def fluid_positions(self) -> np.ndarray:
        return self.state.positions.numpy()[: self.model.n_fluid].astype(np.float64)
