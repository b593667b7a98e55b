"""Benchmark of the MPS step: throughput, milliseconds per stage, PPE iterations, memory.

    python tools/bench.py --device cuda:0 --particles 1000000           # 3D dam break, ~1e6 fluid
    python tools/bench.py --device cpu --dim 2 --particles 450          # the 2D dam break
    python tools/bench.py --device cuda:0 --particles 1e4 1e5 1e6 4e6 --sph --json results/x.json
    python tools/bench.py --plot docs/img --gpu-json results/bench_cuda_*.json --cpu-json ...
    python tools/bench.py --device cuda:0 --particles 1e5 1e6 --preconditioner jacobi multigrid \
        --precision float64 float32 --json out/bench_pre.json   # side by side

The scene is ``scenarios/dambreak.py`` with l0 chosen so that the water column holds about the
requested number of fluid particles (column, tank and their aspect unchanged: 0.15 x 0.15 x 0.3 m
column in a 0.6 x 0.15 x 0.7 m tank; l0 = 0.15 m / k for an integer k). Walls and dummy layers add
particles: the report gives fluid, pressure (fluid + wall) and total counts; "particle-steps/s"
counts fluid particles (as the CLI does), "total particle-steps/s" all particles.

Each size runs in its own process (clean peak-memory figures; one size that runs out of memory
does not take the others with it), in three passes on one simulation:

1. warm-up: ``--warmup`` steps (kernel compilation, graph capture, the PPE's warm start settles);
2. throughput: ``--steps`` steps in the normal mode (CUDA graph where available, no extra device
   synchronisation; each step's one read-back is part of the step), timed with the host clock;
3. stage timing: ``--timed-steps`` more steps with ``Simulation(timers=True)``: every stage is
   bracketed by ``wp.synchronize_device`` (launch by launch, no graph), and every
   ``--probe-every`` steps the surge-front probe (``probes.front_position`` on a host copy of the
   fluid positions) is timed as "probes/recording".

The PPE figures: iterations per step (passes 2 and 3), stored matrix entries, the bytes one CG
iteration must move at least (matrix values + column indices + row counts/offsets once, 19
vector reads/writes of n_rows scalars: SpMV 2, p.Ap 2, x/r update 6, Jacobi 3, r.r/r.z 3, p update
3; with the multigrid the 3 Jacobi passes are replaced by one V-cycle,
``CellMultigrid.bytes_per_cycle``), milliseconds per iteration (solve stage / (iterations + 1):
the set-up costs about one iteration) and the resulting bandwidth, as a fraction of the
device-to-device copy bandwidth measured in the same process (bytes read + written); the
multigrid's set-up (rebuilt every step, inside the "PPE solve" stage) is also timed alone
(``ppe_setup_ms``, median of 5). Peak memory: CUDA memory-pool high-water mark (all arrays,
grid, matrix, solver and graph allocations); CPU: growth of the process's peak resident set size.

Side by side: ``--preconditioner`` and ``--precision`` take several values; every (size,
preconditioner, precision) runs in its own process and the closing table lists them together.
"Time to 1 s" (``sim_1s_wall_s``) is extrapolated: ms per step of the throughput pass x
(1 s / mean dt of those steps). The dam break's dt shrinks as the surge speeds up (the 3D run to
t = 1 s at l0 = 0.01 m takes 1455 steps, against 1 s / dt of steps 11-30, about 1210), so the
extrapolation is a lower bound, good for comparing settings; ``python -m mpmps_warp`` gives the
real figure. Nothing is written unless ``--json`` names a file.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PROBES = "probes/recording"  # timer of the host-side probe, beside the engine's stage timers


def dambreak_scene(dim: int, particles: float, tol: float | None = None,
                   precision: str | None = None, solver: str | None = None,
                   preconditioner: str | None = None):
    """The dam break with l0 = 0.15 m / k, k chosen so the column holds ~``particles``."""
    from mpmps_warp.scenario import load_scene

    scene = load_scene(ROOT / "scenarios" / "dambreak.py", dim=dim)
    if dim == 3:  # column 0.15 x 0.15 x 0.3: 2 k^3 particles
        k = max(2, round((particles / 2.0) ** (1.0 / 3.0)))
    else:  # 0.15 x 0.3: 2 k^2 particles
        k = max(2, round(math.sqrt(particles / 2.0)))
    scene.numerics.l0 = 0.15 / k
    if tol is not None:
        scene.numerics.ppe_tolerance = tol
    if precision == "mixed":  # float64 vectors, the PPE matrix in float32 (issue 14)
        scene.numerics.precision = "float64"
        scene.numerics.ppe_matrix_precision = "float32"
    elif precision is not None:
        scene.numerics.precision = precision
    if solver is not None:
        scene.numerics.ppe_solver = solver
    if preconditioner is not None:
        scene.numerics.ppe_preconditioner = preconditioner
    return scene.validate()


# ---------------------------------------------------------------------------------------------
def copy_bandwidth(device, nbytes: int = 1 << 30, repeats: int = 20) -> float:
    """Device-to-device copy bandwidth in bytes/s (read + write), median of ``repeats``."""
    import numpy as np
    import warp as wp

    n = nbytes // 4
    a = wp.zeros(n, dtype=wp.float32, device=device)
    b = wp.zeros(n, dtype=wp.float32, device=device)
    wp.copy(b, a)
    times = []
    for _ in range(repeats):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        wp.copy(b, a)
        wp.synchronize_device(device)
        times.append(time.perf_counter() - t0)
    del a, b
    return 2.0 * n * 4 / float(np.median(times))


def cg_bytes_per_iteration(n_rows: int, nnz: int, scalar_bytes: int, offsets: bool = True,
                           value_bytes: int | None = None) -> int:
    """Fewest bytes one Jacobi-preconditioned CG iteration of Warp's CG moves (see module doc):
    the stored entries (value + column index; values of ``value_bytes``, default
    ``scalar_bytes``), the row counts (and the row offsets of warp.sparse's BSR product) once,
    and 19 vector reads/writes."""
    index = (8 if offsets else 4) * n_rows
    vb = scalar_bytes if value_bytes is None else value_bytes
    return nnz * (4 + vb) + index + 19 * n_rows * scalar_bytes


def device_memory(device) -> dict:
    import warp as wp

    d = wp.get_device(device)
    if d.is_cuda:
        out = {"total": int(d.total_memory), "free": int(d.free_memory)}
        if wp.is_mempool_enabled(d):
            out["pool_high"] = int(wp.get_mempool_used_mem_high(d))
            out["pool_current"] = int(wp.get_mempool_used_mem_current(d))
        return out
    return {"maxrss": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


def bench_one(args) -> dict:
    import numpy as np
    import warp as wp

    wp.config.quiet = True
    wp.config.log_level = wp.LOG_ERROR
    from mpmps_warp.probes import front_position
    from mpmps_warp.stepper import READ_BACK, Simulation

    device = wp.get_device(args.device)
    mem0 = device_memory(device)
    scene = dambreak_scene(args.dim, args.particles[0], args.tol, args.precision[0], args.solver,
                           args.preconditioner[0])
    t0 = time.perf_counter()
    graph = {"auto": None, "on": True, "off": False}[args.graph]
    sim = Simulation(scene, device, graph=graph, grid_cell=args.grid_cell,
                     spmv_tile=args.spmv_tile, ppe_layout=args.layout,
                     assembly_order=args.assembly_order, cpu_threads=args.cpu_threads)
    setup_s = time.perf_counter() - t0
    m = sim.model

    # 1. warm-up
    t0 = time.perf_counter()
    for _ in range(args.warmup):
        sim.step()
    warmup_s = time.perf_counter() - t0

    # 2. throughput, normal mode
    wp.synchronize_device(device)
    iters, dts = [], []
    t0 = time.perf_counter()
    for _ in range(args.steps):
        info = sim.step()
        iters.append(info.ppe.iterations)
        dts.append(info.dt)
    wp.synchronize_device(device)
    wall = time.perf_counter() - t0
    mem1 = device_memory(device)

    # 3. stage timing
    timers = sim.set_timers(True)
    iters_timed = []
    t0 = time.perf_counter()
    for i in range(args.timed_steps):
        info = sim.step()
        iters_timed.append(info.ppe.iterations)
        if args.probe_every and (i + 1) % args.probe_every == 0:
            with timers.stage(PROBES):
                front_position(sim.fluid_positions(), m.l0)
    timed_wall = time.perf_counter() - t0
    stages = timers.per_step()
    sim.set_timers(False)
    nnz = sim.ppe.stored_entries()
    setup_ms = timed(device, sim.ppe.setup_preconditioner, 5) * 1e3

    # PPE bandwidth
    sbytes = 4 if sim.scalar is wp.float32 else 8
    rows = sim.ppe.n_rows
    vbytes = 4 if sim.ppe.matrix_scalar is wp.float32 else 8
    bpi = cg_bytes_per_iteration(rows, nnz, sbytes, value_bytes=vbytes,
                                 offsets=sim.ppe.layout == "bsr" and not sim.ppe.mixed)
    mg = sim.ppe.multigrid
    if mg is not None:  # one V-cycle instead of the 3 Jacobi vector passes
        bpi += mg.bytes_per_cycle(nnz) - 3 * rows * sbytes
    mean_it_timed = float(np.mean(iters_timed)) if iters_timed else float("nan")
    solve_ms = stages.get("PPE solve", float("nan"))
    ms_per_it = solve_ms / (mean_it_timed + 1.0)
    ppe_gbs = bpi / (ms_per_it * 1e-3) / 1e9
    copy_bw = copy_bandwidth(device) if device.is_cuda and not args.no_copy_bw else None

    if device.is_cuda:
        peak = mem1.get("pool_high", mem0["free"] - mem1["free"])
    else:
        peak = mem1["maxrss"] - mem0["maxrss"]
    res = {
        "device": str(device), "device_name": device.name, "host": platform.node(),
        "cpu_threads": sim.launcher.threads,
        "cpu_count": os.cpu_count(), "warp": wp.config.version,
        "scene": scene.name, "dim": args.dim, "l0": m.l0,
        "particles_requested": args.particles[0],
        "fluid": m.n_fluid, "wall": m.n_wall, "dummy": m.n_dummy, "pressure_rows": m.n_pressure,
        "total": m.n_total,
        "precision": (sim.scalar.__name__ if not sim.ppe.mixed
                      else f"{sim.scalar.__name__}+{sim.ppe.matrix_scalar.__name__} matrix"),
        "solver": sim.solver, "graph": sim.use_graph,
        "preconditioner": sim.ppe.preconditioner, "ppe_setup_ms": setup_ms,
        "multigrid_levels": mg.sizes() if mg is not None else None,
        "multigrid_dropped_cells": mg.dropped() if mg is not None else None,
        "dt_mean": float(np.mean(dts)),
        "sim_1s_wall_s": wall / args.steps / float(np.mean(dts)),
        "grid_cell": args.grid_cell, "spmv_tile": args.spmv_tile, "ppe_layout": sim.ppe.layout,
        "assembly_order": sim.ppe.order,
        "ppe_tolerance": scene.numerics.ppe_tolerance,
        "setup_s": setup_s, "warmup_steps": args.warmup, "warmup_s": warmup_s,
        "steps": args.steps, "wall_s": wall, "ms_per_step": wall / args.steps * 1e3,
        "particle_steps_per_s": m.n_fluid * args.steps / wall,
        "total_particle_steps_per_s": m.n_total * args.steps / wall,
        "ppe_iterations_mean": float(np.mean(iters)), "ppe_iterations_max": int(np.max(iters)),
        "timed_steps": args.timed_steps, "timed_wall_s": timed_wall,
        "timed_ms_per_step": timed_wall / max(args.timed_steps, 1) * 1e3,
        "ppe_iterations_mean_timed": mean_it_timed,
        "stage_names": sim.stage_names,  # the engine's stage registry, in step order
        "stages_ms": {k: stages[k] for k in sim.stage_names + [READ_BACK, PROBES] if k in stages},
        "probe_every": args.probe_every,
        "ppe_nnz": nnz, "ppe_row_capacity": sim.ppe.row_capacity,
        "ppe_bytes_per_iteration": bpi, "ppe_ms_per_iteration": ms_per_it,
        "ppe_GBps": ppe_gbs,
        "copy_GBps": copy_bw / 1e9 if copy_bw else None,
        "ppe_bandwidth_fraction": (ppe_gbs * 1e9 / copy_bw) if copy_bw else None,
        "peak_memory_bytes": int(peak), "bytes_per_particle": peak / m.n_total,
        "bytes_per_fluid_particle": peak / m.n_fluid, "memory": mem1,
        "sim_time_s": sim.state.time, "dt_last": sim.state.dt,
    }
    if args.sph:
        res["sph"] = bench_sph(device, args.sph_particles or m.n_fluid, args.sph_frames)
    return res


def timed(device, fn, repeats: int) -> float:
    """Median seconds of ``fn()`` between device synchronisations."""
    import numpy as np
    import warp as wp

    times = []
    for _ in range(repeats):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        fn()
        wp.synchronize_device(device)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


# ---------------------------------------------------------------------------------------------
def bench_sph(device, particles: float, frames: int) -> dict:
    """Warp's own explicit SPH example (warp/examples/core/example_sph.py), scaled to about
    ``particles`` particles through its smoothing length (the example's own knob: n = 32000/h^3),
    timed per substep (grid build + density + acceleration + bounds + kick + drift)."""
    import warp as wp
    from warp.examples.core import example_sph as ex

    h = (32000.0 / float(particles)) ** (1.0 / 3.0)

    class Scaled(ex.Example):
        # the example sets smoothing_length = 0.8 in __init__; keep ours instead
        smoothing_length = property(lambda self: self._h, lambda self, value: None)

        def __init__(self, h):
            self._h = h
            super().__init__(stage_path=None)

    with wp.ScopedDevice(device):
        e = Scaled(h)
        with contextlib.redirect_stdout(io.StringIO()):
            e.step()  # compile, warm up
            wp.synchronize_device(device)
            t0 = time.perf_counter()
            for _ in range(frames):
                e.step()
            wp.synchronize_device(device)
            wall = time.perf_counter() - t0
    substeps = frames * e.sim_step_to_frame_ratio
    return {"example": "warp/examples/core/example_sph.py", "particles": e.n,
            "smoothing_length": h, "frames": frames, "substeps": substeps, "wall_s": wall,
            "ms_per_substep": wall / substeps * 1e3,
            "particle_steps_per_s": e.n * substeps / wall}


# ---------------------------------------------------------------------------------------------
def fmt_rate(x):
    return f"{x:.3g}" if x is not None else "-"


def print_one(r: dict) -> None:
    mib = 1 << 20
    print(f"device            {r['device']} ({r['device_name']}), {r['precision']}, PPE "
          f"{r['solver']} ({r['ppe_layout']}) + {r['preconditioner']}, graph {r['graph']}, "
          f"Warp {r['warp']}, CPU threads {r.get('cpu_threads', 1)}")
    print(f"scene             {r['scene']}, l0 = {r['l0']:.5g} m: {r['fluid']} fluid, "
          f"{r['pressure_rows']} PPE rows, {r['total']} total particles")
    print(f"steps             {r['steps']} after {r['warmup_steps']} warm-up, wall "
          f"{r['wall_s']:.3f} s, {r['ms_per_step']:.3f} ms/step")
    print(f"throughput        {r['particle_steps_per_s']:.4g} fluid particle-steps/s "
          f"({r['total_particle_steps_per_s']:.4g} counting all particles); 1 s simulated in "
          f"{r['sim_1s_wall_s']:.4g} s (extrapolated: ms/step / mean dt {r['dt_mean']:.3g} s)")
    print(f"PPE               {r['ppe_iterations_mean']:.1f} iterations/step (max "
          f"{r['ppe_iterations_max']}), tol {r['ppe_tolerance']:g}, {r['ppe_nnz']} entries, "
          f"{r['ppe_ms_per_iteration']:.4g} ms/iteration, {r['ppe_GBps']:.1f} GB/s"
          + (f" = {100 * r['ppe_bandwidth_fraction']:.0f} % of copy bandwidth "
             f"{r['copy_GBps']:.0f} GB/s" if r.get("copy_GBps") else ""))
    print(f"PPE set-up        {r['ppe_setup_ms']:.4g} ms/step, {r['ppe_bytes_per_iteration']:.4g} "
          "bytes/iteration" + (f", levels {r['multigrid_levels']} ("
                               f"{r['multigrid_dropped_cells']} cells over capacity)"
                               if r["multigrid_levels"] else ""))
    print(f"memory            peak {r['peak_memory_bytes'] / mib:.1f} MiB = "
          f"{r['bytes_per_particle']:.0f} B/particle ({r['bytes_per_fluid_particle']:.0f} B per "
          "fluid particle)")
    print(f"stage timing      {r['timed_steps']} steps with timers, "
          f"{r['timed_ms_per_step']:.3f} ms/step, {r['ppe_iterations_mean_timed']:.1f} PPE it/step")
    total = sum(r["stages_ms"].values())
    for k, v in r["stages_ms"].items():
        print(f"  {k:<24}{v:10.3f} ms  {100 * v / total:5.1f} %")
    if "sph" in r:
        s = r["sph"]
        print(f"Warp SPH example  {s['particles']} particles, {s['ms_per_substep']:.3f} ms/substep,"
              f" {s['particle_steps_per_s']:.4g} particle-steps/s")


def print_table(rows: list[dict]) -> None:
    head = ("device", "dim", "fluid", "total", "precond", "precision", "steps", "ms/step",
            "fluid p-steps/s", "PPE it", "ms/it", "PPE solve ms", "set-up ms", "MB/it",
            "PPE GB/s", "B/particle", "1 s sim [s]")
    print(" | ".join(head))
    for r in rows:
        if "error" in r:
            print(f"{r.get('device', '?')} | {r.get('dim', '?')} | {r.get('particles_requested')}"
                  f" | error: {r['error']}")
            continue
        frac = (f" ({100 * r['ppe_bandwidth_fraction']:.0f} %)"
                if r.get("ppe_bandwidth_fraction") else "")
        print(" | ".join([r["device_name"], str(r["dim"]), str(r["fluid"]), str(r["total"]),
                          r["preconditioner"], r["precision"],
                          str(r["steps"]), f"{r['ms_per_step']:.2f}",
                          f"{r['particle_steps_per_s']:.3g}", f"{r['ppe_iterations_mean']:.1f}",
                          f"{r['ppe_ms_per_iteration']:.3g}",
                          f"{r['stages_ms'].get('PPE solve', float('nan')):.3g}",
                          f"{r['ppe_setup_ms']:.3g}", f"{r['ppe_bytes_per_iteration'] / 1e6:.3g}",
                          f"{r['ppe_GBps']:.0f}{frac}", f"{r['bytes_per_particle']:.0f}",
                          f"{r['sim_1s_wall_s']:.4g}"]))
        if "sph" in r:
            s = r["sph"]
            print(f"  Warp SPH example: {s['particles']} particles, "
                  f"{s['ms_per_substep']:.3f} ms/substep, "
                  f"{s['particle_steps_per_s']:.3g} particle-steps/s")


def _series(paths, dim=None):
    rows = []
    for path in paths:
        for r in json.loads(Path(path).read_text())["results"]:
            if "error" not in r and (dim is None or r["dim"] == dim):
                rows.append(r)
    return sorted(rows, key=lambda r: r["fluid"])


def plot(out_dir: str, gpu: list, cpu: list, gpu_baseline: list | None = None) -> list[str]:
    """Throughput, memory and stage-time figures from benchmark JSON files."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    g3, g2, c3, c2 = _series(gpu, 3), _series(gpu, 2), _series(cpu, 3), _series(cpu, 2)
    base = _series(gpu_baseline, 3) if gpu_baseline else []
    gname = g3[0]["device_name"] if g3 else "GPU"
    written = []

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for rows, label, style in ((g3, f"3D, {gname}", "o-"), (g2, f"2D, {gname}", "s-"),
                               (base, f"3D, {gname}, padded-CSR PPE (first version)", "o:"),
                               (c3, "3D, CPU (2 cores)", "^-"), (c2, "2D, CPU (2 cores)", "v-")):
        if rows:
            ax.plot([r["fluid"] for r in rows], [r["particle_steps_per_s"] for r in rows], style,
                    label=label)
    sph = [r["sph"] for r in g3 if "sph" in r]
    if sph:
        ax.plot([s["particles"] for s in sph], [s["particle_steps_per_s"] for s in sph], "x--",
                label=f"Warp SPH example (explicit), {gname}")
    ax.axhline(3e7, color="grey", lw=0.8, ls="--")
    ax.text(1.2e3, 3.3e7, "target 3e7 at 1e6", color="grey", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("fluid particles")
    ax.set_ylabel("fluid particle-steps per second")
    ax.set_title("MPS dam break: throughput (PPE tol 1e-6)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "bench_throughput.png", dpi=120)
    written.append(str(out / "bench_throughput.png"))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for rows, label, style in ((g3, f"3D, {gname}: CUDA memory-pool peak", "o-"),
                               (g2, f"2D, {gname}: CUDA memory-pool peak", "s-"),
                               (c3, "3D, CPU: growth of peak RSS", "^-")):
        if rows:
            ax.plot([r["total"] for r in rows], [r["bytes_per_particle"] for r in rows], style,
                    label=label)
    ax.set_xscale("log")
    ax.set_xlabel("particles (fluid + wall + dummy)")
    ax.set_ylabel("peak memory per particle [bytes]")
    ax.set_title("Peak memory per particle (the PPE matrix dominates: ~1.5 kB per PPE row)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "bench_memory.png", dpi=120)
    written.append(str(out / "bench_memory.png"))
    plt.close(fig)

    if g3:
        fig, ax = plt.subplots(figsize=(8.5, 4.5))
        names = list(dict.fromkeys(k for r in g3 for k in r["stages_ms"]))  # results' order
        labels = [f"{r['fluid']:.0e}" for r in g3]
        bottom = [0.0] * len(g3)
        for k in names:
            share = [100 * r["stages_ms"].get(k, 0.0) / sum(r["stages_ms"].values()) for r in g3]
            ax.bar(labels, share, bottom=bottom, label=k)
            bottom = [b + v for b, v in zip(bottom, share)]
        ax.set_xlabel("fluid particles (3D)")
        ax.set_ylabel("share of the step [%]")
        ax.set_title(f"Where the time goes ({gname}, stage timers)")
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.tight_layout()
        fig.savefig(out / "bench_stages.png", dpi=120)
        written.append(str(out / "bench_stages.png"))
        plt.close(fig)
    return written


CHILD_OPTIONS = ("--particles", "--json", "--preconditioner", "--precision")


def run_child(args, argv: list, n: float, preconditioner, precision) -> dict:
    """One (size, preconditioner, precision) in its own process (module doc)."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    cmd = [sys.executable, __file__, "--child", "--json", out, "--particles", str(n)]
    cmd += ["--preconditioner", preconditioner] if preconditioner else []
    cmd += ["--precision", precision] if precision else []
    passthrough, skip = [], False
    for a in argv:
        if skip and not a.startswith("--"):
            continue
        skip = False
        if a in CHILD_OPTIONS:
            skip = True
        elif not a.startswith(tuple(o + "=" for o in CHILD_OPTIONS)):
            passthrough.append(a)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd + passthrough)
    try:
        res = json.loads(Path(out).read_text())
    except (OSError, ValueError):
        res = {"device": args.device, "dim": args.dim, "particles_requested": n,
               "error": f"benchmark process exited with status {proc.returncode}"}
    if os.path.exists(out):
        os.unlink(out)
    res["process_s"] = time.perf_counter() - t0
    return res


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--device", default="cpu")
    p.add_argument("--dim", type=int, choices=(2, 3), default=3)
    p.add_argument("--particles", type=float, nargs="+", default=[1e4],
                   help="fluid particles (approximate); several values run a series")
    p.add_argument("--steps", type=int, default=20, help="timed steps in the normal mode")
    p.add_argument("--warmup", type=int, default=10)
    p.add_argument("--timed-steps", type=int, default=None,
                   help="steps with stage timers (default: --steps)")
    p.add_argument("--probe-every", type=int, default=10)
    p.add_argument("--tol", type=float, default=None, help="PPE relative tolerance (default 1e-6)")
    p.add_argument("--precision", choices=("auto", "float32", "float64", "mixed"), nargs="+",
                   default=[None], help="one or several (side by side); mixed: float64 with the "
                   "PPE matrix in float32 (numerics.ppe_matrix_precision)")
    p.add_argument("--preconditioner", choices=("jacobi", "multigrid", "multigrid_additive"), nargs="+",
                   default=[None], help="PPE preconditioner(s), side by side (default: scene's)")
    p.add_argument("--solver", choices=("auto", "warp", "scipy"), default=None)
    p.add_argument("--graph", choices=("auto", "on", "off"), default="auto")
    p.add_argument("--grid-cell", type=float, default=1.0,
                   help="hash-grid cell / largest effective radius")
    p.add_argument("--spmv-tile", type=int, default=0)
    p.add_argument("--cpu-threads", type=int, default=None,
                   help="CPU threads of the neighbour kernels (default: all cores allowed; "
                        "results are the same for any count)")
    p.add_argument("--layout", choices=("bsr", "sell"), default=None,
                   help="PPE matrix layout (default: sell on CUDA, bsr on the CPU)")
    p.add_argument("--assembly-order", choices=("cells", "rows"), default=None,
                   help="thread order of the PPE assembly (default: rows for sell, cells for bsr)")
    p.add_argument("--sph", action="store_true", help="also run Warp's SPH example")
    p.add_argument("--sph-particles", type=float, default=None)
    p.add_argument("--sph-frames", type=int, default=2)
    p.add_argument("--no-copy-bw", action="store_true")
    p.add_argument("--json", default=None, help="write the results here")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--plot", metavar="DIR", default=None,
                   help="only draw docs figures into DIR from --gpu-json / --cpu-json files")
    p.add_argument("--gpu-json", nargs="*", default=[])
    p.add_argument("--cpu-json", nargs="*", default=[])
    p.add_argument("--baseline-json", nargs="*", default=[])
    args = p.parse_args(argv)
    if args.plot:
        for path in plot(args.plot, args.gpu_json, args.cpu_json, args.baseline_json):
            print(path)
        return 0
    if args.timed_steps is None:
        args.timed_steps = args.steps

    if args.child:
        try:
            res = bench_one(args)
        except Exception as exc:  # noqa: BLE001 - report, let the series go on
            res = {"device": args.device, "dim": args.dim, "particles_requested": args.particles[0],
                   "error": f"{type(exc).__name__}: {exc}"}
        Path(args.json).write_text(json.dumps(res, indent=1))
        return 0

    results = []
    for n in args.particles:
        for pre in args.preconditioner:
            for prec in args.precision:
                res = run_child(args, sys.argv[1:] if argv is None else list(argv), n, pre, prec)
                results.append(res)
                if "error" in res:
                    print(f"[{args.device} {args.dim}D {n:g}] {res['error']}", flush=True)
                else:
                    print_one(res)
                    print(flush=True)
    if len(results) > 1:
        print_table(results)
    if args.json:
        doc = {"command": "python tools/bench.py " + " ".join(sys.argv[1:] if argv is None
                                                              else argv),
               "date": time.strftime("%Y-%m-%d %H:%M:%S"), "results": results}
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(doc, indent=1))
    return 0 if all("error" not in r for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
