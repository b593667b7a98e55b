"""Command line: ``python -m mpmps_warp SCENARIO.py [options]``.

Parses arguments, loads the scenario, runs it with a progress line and prints a summary. Nothing
physical happens here. The output options and the end-of-run report live in cli_outputs.py, the
signal handling in cli_signals.py. Exit status: 0 done, 1 an output could not be written, 2 bad
input (or an output held by another run), 3 the simulation went unstable, 130 Ctrl-C, 143 SIGTERM.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from . import __version__
from . import io as outputs
from .cli_outputs import (add_arguments, end_lines, error_line, install_log_handler,
                          plan_from_args, remove_log_handler)
from .cli_signals import OUTPUTS, STEP, StopControl
from .errors import MPSError, ScenarioError
from .overrides import settings_help

EPILOG = """\
examples:
  python -m mpmps_warp scenarios/dambreak.py                       3D dam break to t = 1 s
  python -m mpmps_warp scenarios/dambreak.py --dim 2 --t-end 0.3   its 2D section
  python -m mpmps_warp scenarios/hydrostatic.py --set numerics.l0=0.005 --set numerics.courant=0.1
  python -m mpmps_warp scenarios/dambreak_wet.py --dim 2 --param ratio=0.45   scenario keyword

--set takes dotted keys of the Scene (t_end, numerics.<key>, physics.<key>, blocks.<i>.<key>,
tank.<key>, phases.<i>.<key>); values are Python literals. Settings, defaults and units:
{settings}

