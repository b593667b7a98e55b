"""2D still water: the floor wall layer's mean pressure / (rho g H) over 400 steps. From the repository root:
    python results/pressure/wet_layer_2026-12-22/floor_pressure.py "numerics.wall_boundary='wet_wall'"
"""
import sys, numpy as np
from mpmps_warp.scenario import load_scene
from mpmps_warp import Simulation
ov = sys.argv[1:]
sc = load_scene("scenarios/hydrostatic.py", dim=2, overrides=ov)
sim = Simulation(sc, "cpu")
m = sim.model
nf, npr = m.n_fluid, m.n_pressure
x0 = sim.state.positions.numpy()
floor = [i for i in range(nf, npr) if x0[i][1] < 0 and 0.0 < x0[i][0] < 0.3]
rgh = 1000*9.81*0.3
out = []
for k in range(400):
    info = sim.step()
    p = sim.state.pressure.numpy()
    out.append((info.time, p[floor].mean()/rgh, p[:nf].max()/rgh, info.ppe.iterations))
a = np.array(out)
print(ov, "floor wall mean: steps 1-10", np.round(a[:10,1],3))
print(" steps 200-220", np.round(a[200:220,1],3))
print(" after step 100: mean %.4f std %.4f min %.3f max %.3f" % (a[100:,1].mean(), a[100:,1].std(), a[100:,1].min(), a[100:,1].max()))
