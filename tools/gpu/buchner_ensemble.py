"""Buchner P1 (tools/validate.py buchner) over several Courant numbers, one line per setting.

    python tools/gpu/buchner_ensemble.py --device cuda:0 --l0 0.01 --courant 0.18,0.19,0.2,0.21,0.22 \
        --label default --label "gc_cd=numerics.gradient_correction=True;numerics.collision_distance=0.8"

Prints, per setting and Courant number: rise T, plateau and first-impact peak against the data
(relative), the noise and the fraction of exactly-zero readings of the impact window; then the
range over the runs. The case is mpmps_warp.validation.pressure.buchner.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))


def main() -> int:
    from mpmps_warp.validation.cases import quiet_warp
    from mpmps_warp.validation.pressure import buchner

    p = argparse.ArgumentParser()
    p.add_argument("--device", default="cpu")
    p.add_argument("--l0", type=float, default=0.02)
    p.add_argument("--courant", default="0.18,0.19,0.2,0.21,0.22")
    p.add_argument("--label", action="append", default=[],
                   help="NAME or NAME=KEY=VALUE[;KEY=VALUE] (repeatable)")
    a = p.parse_args()
    quiet_warp()
    keys = ("rise_T", "plateau_rel", "peak_rel", "noise", "zero_fraction")
    for lab in a.label or ["default"]:
        name, _, sets = lab.partition("=")
        extra = tuple(s for s in sets.split(";") if s)
        rows = []
        for c in (float(x) for x in a.courant.split(",")):
            r = buchner(overrides=extra + (f"numerics.courant={c}",), device=a.device, l0=a.l0)
            m = r.metrics
            rows.append([m.get(k, float("nan")) for k in keys])
            print(f"{name} l0 {a.l0} C {c}: {r.status} rise {rows[-1][0]:.2f} plateau "
                  f"{100 * rows[-1][1]:+.1f} % peak {100 * rows[-1][2]:+.1f} % noise "
                  f"{rows[-1][3]:.3f} zero {100 * rows[-1][4]:.0f} %", flush=True)
        cols = list(zip(*rows))
        print(f"{name} l0 {a.l0} range: rise {min(cols[0]):.2f}..{max(cols[0]):.2f} plateau "
              f"{100 * min(cols[1]):+.1f}..{100 * max(cols[1]):+.1f} % peak {100 * min(cols[2]):+.1f}.."
              f"{100 * max(cols[2]):+.1f} % noise {min(cols[3]):.3f}..{max(cols[3]):.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
