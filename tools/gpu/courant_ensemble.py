"""Courant-0.5 survival ensemble of the dam break (CLI runs to t = 1 s), one line per setting.

    python tools/gpu/courant_ensemble.py --dim 3 --device cuda:0 --l0 0.01 \
        --courant 0.46,0.48,0.5,0.52,0.54 --label default --label cd0.8=numerics.collision_distance=0.8

Each run: `python -m mpmps_warp scenarios/dambreak.py --dim D --t-end 1 --set numerics.l0=L0
--set numerics.courant=C [--set ...]`. Prints, per setting, how many runs reached t = 1 s, and
per run the time reached, the containment count (below the rim) or the stop cause.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--dim", type=int, default=3)
    p.add_argument("--device", default="cuda:0")
    p.add_argument("--l0", type=float, default=0.01)
    p.add_argument("--courant", default="0.46,0.48,0.5,0.52,0.54")
    p.add_argument("--t-end", type=float, default=1.0)
    p.add_argument("--label", action="append", default=[],
                   help="NAME or NAME=KEY=VALUE[;KEY=VALUE] (repeatable)")
    a = p.parse_args()
    for lab in a.label or ["default"]:
        name, _, sets = lab.partition("=")
        extra = [s for s in sets.split(";") if s]
        results = []
        for c in (float(x) for x in a.courant.split(",")):
            cmd = [sys.executable, "-m", "mpmps_warp", "scenarios/dambreak.py", "--dim", str(a.dim),
                   "--device", a.device, "--t-end", str(a.t_end), "--quiet",
                   "--failure-checkpoint", "none",
                   "--set", f"numerics.l0={a.l0}", "--set", f"numerics.courant={c}"]
            for s in extra:
                cmd += ["--set", s]
            r = subprocess.run(cmd, capture_output=True, text=True)
            out = r.stdout + r.stderr
            if r.returncode == 0:
                m = re.search(r"(\d+) particle-step\(s\) put back inside the tank(?: \((\d+) below)?", out)
                n = m.group(1) if m else "?"
                below = (m.group(2) or "0") if m else "?"
                results.append(f"{c}:ok({n},{below} below)")
            else:
                m = re.search(r"t = ([0-9.]+) s: (.{0,50})", out)
                results.append(f"{c}:STOP(t={m.group(1)},{m.group(2)})" if m else f"{c}:rc{r.returncode}")
        ok = sum(1 for s in results if ":ok" in s)
        print(f"dim {a.dim} l0 {a.l0} {name}: {ok}/{len(results)} reach t = {a.t_end} s | " + " ".join(results), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
