"""The semi-implicit MPS time step and the run loop (method.md section 4, paper Fig. 2).

    Simulation(scene, device)         builds particles, model constants, state and kernels
    sim.step() -> StepInfo            advances one step
    sim.run(t_end, observers)         steps to t_end, calling observers after every step

The stage list is built once from the scene's physics switches: a switched-off term has no stage,
so it is neither compiled nor launched. Every step ends with one small read-back of diagnostics
(max speed, non-finite and escaped counts, dt, free-surface count, PPE iterations and residual,
PPE row overflow) that drives the guard rails; a run that goes unphysical stops with a
:class:`~mpmps_warp.errors.SimulationError` naming the step, the time, the particles and the
likely cause.

Execution. A step is a fixed sequence of kernel launches on preallocated arrays (nothing is
allocated per step); the Courant time step is computed on the device (``controller`` kernel, the
same float64 arithmetic as :meth:`Simulation.choose_dt`) and read from a device array by the
kernels, so nothing in a step needs the host until the final read-back:

- on CUDA with the ``warp`` PPE solver and conditional graph nodes (CUDA >= 12.4), the whole step,
  the CG's device-side convergence loop included, is captured once in a CUDA graph and replayed
  (``graph=True``, the default there); the read-back is the only synchronisation per step;
- elsewhere (CPU, the ``scipy`` solver, ``graph=False``, or while stage timers are on) the same
  launches are issued one by one.

The PPE row capacity is checked lazily: an overflowing row is reported through the read-back and
the step is then redone from a copy of its start state with a larger capacity, bitwise as if the
capacity had been large enough from the start.

``Simulation(..., timers=True)`` (or ``sim.set_timers(True)``) synchronises the device around
each stage and accumulates milliseconds per stage in ``sim.timers``; off (the default), no stage
waits for the device.
"""

from __future__ import annotations

import contextlib
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from .errors import SimulationError
from .geometry import build_particles
from .kernels import mps as _mps
from .kernels.boundary import make_containment_kernel
from .kernels.mps import make_kernels
from .model import Model, build_model
from .scene import Scene
from .solvers.ppe import PressureSystem, SolveInfo, device_loop_supported, resolve_solver
from .solvers.ppe import solve_info_from_device
from .state import State, make_state

_NO_TIMER = contextlib.nullcontext()
MAX_GRID_DIM = 1024  # hash-grid cells per axis (positions wrap around beyond it)
MAX_GRID_CELLS = 1 << 24  # hash-grid cells in all (8 bytes each)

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
    contained: int = 0  # fluid particles the containment stage put back inside the tank
    retries: int = 0  # times the step was redone with a smaller dt (Courant overshoot)


@dataclass
class RunStats:
    steps: int = 0
    wall_time: float = 0.0
    ppe_iterations_total: int = 0
    ppe_iterations_max: int = 0
    max_courant: float = 0.0
    dt_min: float = math.inf
    dt_max: float = 0.0
    containment_corrections: int = 0  # particle-steps put back inside the tank
    courant_retries: int = 0  # steps redone with a smaller dt
    history: list = field(default_factory=list)


def _precision(name: str, device) -> type:
    """``auto`` is float64 on every device: on an H100 the float32 3D dam break with the default
    PPE tolerance 1e-6 (below float32's residual floor, ~1e-4 true residual) threw a jet out of
    the tank at t = 0.70 s, while float64 ran to t = 1 s (README, Performance)."""
    if name == "auto":
        return wp.float64
    return {"float32": wp.float32, "float64": wp.float64}[name]



class StageTimers:
    """Milliseconds per stage, each stage bracketed by ``wp.synchronize_device`` so that no stage
    is charged with work the device was still doing for the one before."""

    def __init__(self, device):
        self.device = wp.get_device(device)
        self.ms: dict[str, float] = {}
        self.steps = 0

    def reset(self) -> None:
        self.ms.clear()
        self.steps = 0

    def add(self, name: str, ms: float) -> None:
        self.ms[name] = self.ms.get(name, 0.0) + ms

    @contextlib.contextmanager
    def stage(self, name: str):
        wp.synchronize_device(self.device)
        t0 = _time.perf_counter()
        try:
            yield
        finally:
            wp.synchronize_device(self.device)
            self.add(name, (_time.perf_counter() - t0) * 1e3)

    def per_step(self) -> dict[str, float]:
        """Mean milliseconds per step of each stage."""
        n = max(self.steps, 1)
        return {k: v / n for k, v in self.ms.items()}


