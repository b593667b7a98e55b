"""The largest total energy of 10 s of coarse still water over its start, for several dt_max.

    python tools/still_water_energy.py                                   # the test's 0.1 m tank
    python tools/still_water_energy.py --width 0.3                       # a 0.3 m wide tank
    python tools/still_water_energy.py --set numerics.gradient_correction=True

The scene is tests/test_extremes.py::test_ten_seconds_of_still_water's (scenarios/hydrostatic.py,
0.1 m of water at l0 = 0.02 m, 2D, CPU) with the tank ``--width`` wide; the test takes
dt_max = 0.01 s and allows +0.1 %. Prints, per dt_max, max(E) / E(0) - 1, the largest speed and
the guard rail's stop if one stopped the run (docs/validation.md, "Energy gain of the correction
in still water"). Nothing is written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

DT_MAX = (0.005, 0.006, 0.007, 0.008, 0.0085, 0.009, 0.0095, 0.0098, 0.01, 0.0102)


def main() -> int:
    import warp as wp

    wp.config.quiet = True
    from mpmps_warp.errors import SimulationError
    from mpmps_warp.scenario import load_scene
    from mpmps_warp.stepper import Simulation

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--width", type=float, default=0.1, help="tank and water width, m")
    ap.add_argument("--set", action="append", default=[], help="extra KEY=VALUE override")
    ap.add_argument("--dt-max", type=float, nargs="*", default=DT_MAX)
    ap.add_argument("--t-end", type=float, default=10.0)
    a = ap.parse_args()
    for dt_max in a.dt_max:
        scene = load_scene(ROOT / "scenarios" / "hydrostatic.py", dim=2, overrides=[
            "numerics.l0=0.02", f"blocks.0.upper=({a.width}, 0.1)",
            f"tank.upper=({a.width}, 0.2)", f"numerics.dt_max={dt_max}", *a.set])
        sim = Simulation(scene, "cpu")
        e0, e_max, v_max, stop = sim.last_info.energy, -float("inf"), 0.0, ""
        try:
            while sim.state.time < a.t_end - 1e-9:
                info = sim.step()
                e_max, v_max = max(e_max, info.energy), max(v_max, info.max_speed)
        except SimulationError as exc:
            stop = f"  stopped at t = {exc.time:.2f} s"
        print(f"dt_max {dt_max:.4f} s: max E / E0 - 1 = {(e_max / e0 - 1) * 100:+.3f} %, "
              f"max speed {v_max:.3f} m/s{stop}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
