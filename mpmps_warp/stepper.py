"""The simulation: set-up from a scene, the semi-implicit MPS step and the run loop.

    Simulation(scene, device)         particles, model, state, scratch, PPE system and stages
    sim.step() -> StepInfo            advances one step (a loop over ``sim.stages``)
    sim.run(t_end, observers)         steps to t_end, calling observers after every step

The stages (stages.py) are built once from the scene; a switched-off term has no stage, so it is
neither generated, compiled nor launched. Every step ends with one small read-back of the step's
report (max speed, non-finite and escaped counts, dt, free-surface count, PPE iterations and
residual, PPE row overflow, containment corrections) that drives the guard rails (guards.py).

Execution. A step is a fixed sequence of launches on preallocated arrays (nothing is allocated
per step); the Courant time step is computed on the device (kernels/time_step.py, the same
float64 arithmetic as :meth:`Simulation.choose_dt`) and read from a device array by the kernels,
so nothing in a step needs the host until the read-back:

- on CUDA with the ``warp`` PPE solver and conditional graph nodes (CUDA >= 12.4), the whole step,
  the CG's device-side convergence loop included, is captured once in a CUDA graph and replayed
  (``graph=True``, the default there);
- elsewhere (CPU, the ``scipy`` solver, ``graph=False``, or while stage timers are on) the same
  launches are issued one by one.

With ``numerics.reorder_interval`` = N > 0 the fluid particles are sorted by cell before every
N-th step, outside the graph (reorder.py); outputs and checkpoints stay in particle-id order.

Two kinds of step are redone from a copy of their start state, bitwise as if they had been right
the first time: a step whose PPE rows overflowed the matrix's row capacity (with a larger
capacity), and a Courant-limited step whose speed overshot twice the Courant target (with the
speed it reached).
"""

from __future__ import annotations

import contextlib
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np
import warp as wp

from . import guards
from .cpu_threads import SplitLauncher
from .errors import StopRequested
from .geometry import build_particles
from .kernels import diagnostics as report_layout
from .kernels.common import to_grid_points_kernel
from .model import Model, build_model, hl_coefficient
from .probes import ProbeSet
from .reorder import ParticleOrder
from .scene import Scene, pressure_boundary
from .solvers.ppe import (AssemblyConstants, PressureSystem, SolveInfo, device_loop_supported,
                          resolve_solver, solve_info_from_device)
from .stages import StepContext, build_stages, has_collision
from .state import Scratch, State

MAX_GRID_DIM = 1024  # hash-grid cells per axis (positions wrap around beyond it)
MAX_GRID_CELLS = 1 << 24  # hash-grid cells in all (8 bytes each)
READ_BACK = "read-back"  # timer of the step's one host read
ORDER = "particle_order"  # stage dataset of a checkpoint: the fluid slots' particle ids


@dataclass
class StepInfo:
    step: int  # index of the step just completed (1-based)
    time: float  # s, simulated time after the step
    dt: float  # s
    courant: float  # dt |u|max / l0 after the step
    max_speed: float  # m/s
    ppe: SolveInfo
    free_surface_count: int  # fluid particles flagged free surface (walls not counted)
    wall_time: float  # s spent in this step
    contained: int = 0  # fluid particles the containment stage put back inside the tank
    retries: int = 0  # times the step was redone with a smaller dt (Courant overshoot)
    energy: float = 0.0  # J (J/m in 2D), total kinetic + potential energy of the fluid
    kinetic_energy: float = 0.0  # J (J/m in 2D)
    probes: dict = field(default_factory=dict)  # the scene's device probes: name -> value (SI)
    contained_over_rim: int = 0  # of ``contained``, those above an open tank's rim (no wall there)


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
    containment_over_rim: int = 0  # of them, above an open tank's rim (spray; no wall there)
    courant_retries: int = 0  # steps redone with a smaller dt

    def add(self, info: StepInfo) -> None:
        self.steps += 1
        self.containment_corrections += info.contained
        self.containment_over_rim += info.contained_over_rim
        self.courant_retries += info.retries
        self.wall_time += info.wall_time
        self.ppe_iterations_total += info.ppe.iterations
        self.ppe_iterations_max = max(self.ppe_iterations_max, info.ppe.iterations)
        self.max_courant = max(self.max_courant, info.courant)
        self.dt_min = min(self.dt_min, info.dt)
        self.dt_max = max(self.dt_max, info.dt)


