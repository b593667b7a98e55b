"""The floor row of still water, step by step (2D scenarios/hydrostatic.py, CPU): floor wall-layer
pressure / (rho g H), the bottom liquid row's n*, height and vertical speed, flags.
    python results/pressure/wet_layer_2026-12-22/floor_row.py "numerics.wall_boundary='wet_wall'" "numerics.reorder_interval=0"
"""
import sys, numpy as np
from mpmps_warp.scenario import load_scene
from mpmps_warp import Simulation
ov = sys.argv[1:]
sc = load_scene("scenarios/hydrostatic.py", dim=2, overrides=ov)
sim = Simulation(sc, "cpu")
m = sim.model
nf, npr = m.n_fluid, m.n_pressure
ids0 = None
rgh = 1000*9.81*0.3
x0 = sim.state.positions.numpy()
floor = [i for i in range(nf, npr) if x0[i][1] < 0 and 0.0 < x0[i][0] < 0.3]
rows = []
for k in range(400):
    info = sim.step()
    st = sim.state.numpy()
    x = st["positions"][:nf]; n = st["number_density"][:nf]; v = st["velocities"][:nf]
    bot = x[:,1] < 0.01
    rows.append((info.step, st["pressure"][floor].mean()/rgh, n[bot].min(), n[bot].mean(), x[bot,1].mean(), v[bot,1].mean(), int(st["free_surface"][:nf][bot].sum())))
a = np.array(rows)
np.set_printoptions(linewidth=200, suppress=True)
print(ov)
for r in a[::10][:40]: print("step %3d floor %.3f  bottom-row n min %.4f mean %.4f  z mean %.6f  w mean %+.2e flagged %d" % tuple(r))
