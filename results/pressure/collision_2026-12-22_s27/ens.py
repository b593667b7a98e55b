"""Courant 0.5 survival ensemble, 2D dam break at l0 = 0.02 m, to t = 1 s."""
import sys, json
sys.path.insert(0, ".")
from mpmps_warp.validation.cases import dambreak, quiet_warp
quiet_warp()
settings = json.loads(sys.argv[1])
import os
L0 = float(os.environ.get("L0", "0.02"))
courants = [float(c) for c in sys.argv[2].split(",")] if len(sys.argv) > 2 else [0.44, 0.46, 0.48, 0.5, 0.52, 0.54, 0.56]
for label, ov in settings.items():
    out = []
    for c in courants:
        r = dambreak(dim=2, overrides=tuple(ov) + (f"numerics.l0={L0}", f"numerics.courant={c}"), t_end=1.0)
        st = r.status
        t = r.metrics.get("t_end", None) if hasattr(r, "metrics") else None
        out.append(f"{c}:{st}" + ("" if st == "ok" else f"(t={r.t_reached:.3f},{r.cause[:40]})"))
    ok = sum(1 for s in out if s.endswith(":ok"))
    print(label, f"{ok}/{len(courants)}", " ".join(out), flush=True)
