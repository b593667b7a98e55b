"""Where the still-water currents are: scenarios/hydrostatic.py run to T_END, then the liquid's
mean speed by distance to the nearest side wall, to the floor and to the top.

    python tools/gpu/currents.py DIM T_END DEVICE [--set overrides...]
"""
import sys

import numpy as np

sys.path.insert(0, ".")
from mpmps_warp.stepper import Simulation  # noqa: E402
from mpmps_warp.validation.cases import load, quiet_warp  # noqa: E402

quiet_warp()
dim, t_end, device = int(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
ov = tuple(sys.argv[4:])
scene = load("hydrostatic", dim, ov)
sim = Simulation(scene, device)
sim.run(t_end)
out = sim.output_arrays()
n = sim.model.n_fluid
x, v = out["positions"][:n], out["velocities"][:n]
sp = np.linalg.norm(v, axis=1)
lo, hi = np.array(scene.tank.lower), np.array(scene.tank.upper)
side = np.min(np.concatenate([x[:, :dim - 1] - lo[:dim - 1], hi[:dim - 1] - x[:, :dim - 1]], axis=1), axis=1)
floor = x[:, dim - 1] - lo[dim - 1]
top = x[:, dim - 1].max() - x[:, dim - 1]
l0 = scene.numerics.l0
print(f"dim {dim} t {sim.state.time:.3f} {ov}: mean {1e3 * sp.mean():.1f} rms {1e3 * np.sqrt((sp ** 2).mean()):.1f} max {1e3 * sp.max():.1f} mm/s")
for name, d in (("side wall", side), ("floor", floor), ("top", top)):
    cells = []
    for a, b in ((0, 1), (1, 2), (2, 4), (4, 8), (8, 100)):
        m = (d >= a * l0) & (d < b * l0)
        if m.any():
            cells.append(f"{a}-{b} l0: {1e3 * sp[m].mean():.1f} (n={m.sum()})")
    print(f"  by distance to the {name}: " + "; ".join(cells))
inner = (side >= 4 * l0) & (top >= 4 * l0) & (floor >= 4 * l0)
if inner.any():  # a tank under 8 l0 thick has no such interior
    print(f"  interior (>= 4 l0 from every wall and the top): {1e3 * sp[inner].mean():.1f} mm/s (n={inner.sum()})")
