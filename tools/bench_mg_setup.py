"""Where the multigrid preconditioner's per-step set-up goes: milliseconds per part of
``CellMultigrid.setup`` (cell keys, radix sort, segment flags, scan, segments, Galerkin product,
per level; the coarsest Cholesky and inverse) on the 3D dam break's PPE matrix.

    python tools/bench_mg_setup.py --device cuda:0 --particles 1e6 --repeats 5 --json out/mg_setup.json

Each part is timed with a device synchronisation before and after (so the sum exceeds the
captured set-up's time by the launch gaps); the median over ``--repeats`` set-ups after a first
untimed one.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--device", default="cuda:0")
    p.add_argument("--particles", type=float, default=1e6)
    p.add_argument("--steps", type=int, default=3, help="steps before timing")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--preconditioner", default="multigrid_additive")
    p.add_argument("--json", default=None)
    args = p.parse_args(argv)

    import numpy as np
    import warp as wp
    import warp.utils as wpu

    wp.config.quiet = True
    from bench import dambreak_scene
    from mpmps_warp.solvers import multigrid as mgmod
    from mpmps_warp.stepper import Simulation

    scene = dambreak_scene(3, args.particles, preconditioner=args.preconditioner)
    sim = Simulation(scene, args.device)
    for _ in range(args.steps):
        sim.step()
    ppe, mg = sim.ppe, sim.ppe.multigrid
    device = wp.get_device(args.device)
    times = defaultdict(list)
    current = {}

    def timed(label, fn):
        def wrapper(*a, **k):
            wp.synchronize_device(device)
            t0 = time.perf_counter()
            out = fn(*a, **k)
            wp.synchronize_device(device)
            current[label] = current.get(label, 0.0) + time.perf_counter() - t0
            return out
        return wrapper

    names = {}
    for table in (mg._galerkin,):
        for k in table.values():
            names[k] = "galerkin"
    names[mg._keys] = "fine keys"
    names[mgmod.mk.coarse_keys] = "coarse keys"
    names[mgmod.mk.segment_flags] = "segment flags"
    names[mgmod.mk.segments] = "segments"
    for k, label in zip(mg._dense, ("coarsest cholesky", "coarsest inverse", "dense mv")):
        names[k] = label
    original_launch = wp.launch  # CellMultigrid launches through warp.launch

    def launch(kernel, *a, **k):
        label = names.get(kernel, getattr(kernel, "key", "other"))
        return timed(label, original_launch)(kernel, *a, **k)

    wp.launch = launch
    sort, scan = wpu.radix_sort_pairs, wpu.array_scan
    mgmod.wpu.radix_sort_pairs = timed("radix sort", sort)
    mgmod.wpu.array_scan = timed("scan", scan)
    try:
        for r in range(args.repeats + 1):
            current.clear()
            wp.synchronize_device(device)
            t0 = time.perf_counter()
            ppe.setup_preconditioner()
            wp.synchronize_device(device)
            total = time.perf_counter() - t0
            if r:
                for k, v in current.items():
                    times[k].append(v * 1e3)
                times["total (synchronised parts)"].append(total * 1e3)
    finally:
        mgmod.wpu.radix_sort_pairs, mgmod.wpu.array_scan = sort, scan
        wp.launch = original_launch
    ppe.setup_preconditioner()
    wp.synchronize_device(device)
    t0 = time.perf_counter()
    for _ in range(args.repeats):
        ppe.setup_preconditioner()
    wp.synchronize_device(device)
    plain = (time.perf_counter() - t0) / args.repeats * 1e3
    result = {"device": device.name, "fluid": sim.model.n_fluid, "rows": ppe.n_rows,
              "levels": mg.sizes(), "setup_ms_unsynchronised": plain,
              "parts_ms": {k: float(np.median(v)) for k, v in times.items()}}
    print(f"{device.name}: {sim.model.n_fluid} fluid, {ppe.n_rows} PPE rows, levels {mg.sizes()}")
    print(f"set-up, launches back to back: {plain:.2f} ms")
    for k, v in sorted(result["parts_ms"].items(), key=lambda kv: -kv[1]):
        print(f"  {k:28s} {v:8.2f} ms")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