exit status: 0 finished, 1 an output could not be written mid-run (what was written stays valid),
2 bad input or an output held by another run, 3 simulation became unstable, 130 Ctrl-C,
143 SIGTERM (both stop after the step in progress, checkpoint it and close every output).
"""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m mpmps_warp",
        description="Run an MPS (Moving Particle Semi-implicit) scenario on NVIDIA Warp.",
        epilog=EPILOG.format(settings=settings_help()),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", help="path of a scenario file defining scene() -> Scene")
    p.add_argument("--device", default="cpu",
                   help="Warp device: cpu (default), cuda or cuda:N")
    p.add_argument("--cpu-threads", type=int, default=None, metavar="N",
                   help="CPU threads for the neighbour kernels on the cpu device (default: "
                        "every core this process may use, or $MPMPS_CPU_THREADS); results are "
                        "the same bit for bit for any N")
    p.add_argument("--t-end", type=float, default=None, metavar="T",
                   help="simulated end time in seconds (default: the scene's t_end)")
    p.add_argument("--dim", type=int, choices=(2, 3), default=None,
                   help="2D section or 3D variant, for scenarios whose scene() takes dim")
    p.add_argument("--param", dest="params", action="append", default=[], metavar="NAME=VALUE",
                   help="pass a keyword to the scenario's scene(), e.g. --param ratio=0.45 for "
                        "scenarios/dambreak_wet.py (repeatable)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene setting, e.g. --set numerics.l0=0.005 (repeatable)")
    p.add_argument("--max-steps", type=int, default=None, metavar="N",
                   help="stop after N steps (smoke tests)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.add_argument("--debug", action="store_true", help="show tracebacks and Warp's messages")
    p.add_argument("--version", action="version", version=f"mpmps_warp {__version__}")
    add_arguments(p)
    return p


class Progress:
    """Progress line on stderr: simulated time, steps/s, ETA (a line every 10 s without a TTY)."""

    def __init__(self, t_end: float, stream=sys.stderr):
        self.t_end = t_end
        self.stream = stream
        self.tty = stream.isatty()
        self.start = time.perf_counter()
        self.last = 0.0

    def on_step(self, sim, info) -> None:
        now = time.perf_counter()
        if now - self.last < (0.2 if self.tty else 10.0):
            return
        self.last = now
        elapsed = now - self.start
        frac = min(info.time / self.t_end, 1.0)
        rate = info.step / elapsed if elapsed > 0 else 0.0
        eta = elapsed * (1 - frac) / frac if frac > 0 else math.inf
        width = 24
        bar = "#" * int(frac * width) + "-" * (width - int(frac * width))
        line = (f"[{bar}] t = {info.time:.4f}/{self.t_end:g} s  step {info.step}  "
                f"{rate:.1f} steps/s  dt {info.dt:.2e} s  C {info.courant:.2f}  "
                f"PPE {info.ppe.iterations} it  ETA {eta:.0f} s")
        if self.tty:
            self.stream.write("\r" + line[:150].ljust(150))
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def on_finish(self, sim, error) -> None:
        if self.tty and self.last > 0:
            self.stream.write("\n")
            self.stream.flush()


def _containment_note(r) -> str:
    """What the containment count says: walls that let liquid through, spray over the rim, both."""
    over, walls = r.containment_over_rim, r.containment_corrections - r.containment_over_rim
    if not r.containment_corrections:
        return ""
    if not over:
        return " (walls alone did not hold the liquid: see docs/validation.md)"
    if not walls:
        return (f" (all {over} above the rim, where the tank has no wall: spray that would have"
                " overtopped; the walls held)")
    return (f" ({walls} below the rim: walls alone did not hold the liquid, see "
            f"docs/validation.md; {over} above the rim, spray that would have overtopped)")


def _limit(fraction) -> str:
    return "off" if fraction is None else f"{100 * fraction:g} %"


def summary(sim, wall: float) -> str:
    m, st, r, g, num = sim.model, sim.state, sim.stats, sim.guards, sim.scene.numerics
    psteps = m.n_fluid * r.steps / wall if wall > 0 else 0.0
    mean_it = r.ppe_iterations_total / r.steps if r.steps else 0.0
    lines = [
        f"scene            {sim.scene.name} ({m.dim}D)",
        f"device           {sim.device} ({sim.device.name}), {sim.model.precision}, "
        f"PPE solver {sim.solver}" + (f", {sim.launcher.threads} CPU threads"
                                      if sim.device.is_cpu else ""),
        f"particles        {m.n_fluid} fluid, {m.n_wall} wall, {m.n_dummy} dummy "
        f"(l0 = {m.l0:g} m)",
        (f"simulated        t = {st.time:.6g} s in {r.steps} steps "
         f"(dt {r.dt_min:.3g} .. {r.dt_max:.3g} s, max Courant {r.max_courant:.3f})"
         if r.steps else f"simulated        no step taken (t = {st.time:.6g} s already at t_end)"),
        f"wall time        {wall:.2f} s ({r.wall_time:.2f} s in steps)",
        f"throughput       {psteps:.4g} particle-steps/s (fluid particles x steps / wall time)",
        f"PPE iterations   {mean_it:.1f} mean, {r.ppe_iterations_max} max per step "
        f"(tolerance {sim.scene.numerics.ppe_tolerance:g})",
        f"guard rails      {r.courant_retries} step(s) redone for Courant overshoot; "
        f"{r.containment_corrections} particle-step(s) put back inside the tank"
        + _containment_note(r),
        f"                 energy at most {100 * g.worst_energy_growth:+.2f} % over its start "
        f"(limit {_limit(num.energy_growth_limit)}); containment at most "
        f"{100 * g.worst_containment_share:.3g} % of particle-steps over "
        f"{num.containment_window} steps (limit {_limit(num.containment_limit)})",
    ]
    breaking = sim.context.extra.get("breaking")  # Scene.breaking: the breaking point
    if breaking is not None:
        lines += breaking.summary_lines()
    return "\n".join(lines)


def _scene(args):
    from .scenario import load_scene

    scene = load_scene(args.scenario, dim=args.dim, overrides=args.overrides, params=args.params)
    if args.t_end is not None:
        if not (args.t_end > 0 and math.isfinite(args.t_end)):
            raise ScenarioError(f"--t-end must be a positive time in seconds, got {args.t_end}",
                                field="--t-end", fix="e.g. --t-end 1.0")
        scene.t_end = args.t_end
    if args.max_steps is not None and args.max_steps < 1:
        raise ScenarioError("--max-steps must be >= 1", field="--max-steps", fix="e.g. 10")
    if args.cpu_threads is not None and args.cpu_threads < 1:
        raise ScenarioError(f"{args.cpu_threads} is not a thread count",
                            field="--cpu-threads", fix="give N >= 1 (1: one thread)")
    if args.cpu_threads is None:
        from .cpu_threads import default_threads

        try:
            default_threads()  # $MPMPS_CPU_THREADS, if set, must be a count
        except ValueError as exc:
            raise ScenarioError(str(exc)) from exc
    return scene


def _device(wp, name: str):
    try:
        return wp.get_device(name)
    except Exception as exc:  # noqa: BLE001 - Warp raises plain RuntimeError/ValueError
        available = ", ".join(str(d) for d in wp.get_devices())
        raise ScenarioError(f"device {name!r} is not available ({exc})",
                            field="--device", fix=f"use one of: {available}") from exc


def _say(*lines) -> None:
    for line in lines:
        print(line, file=sys.stderr)


def _run(args, control: StopControl, locks) -> int:
    """Everything between parsing and the exit status; ``ctx`` keeps what the report needs."""
    ctx = {"sim": None, "run": None, "plan": None}
    try:
        import warp as wp

        wp.config.log_level = wp.LOG_INFO if args.debug else wp.LOG_ERROR
        if not args.debug:  # Rerun's own log lines: the CLI reports a write error in one line
            os.environ.setdefault("RUST_LOG", "off")
        scene = _scene(args)
        for warning in scene.lattice_warnings():
            _say(f"warning: {warning}")
        plan = ctx["plan"] = plan_from_args(args)
        outputs.check_plan(plan, scene)
        device = _device(wp, args.device)
        outputs.lock_outputs(plan, scene, locks)

        from .stepper import Simulation

        t0 = time.perf_counter()
        sim = ctx["sim"] = Simulation(scene, device, cpu_threads=args.cpu_threads)
        info = outputs.restore(sim, plan)
        if info is not None:
            _say(f"restarted from {plan.restart}: step {sim.state.step}, "
                 f"t = {sim.state.time:.6g} s")
        _say(*outputs.check_history(plan, sim))
        control.phase = OUTPUTS  # from here on a signal never interrupts a write
        run = ctx["run"] = outputs.open_outputs(plan, sim, locks)
        observers = [control.gate] + ([] if args.quiet else [Progress(scene.t_end)])
        observers += run.observers + [control.stopper]
        _say(f"mpmps_warp {__version__}: {scene.name}, {sim.model.n_fluid} fluid particles, "
             f"stages: {', '.join(sim.stage_names)}")
        if control.requested:  # a signal during the set-up: stop before the first step
            control.closing()
            stop = control.stop_error()
            run.finish(sim, stop)
            raise stop
        control.phase = STEP
        sim.run(scene.t_end, observers=observers, max_steps=args.max_steps)
        control.closing()
        print(summary(sim, time.perf_counter() - t0))
        return 0
    except KeyboardInterrupt as exc:
        control.closing()
        _say(*end_lines(ctx["sim"], ctx["run"], ctx["plan"] or plan_from_args(args), exc,
                        control))
        return control.exit_code
    except MPSError as exc:
        control.closing()
        if args.debug:
            raise
        if ctx["plan"] is not None:
            _say(*end_lines(ctx["sim"], ctx["run"], ctx["plan"], exc, control))
        _say(f"error: {error_line(exc)}")
        return exc.exit_code


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = install_log_handler()
    try:
        with StopControl() as control, outputs.OutputLocks() as locks:
            return _run(args, control, locks)
    finally:
        remove_log_handler(handler)