def resolve_precision(name: str) -> str:
    """``auto`` is float64 on every device: on an H100 the float32 3D dam break with the default
    PPE tolerance 1e-6 (below float32's residual floor, ~1e-4 true residual) threw a jet out of
    the tank at t = 0.70 s, while float64 ran to t = 1 s (docs/performance.md)."""
    return "float64" if name == "auto" else name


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

    @contextlib.contextmanager
    def stage(self, name: str):
        wp.synchronize_device(self.device)
        t0 = _time.perf_counter()
        try:
            yield
        finally:
            wp.synchronize_device(self.device)
            self.ms[name] = self.ms.get(name, 0.0) + (_time.perf_counter() - t0) * 1e3

    def per_step(self) -> dict[str, float]:
        """Mean milliseconds per step of each stage."""
        n = max(self.steps, 1)
        return {k: v / n for k, v in self.ms.items()}


class NeighbourGrid:
    """A ``wp.HashGrid`` over the domain box, rebuilt from a positions array (float32 copies of
    a float64 run's positions go through ``points``)."""

    def __init__(self, model: Model, cell: float, points: wp.array | None):
        self.model, self.cell, self.points = model, float(cell), points
        self.grid = wp.HashGrid(*self.dims(), device=model.device)
        self.grid.reserve(model.n_total)
        self._to_points = to_grid_points_kernel(model.scalar) if points is not None else None

    def dims(self) -> list[int]:
        m = self.model
        ext = m.domain_upper - m.domain_lower
        dims = [max(1, min(MAX_GRID_DIM, int(math.ceil(e / self.cell)))) for e in ext]
        if m.dim == 2:
            dims[2] = 1
        while dims[0] * dims[1] * dims[2] > MAX_GRID_CELLS:
            a = int(np.argmax(dims))
            dims[a] = max(1, dims[a] // 2)
        return dims

    @property
    def id(self):
        return self.grid.id

    @property
    def kernels(self) -> tuple:
        return () if self._to_points is None else (self._to_points,)

    def build(self, x: wp.array) -> None:
        if self._to_points is not None:
            wp.launch(self._to_points, dim=self.model.n_total, inputs=[x], outputs=[self.points],
                      device=self.model.device)
            x = self.points
        self.grid.build(x, self.cell)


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
    - ``assembly_order``: the PPE assembly's threads, ``"cells"`` or ``"rows"`` (default: cells
      for bsr, rows for sell); same results.
    - ``spmv_tile``: lanes per matrix row of ``warp.sparse.bsr_mv`` in the ``bsr`` layout on
      CUDA (0: Warp's heuristic).
    - ``cpu_threads``: CPU threads for the neighbour kernels on the CPU device (default: the
      cores this process may run on, or $MPMPS_CPU_THREADS; cpu_threads.py). Results are the
      same bit for bit for any count.
    """

    def __init__(self, scene: Scene, device: str | None = "cpu", *, timers: bool = False,
                 graph: bool | None = None, grid_cell: float = 1.0, spmv_tile: int = 0,
                 ppe_layout: str | None = None, assembly_order: str | None = None,
                 cpu_threads: int | None = None):
        scene.validate()
        self.scene = scene
        self.device = wp.get_device(device)
        self.launcher = SplitLauncher(self.device, cpu_threads)
        num = scene.numerics
        self.solver = resolve_solver(num.ppe_solver, self.device)
        particles = build_particles(scene)
        self.model: Model = build_model(scene, particles, self.device,
                                        resolve_precision(num.precision))
        m = self.model
        self.state = State(m, particles.positions, particles.velocities)
        self.probes = ProbeSet(scene, m)
        collision = has_collision(scene)
        self.scratch = Scratch.allocate(m, self.state, collision, len(self.probes.device))
        self.grid = NeighbourGrid(m, float(grid_cell) * m.grid_cell, self.scratch.grid_points)
        mixed = num.source_term == "mixed"
        hl = num.laplacian == "hl"
        lap_coef = (hl_coefficient(m.dim, m.kernel, num.re_laplacian, m.l0) if hl
                    else m.laplacian_coefficient)
        constants = AssemblyConstants(
            re=m.re_laplacian, lap_coef=lap_coef, n0=m.n0,
            compressibility=num.compressibility,
            relaxation=num.source_relaxation if mixed else 1.0, re_div=m.re_gradient,
            div_coef=m.gradient_coefficient, re_nd=m.re_number_density,
            gravity=tuple(m.gravity))
        capacity = int(1.5 * (m.laplacian_lattice.neighbours + 1)) + 1
        unknowns = m.n_fluid if num.wall_boundary == "mirror" else m.n_pressure
        self.ppe = PressureSystem(unknowns, capacity, m.scalar, self.device,
                                  kernel_name=m.kernel, source=num.source_term,
                                  constants=constants, layout=ppe_layout, order=assembly_order,
                                  spmv_tile=spmv_tile,
                                  boundary=pressure_boundary(num.wall_boundary),
                                  preconditioner=num.ppe_preconditioner,
                                  domain=(m.domain_lower, m.domain_upper, m.dim),
                                  laplacian=num.laplacian, dim=m.dim,
                                  variable_density=m.variable_density, n_fluid=m.n_fluid,
                                  launcher=self.launcher,
                                  matrix_scalar=(wp.float32 if num.ppe_matrix_precision ==
                                                 "float32" else None),
                                  compressible=scene.compressible_phases)

        self.dt_max = (num.dt_max if num.dt_max is not None
                       else num.courant * m.l0 / scene.velocity_scale)
        self.max_speed_limit = (num.max_speed if num.max_speed is not None
                                else 10.0 * scene.velocity_scale)
        nu_max = float(m.phase_viscosity.max()) if scene.physics.viscosity else 0.0
        self.dt_viscous = num.viscous_number * m.l0 ** 2 / nu_max if nu_max > 0 else math.inf
        self.context = StepContext(scene, m, self.state, self.scratch, self.grid, self.ppe,
                                   self.solver, min(self.dt_max, self.dt_viscous), self.probes,
                                   launcher=self.launcher)
        self.stages = build_stages(self.context)
        self.order = self._particle_order()
        self.stats = RunStats()
        self._timers = StageTimers(self.device) if timers else None
        graph_ok = self.solver == "warp" and device_loop_supported(self.device)
        if graph and not graph_ok:
            raise ValueError("graph=True needs a CUDA device with conditional graph nodes "
                             "(CUDA >= 12.4) and the 'warp' PPE solver")
        self.use_graph = graph_ok if graph is None else bool(graph)
        self._graph = None
        self._graph_generation = None
        self._last_speed = float(np.abs(particles.velocities).max()) * math.sqrt(3)
        self._upload_last_speed()
        self.guards = guards.RunGuards(m, num, guards.total_energy(m, particles.positions,
                                                                   particles.velocities),
                                       scene.velocity_scale)
        self.last_info = self._state_info()  # the StepInfo of the latest step (step 0 here)
        self._update_number_density()  # n and flags at t = 0

    def _particle_order(self) -> ParticleOrder:
        """The fluid slots' particle ids and every array that follows the fluid particles."""
        m, st, sc, extra = self.model, self.state, self.scratch, self.context.extra
        arrays = [*st.arrays().values(), sc.x_pred, sc.v_pred, sc.x_coll, sc.v_coll,
                  m.arrays.phase, m.arrays.ppe_density, extra.get("rho")]
        keep = extra.get("keep", {})
        arrays += [keep[name] for name in sorted(extra.get("per_particle", ()))]
        return ParticleOrder(m, arrays, m.l0, m.domain_lower, m.domain_upper,
                             self.scene.numerics.reorder_interval)

    # ------------------------------------------------------------------ views
    @property
    def scalar(self):
        return self.model.scalar

    @property
    def stage_names(self) -> list[str]:
        return [s.name for s in self.stages]

    @property
    def kernels(self) -> list:
        """Every Warp kernel the step launches (stage kernels and the solver's product)."""
        out = []
        for s in self.stages:
            out += [k for k in s.kernels if k not in out]
        return out

    def fluid_positions(self) -> np.ndarray:
        """(n_fluid, 3) positions of the fluid particles (liquid and gas), m."""
        return self.state.positions.numpy()[: self.model.n_fluid].astype(np.float64)

    def liquid_positions(self) -> np.ndarray:
        """Positions of the liquid particles only, m."""
        return self.fluid_positions()[self.model.liquid]

    # ------------------------------------------------------------------ set-up helpers
    def _stage(self, name: str):
        return self._timers.stage(name) if self._timers is not None else contextlib.nullcontext()

    def _update_number_density(self) -> None:
        """n and the free-surface flags of the current positions (at t = 0 and on a restart),
        with the step's own two stages: outside a step the prediction buffers they read hold
        the positions (a clone at start, refreshed by ``restore``)."""
        for stage in self.stages:
            if stage.name in ("neighbour grid for the PPE", "number density + free surface"):
                stage.launch()

    def _state_info(self) -> StepInfo:
        """A StepInfo of the current state outside a step (t = 0, a restart): energies from
        host copies, the device probes evaluated by their stage, no dt and no PPE solve."""
        m, st = self.model, self.state
        x, v = st.positions.numpy(), st.velocities.numpy()
        vf = v[: m.n_fluid].astype(np.float64)
        kinetic = float(np.dot(m.fluid_mass, 0.5 * np.einsum("ij,ij->i", vf, vf)))
        for stage in self.stages:
            if stage.name == "probes":
                stage.launch()
        report = self.scratch.report.numpy()
        speed = float(np.sqrt(np.einsum("ij,ij->i", vf, vf).max())) if m.n_fluid else 0.0
        return StepInfo(st.step, st.time, 0.0, 0.0, speed, SolveInfo(0, 0.0, True),
                        int(st.free_surface.numpy().sum()), 0.0, 0, 0,
                        guards.total_energy(m, x, v), kinetic, self._probe_values(report))

    def _probe_values(self, report: np.ndarray) -> dict:
        base = report_layout.REPORT_SIZE
        return {name: float(report[base + k])
                for k, name in enumerate(self.probes.device_names)}

    def _upload_last_speed(self) -> None:
        wp.copy(self.scratch.last_speed,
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

    def _enqueue_step(self) -> None:
        """Launch every stage of one step (or record them, inside a graph capture)."""
        self.context.solve_info = None
        for stage in self.stages:
            with self._stage(stage.name):
                stage.launch()

    def _launch_graph(self) -> None:
        if self._graph is None or self._graph_generation != self.ppe.generation:
            num = self.scene.numerics
            # the solver's buffers must exist before the capture (no allocation inside it),
            # built for the unknowns the solve stage passes (mirror walls: the fluid only)
            self.ppe.warp_solver(self.context.extra["ppe_unknowns"], num.ppe_tolerance,
                                 num.ppe_max_iterations)
            with wp.ScopedCapture(device=self.device, force_module_load=False) as capture:
                self._enqueue_step()
            assert self.context.solve_info is None, "the captured step must keep the PPE " \
                                                    "result on the device"
            self._graph, self._graph_generation = capture.graph, self.ppe.generation
        wp.capture_launch(self._graph)

    def _undo_step(self, longest: int) -> None:
        """Back to the start of the step, with room for PPE rows of ``longest`` entries."""
        st, sc, nf = self.state, self.scratch, self.model.n_fluid
        wp.copy(st.positions, sc.backup_x, count=nf)
        wp.copy(st.velocities, sc.backup_v, count=nf)
        wp.copy(st.pressure, sc.backup_p)
        self._upload_last_speed()
        for undo in self.context.extra.get("undo", ()):  # stage state: the moving solids' clock
            undo()
        if longest > self.ppe.row_capacity:
            self.ppe.grow(longest)

    def _attempt(self) -> np.ndarray:
        """Run the step's stages once and return its report (the one read-back)."""
        if self.use_graph and self._timers is None:
            self._launch_graph()
        else:
            self._enqueue_step()
        with self._stage(READ_BACK):
            return self.scratch.report.numpy()

    def step(self) -> StepInfo:
        t0 = _time.perf_counter()
        m, st, num = self.model, self.state, self.scene.numerics
        retries = 0
        # With Courant-limited steps the speed after a step can exceed the speed the step was
        # sized with (impacts, collapse); a step that overshoots the limit twice over is redone
        # with the speed it reached.
        overshoot = min(1.0, 2.0 * num.courant)
        if self.order.due(st.step):
            with self._stage("reorder"):
                self.order.reorder(st.positions)
        for _ in range(8):
            report = self._attempt()
            longest = int(report[report_layout.REPORT_OVERFLOW])
            if longest > self.ppe.row_capacity:
                self._undo_step(longest)
                continue
            speed = math.sqrt(max(float(report[report_layout.REPORT_SPEED2]), 0.0))
            dt = float(report[report_layout.REPORT_DT])
            redo = (num.dt is None and retries < 3 and math.isfinite(speed)
                    and dt * speed / m.l0 > overshoot and speed > self._last_speed)
            if not redo:
                break
            retries += 1
            self._last_speed = speed
            self._undo_step(0)
        else:
            raise RuntimeError(f"PPE row capacity could not be grown to {longest}")
        info = self.context.solve_info
        if info is None:
            info = solve_info_from_device(report[report_layout.REPORT_ITERATIONS],
                                          report[report_layout.REPORT_RNORM2],
                                          report[report_layout.REPORT_ATOL2], num.ppe_tolerance)
        counts = [int(report[report_layout.REPORT_NONFINITE]),
                  int(report[report_layout.REPORT_ESCAPED])]
        st.time += dt
        st.step += 1
        st.dt = dt
        courant = dt * speed / m.l0
        self._last_speed = speed
        if self._timers is not None:
            self._timers.steps += 1
        guards.check_step(m, st, num, counts, speed, courant, info, self.max_speed_limit,
                          ids=self.order.ids_of, phases=self.scene.phases)
        result = StepInfo(st.step, st.time, dt, courant, speed, info,
                          int(report[report_layout.REPORT_FREE_SURFACE]),
                          _time.perf_counter() - t0,
                          int(report[report_layout.REPORT_CONTAINED]), retries,
                          float(report[report_layout.REPORT_ENERGY]),
                          float(report[report_layout.REPORT_KINETIC]),
                          self._probe_values(report),
                          int(report[report_layout.REPORT_OVER_RIM]))
        self.stats.add(result)
        self.last_info = result
        self.guards.check(st, result.energy, result.contained)
        return result

    # ------------------------------------------------------------------ run loop
    def run(self, t_end: float | None = None, observers=(), max_steps: int | None = None):
        """Advance to ``t_end`` (default: the scene's). Observers get ``on_step(sim, info)``
        after every step and ``on_finish(sim, error)`` at the end (also on an error). An
        observer may end the run early by raising :class:`~mpmps_warp.errors.StopRequested`
        (or a subclass): the error propagates after every observer has finished."""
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
        return {"last_speed": float(self._last_speed),
                "energy_start": float(self.guards.energy_start)}

    def stage_arrays(self) -> dict:
        """Host copies of the stages' own device state that the next steps depend on (virtual
        mass: u^n-1; the breaking tracker), by name; a checkpoint stores them under stage/."""
        per_particle = self.context.extra.get("per_particle", ())
        out = {name: self.order.to_ids(a.numpy()).copy() if name in per_particle
               else a.numpy().copy() for name, a in self.context.extra.get("keep", {}).items()}
        if not self.order.identity:  # the slot order the continuation needs (reorder.py)
            out[ORDER] = self.order.order_host.copy()
        return out

    def output_arrays(self) -> dict:
        """Host copies of every state field in particle-id order (reorder.py), as outputs and
        checkpoints hold them (floating-point fields as float64)."""
        return {k: self.order.to_ids(v) for k, v in self.state.numpy().items()}

    def restore(self, arrays: dict, time: float, step: int, dt: float, controller: dict,
                stage: dict | None = None) -> list[str]:
        """Continue from a checkpoint: ``arrays`` holds positions, velocities, pressure in
        particle-id order (as :meth:`output_arrays` gives them; ``State.numpy()`` is the slot
        order), ``stage`` the :meth:`stage_arrays` written with them (its ``particle_order``,
        when present, is the slot order the continuation takes);
        the result is bitwise the run that wrote it. Returns the names of stage state this scene
        keeps that ``stage`` lacks (a checkpoint of an older version): those restart from the
        state the "restore" hooks give (virtual mass: a = 0 in the first step)."""
        st = self.state
        stage = dict(stage or {})
        order = stage.pop(ORDER, None)  # slot order of the run that wrote it (None: id order)
        self.order.apply(np.arange(self.model.n_fluid) if order is None else order)
        for name in ("positions", "velocities", "pressure"):
            host = self.order.to_slots(np.asarray(arrays[name]))
            target = getattr(st, name)
            if host.shape[0] != target.shape[0]:
                raise ValueError(f"checkpoint {name} has {host.shape[0]} entries, this scene "
                                 f"needs {target.shape[0]}: the checkpoint belongs to another scene")
            wp.copy(target, wp.array(host, dtype=target.dtype, device=self.device))
        self.scratch.copy_solids_from(st)
        st.time, st.step, st.dt = float(time), int(step), float(dt)
        for resume in self.context.extra.get("restore", ()):  # the moving solids' clock
            resume(st)
        self._update_number_density()
        missing = []  # the kept stage state goes back last (the flags of a surface hysteresis)
        per_particle = self.context.extra.get("per_particle", ())
        for name, target in self.context.extra.get("keep", {}).items():
            host = stage.get(name)
            if host is None:
                missing.append(name)
                continue
            host = np.asarray(host)
            if name in per_particle:
                host = self.order.to_slots(host)
            if host.shape != tuple(target.numpy().shape):
                raise ValueError(f"checkpoint stage/{name} has shape {host.shape}, this scene "
                                 f"needs {tuple(target.numpy().shape)}: the checkpoint belongs "
                                 f"to another scene")
            wp.copy(target, wp.array(host, dtype=target.dtype, device=self.device))
        self._last_speed = float(controller["last_speed"])
        self._upload_last_speed()
        if "energy_start" in controller:  # checkpoints before the energy guard lack it
            self.guards = guards.RunGuards(self.model, self.scene.numerics,
                                           float(controller["energy_start"]),
                                           self.scene.velocity_scale)
        self.last_info = self._state_info()
        return missing


__all__ = ["RunStats", "Simulation", "StageTimers", "StepInfo", "StopRequested"]