class Simulation:
    """One MPS run on one Warp device.

    Keyword options (all optional, none changes the physics):

    - ``timers``: accumulate milliseconds per stage in ``self.timers`` (synchronises the device
      around every stage; steps then run launch by launch, not as a graph).
    - ``graph``: capture the step in a CUDA graph (default: where possible, see the module doc).
    - ``grid_cell``: hash-grid cell edge as a multiple of the largest effective radius (default
      1). A smaller cell visits fewer candidate neighbours per query but more cells; it changes
      the order in which neighbours are summed, so results differ in the last bits.
    - ``ppe_layout``: the PPE matrix layout, ``"sell"`` (SELL-32, the CUDA default) or ``"bsr"``
      (padded-CSR ``warp.sparse`` matrix, the CPU default); same entries, same results.
    - ``spmv_tile``: lanes per matrix row of ``warp.sparse.bsr_mv`` in the ``bsr`` layout on
      CUDA (0: Warp's heuristic).
    """

    def __init__(self, scene: Scene, device: str | None = "cpu", *, timers: bool = False,
                 graph: bool | None = None, grid_cell: float = 1.0, spmv_tile: int = 0,
                 ppe_layout: str | None = None):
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
        self.grid_cell = float(grid_cell) * m.grid_cell
        self.grid = wp.HashGrid(*self._grid_dims(), device=dev)
        self.grid.reserve(m.n_total)

        rho = m.phase_density[self.particles.phase[: m.n_pressure]].copy()
        rho[m.n_fluid:] = m.reference_density  # wall rows use the liquid's density
        self._rho_ppe = wp.array(rho, dtype=self.scalar, device=dev)
        self._phase_density = wp.array(m.phase_density, dtype=self.scalar, device=dev)
        self._phase_viscosity = wp.array(m.phase_viscosity, dtype=self.scalar, device=dev)
        self._gravity = self.vec(*m.gravity)
        self._lower = self.vec(*m.domain_lower)
        self._upper = self.vec(*m.domain_upper)
        capacity = int(1.5 * (m.laplacian_lattice.neighbours + 1)) + 1
        self.ppe = PressureSystem(m.n_pressure, capacity, self.scalar, dev, spmv_tile=spmv_tile,
                                  layout=ppe_layout)
        self._speed2 = wp.zeros(1, dtype=self.scalar, device=dev)
        self._counts = wp.zeros(3, dtype=int, device=dev)
        # device-side step control and the packed read-back
        self._params = wp.zeros(2, dtype=wp.float64, device=dev)  # [dt, 1/dt^2]
        self._last_speed_dev = wp.zeros(1, dtype=wp.float64, device=dev)
        self._free_surface_count = wp.zeros(1, dtype=int, device=dev)
        self._report = wp.zeros(_mps.REPORT_SIZE, dtype=wp.float64, device=dev)
        self._contained = wp.zeros(1, dtype=int, device=dev)
        self._contain = (make_containment_kernel(self.scalar) if num.wall_containment else None)
        t = scene.tank
        inner = np.zeros((2, 3))
        inner[0, : m.dim], inner[1, : m.dim] = t.lower, t.upper
        self._tank_lower, self._tank_upper = self.vec(*inner[0]), self.vec(*inner[1])
        self._no_iterations = wp.zeros(1, dtype=int, device=dev)
        self._no_residual = wp.zeros(1, dtype=self.scalar, device=dev)
        # start-of-step copies, to redo a step whose PPE rows overflowed the capacity
        self._backup_x = wp.empty(m.n_fluid, dtype=self.vec, device=dev)
        self._backup_v = wp.empty(m.n_fluid, dtype=self.vec, device=dev)
        self._backup_p = wp.empty(m.n_pressure, dtype=self.scalar, device=dev)

        self.dt_max = num.dt_max if num.dt_max is not None else num.courant * m.l0 / scene.velocity_scale
        self.max_speed_limit = num.max_speed if num.max_speed is not None else 10.0 * scene.velocity_scale
        nu_max = float(m.phase_viscosity.max()) if scene.physics.viscosity else 0.0
        self.dt_viscous = num.viscous_number * m.l0 ** 2 / nu_max if nu_max > 0 else math.inf
        self.stages = self._stage_names()
        self.stats = RunStats()
        self._timers = StageTimers(dev) if timers else None
        if graph is None:
            graph = self.solver == "warp" and device_loop_supported(dev)
        elif graph and not (self.solver == "warp" and device_loop_supported(dev)):
            raise ValueError("graph=True needs a CUDA device with conditional graph nodes "
                             "(CUDA >= 12.4) and the 'warp' PPE solver")
        self.use_graph = bool(graph)
        self._graph = None
        self._graph_generation = None
        self._last_speed = float(np.abs(self.particles.velocities).max()) * math.sqrt(3)
        self._upload_last_speed()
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
        names.append("pressure gradient correction")
        if self.scene.numerics.wall_containment:
            names.append("tank containment")
        names.append("diagnostics")
        return names

    def _grid_dims(self):
        m = self.model
        ext = m.domain_upper - m.domain_lower
        dims = [max(1, min(MAX_GRID_DIM, int(math.ceil(e / self.grid_cell)))) for e in ext]
        if m.dim == 2:
            dims[2] = 1
        while dims[0] * dims[1] * dims[2] > MAX_GRID_CELLS:
            a = int(np.argmax(dims))
            dims[a] = max(1, dims[a] // 2)
        return dims

    def _build_grid(self, x: wp.array) -> None:
        if self._grid_points is None:
            points = x
        else:
            wp.launch(self.kernels.to_grid_points, dim=self.model.n_total, inputs=[x],
                      outputs=[self._grid_points], device=self.device)
            points = self._grid_points
        self.grid.build(points, self.grid_cell)

    def _update_number_density(self, x: wp.array) -> None:
        m = self.model
        self._build_grid(x)
        self._free_surface_count.zero_()
        wp.launch(self.kernels.number_density_cells, dim=m.n_total, device=self.device,
                  inputs=[self.grid.id, m.n_pressure, x, self.scalar(m.re_number_density),
                          self.scalar(m.beta * m.n0)],
                  outputs=[self.state.number_density, self.state.free_surface,
                           self._free_surface_count])

    def _upload_last_speed(self) -> None:
        wp.copy(self._last_speed_dev,
                wp.array([self._last_speed], dtype=wp.float64, device=self.device))

    # ------------------------------------------------------------------ stage timers
    @property
    def timers(self) -> StageTimers | None:
        """Per-stage milliseconds (``None`` unless timers are on)."""
        return self._timers

    def set_timers(self, on: bool) -> StageTimers | None:
        """Switch the stage timers on (a fresh :class:`StageTimers`) or off."""
        self._timers = StageTimers(self.device) if on else None
        return self._timers

    def _stage(self, name: str):
        return _NO_TIMER if self._timers is None else self._timers.stage(name)

    # ------------------------------------------------------------------ time step
    def choose_dt(self) -> float:
        """The next step's dt as the host sees it (the device's controller computes the same)."""
        num = self.scene.numerics
        if num.dt is not None:
            return float(num.dt)
        dt = min(self.dt_max, self.dt_viscous)
        if self._last_speed > 0:
            dt = min(dt, num.courant * self.model.l0 / self._last_speed)
        return dt

    def _enqueue_step(self) -> SolveInfo | None:
        """Launch every stage of one step (or record it, inside a graph capture). Returns the PPE
        result if the host already knows it, else None (it comes with the read-back)."""
        m, k, s, dev = self.model, self.kernels, self.scalar, self.device
        st = self.state
        num = self.scene.numerics
        nf, nt = m.n_fluid, m.n_total
        stage = self._stage
        grid = self.grid.id
        params = self._params

        # 0. dt on the device; copies of the start state (to redo an overflowing step)
        with stage("dt control + backup"):
            dt_fixed = float(num.dt) if num.dt is not None else 0.0
            wp.launch(k.controller, dim=1, device=dev,
                      inputs=[self._last_speed_dev, wp.float64(dt_fixed),
                              wp.float64(min(self.dt_max, self.dt_viscous)),
                              wp.float64(num.courant * m.l0)],
                      outputs=[params])
            wp.copy(self._backup_x, st.positions, count=nf)
            wp.copy(self._backup_v, st.velocities, count=nf)
            wp.copy(self._backup_p, st.pressure)

        # 1. explicit viscosity + gravity, prediction (Eq. 12, 13)
        if self.scene.physics.viscosity:
            with stage("neighbour grid"):
                self._build_grid(st.positions)
            with stage("explicit forces"):
                wp.launch(k.explicit_viscosity_gravity_cells, dim=nt, device=dev,
                          inputs=[grid, nf, st.positions, st.velocities, st.phase,
                                  self._phase_viscosity, s(m.re_laplacian),
                                  s(m.laplacian_coefficient), self._gravity, params],
                          outputs=[self._x_pred, self._v_pred])
        else:
            with stage("explicit forces"):
                wp.launch(k.explicit_gravity_params, dim=nf, device=dev,
                          inputs=[st.positions, st.velocities, self._gravity, params],
                          outputs=[self._x_pred, self._v_pred])
        x_star, v_star = self._x_pred, self._v_pred

        # 2. collision model (Koshizuka et al. 1998)
        if self._collision_on:
            with stage("neighbour grid"):
                self._build_grid(x_star)
            with stage("collision"):
                wp.launch(k.collision_cells, dim=nt, device=dev,
                          inputs=[grid, nf, x_star, v_star, st.phase, self._phase_density,
                                  s(num.collision_distance * m.l0), s(num.restitution), params],
                          outputs=[self._x_coll, self._v_coll])
            x_star, v_star = self._x_coll, self._v_coll

        # 3. number density at x*, free surface (Eq. 19)
        with stage("neighbour grid"):
            self._build_grid(x_star)
        with stage("number density"):
            self._free_surface_count.zero_()
            wp.launch(k.number_density_cells, dim=nt, device=dev,
                      inputs=[grid, m.n_pressure, x_star, s(m.re_number_density),
                              s(m.beta * m.n0)],
                      outputs=[st.number_density, st.free_surface, self._free_surface_count])

        # 4. PPE (Eq. 11): assemble, solve, optional clamp
        mixed = num.source_term == "mixed"
        with stage("PPE assembly"):
            self.ppe.assemble_into(k, grid, nt, x_star, v_star, st.number_density,
                                   st.free_surface, self._rho_ppe, params, n0=m.n0,
                                   lap_coef=m.laplacian_coefficient, re=m.re_laplacian,
                                   compressibility=num.compressibility,
                                   density_weight=num.source_relaxation if mixed else 1.0,
                                   divergence_weight=1.0 if mixed else 0.0, re_div=m.re_gradient,
                                   div_coef=m.gradient_coefficient)
        with stage("PPE solve"):
            if self.solver == "warp":
                info = self.ppe.enqueue_solve(st.pressure, num.ppe_tolerance,
                                              num.ppe_max_iterations)
            else:
                info = self.ppe.solve(st.pressure, self.solver, num.ppe_tolerance,
                                      num.ppe_max_iterations)

        # 5. pressure-gradient correction (Eq. 16, 17), written back into the state
        with stage("correction"):
            if num.clamp_negative_pressure:
                wp.launch(k.clamp_negative, dim=m.n_pressure, inputs=[st.pressure], device=dev)
            wp.launch(k.pressure_correction_cells, dim=nt, device=dev,
                      inputs=[grid, nf, x_star, v_star, st.pressure, st.phase,
                              self._phase_density, m.n_pressure, s(m.re_gradient),
                              s(m.gradient_coefficient), params],
                      outputs=[st.positions, st.velocities])
        self._contained.zero_()
        if self._contain is not None:
            with stage("containment"):
                wp.launch(self._contain, dim=nf, device=dev,
                          inputs=[st.positions, st.velocities, self._tank_lower,
                                  self._tank_upper, m.dim - 1, s(num.restitution)],
                          outputs=[self._contained])

        # 6. diagnostics, packed into one array for the read-back
        with stage("diagnostics + read-back"):
            self._speed2.zero_()
            self._counts.zero_()
            wp.launch(k.diagnostics, dim=nf, device=dev,
                      inputs=[st.positions, st.velocities, self._lower, self._upper],
                      outputs=[self._speed2, self._counts])
            if info is None:
                iters, rnorm2, atol2 = self.ppe.device_result
            else:
                iters, rnorm2, atol2 = self._no_iterations, self._no_residual, self._no_residual
            wp.launch(k.report, dim=1, device=dev,
                      inputs=[self._speed2, self._counts, params, self._free_surface_count,
                              self.ppe.overflow, iters, rnorm2, atol2, self._contained],
                      outputs=[self._last_speed_dev, self._report])
        return info

    def _launch_graph(self) -> None:
        if self._graph is None or self._graph_generation != self.ppe.generation:
            num = self.scene.numerics
            # the solver's buffers must exist before the capture (no allocation inside it)
            self.ppe.warp_solver(self.state.pressure, num.ppe_tolerance, num.ppe_max_iterations)
            with wp.ScopedCapture(device=self.device, force_module_load=False) as capture:
                info = self._enqueue_step()
            assert info is None, "the captured step must keep the PPE result on the device"
            self._graph, self._graph_generation = capture.graph, self.ppe.generation
        wp.capture_launch(self._graph)

    def _undo_step(self, longest: int) -> None:
        """Back to the start of the step, with room for PPE rows of ``longest`` entries."""
        st, nf = self.state, self.model.n_fluid
        wp.copy(st.positions, self._backup_x, count=nf)
        wp.copy(st.velocities, self._backup_v, count=nf)
        wp.copy(st.pressure, self._backup_p)
        self._upload_last_speed()
        if longest > self.ppe.row_capacity:
            self.ppe.grow(longest)

    def step(self) -> StepInfo:
        t0 = _time.perf_counter()
        m, st, num = self.model, self.state, self.scene.numerics
        retries = 0
        # With Courant-limited steps the speed after a step can exceed the speed the step was
        # sized with (impacts, collapse); a step that overshoots the limit twice over is redone
        # with the speed it reached.
        overshoot = min(1.0, 2.0 * num.courant)
        for _ in range(8):
            if self.use_graph and self._timers is None:
                self._launch_graph()
                info = None
            else:
                info = self._enqueue_step()
            with self._stage("diagnostics + read-back"):
                report = self._report.numpy()
            longest = int(report[_mps.REPORT_OVERFLOW])
            if longest > self.ppe.row_capacity:
                self._undo_step(longest)
                continue
            speed = math.sqrt(max(float(report[_mps.REPORT_SPEED2]), 0.0))
            dt_taken = float(report[_mps.REPORT_DT])
            redo = (num.dt is None and retries < 3 and math.isfinite(speed)
                    and dt_taken * speed / m.l0 > overshoot and speed > self._last_speed)
            if not redo:
                break
            retries += 1
            self._last_speed = speed
            self._undo_step(0)
        else:
            raise RuntimeError(f"PPE row capacity could not be grown to {longest}")
        if info is None:
            info = solve_info_from_device(report[_mps.REPORT_ITERATIONS],
                                          report[_mps.REPORT_RNORM2], report[_mps.REPORT_ATOL2],
                                          num.ppe_tolerance)
        counts = [int(report[_mps.REPORT_NONFINITE]), int(report[_mps.REPORT_ESCAPED])]
        dt = dt_taken
        st.time += dt
        st.step += 1
        st.dt = dt
        courant = dt * speed / m.l0
        self._last_speed = speed
        if self._timers is not None:
            self._timers.steps += 1
        self._check(counts, speed, courant, info)

        wall = _time.perf_counter() - t0
        surface = int(report[_mps.REPORT_FREE_SURFACE])
        contained = int(report[_mps.REPORT_CONTAINED])
        self._account(dt, courant, info, wall, contained, retries)
        return StepInfo(st.step, st.time, dt, courant, speed, info, surface, wall, contained,
                        retries)

    def _account(self, dt, courant, info, wall, contained, retries):
        r = self.stats
        r.steps += 1
        r.containment_corrections += contained
        r.courant_retries += retries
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
            # every observer gets to close its files, even if one before it fails
            failure = None
            for o in observers:
                finish = getattr(o, "on_finish", None)
                if finish is None:
                    continue
                try:
                    finish(self, error)
                except Exception as exc:  # noqa: BLE001 - re-raised below
                    failure = failure or exc
            if failure is not None and error is None:
                raise failure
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
        self._upload_last_speed()
        self._update_number_density(st.positions)

    # ------------------------------------------------------------------ views
    def fluid_positions(self) -> np.ndarray:
        return self.state.positions.numpy()[: self.model.n_fluid].astype(np.float64)
