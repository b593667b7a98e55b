import sys
sys.path.insert(0, ".")
from mpmps_warp.validation.cases import dambreak, quiet_warp
quiet_warp()
CD = "numerics.collision_distance=0.8"
for label, ov in (("cd0.8", (CD,)), ("gc+cd0.8", ("numerics.gradient_correction=True", CD))):
    vals = []
    for c in (0.18, 0.19, 0.2, 0.21, 0.22):
        r = dambreak(dim=2, overrides=ov + (f"numerics.courant={c}",))
        m = r.metrics
        vals.append((c, round(100 * m["front_mm_rms"], 2), round(100 * m["front_mm_rel_at_T2"], 2), round(100 * m["height_mm_rms"], 2), r.status))
    print(label, vals, flush=True)
