"""10 s of 5-layer still water: energy over its start and the kinetic share (CPU). Arguments: --set-style
overrides, e.g.  python results/pressure/wet_layer_2026-12-22/still_water_energy.py "numerics.wall_boundary='wet_layer'" "numerics.reorder_interval=0"
"""
import sys, numpy as np
from mpmps_warp.scenario import load_scene
from mpmps_warp import Simulation
ov = ["numerics.l0=0.02", "blocks.0.upper=(0.1, 0.1)", "tank.upper=(0.1, 0.2)", "numerics.dt_max=0.01", ] + sys.argv[1:]
scene = load_scene("scenarios/hydrostatic.py", dim=2, overrides=ov)
sim = Simulation(scene, "cpu")
T, E, K, Z = [], [], [], []
while sim.state.time < 10.0 - 1e-9:
    info = sim.step(); T.append(info.time); E.append(info.energy); K.append(info.kinetic_energy)
    x = sim.state.positions.numpy()[: sim.model.n_fluid]; Z.append(x[:, 1].mean())
T, E, K, Z = map(np.array, (T, E, K, Z))
k = E.argmax()
print(sys.argv[1:], "E max/E0 %.5f at t = %.3f (kinetic share %.2e); z mean start %.5f at max %.5f end %.5f" % (E.max()/E[0], T[k], K[k]/E[0], Z[0], Z[k], Z[-1]))
for t in (0.05, 0.1, 0.2, 0.5, 1, 2, 5, 9.9):
    i = np.searchsorted(T, t); print("  t %.2f E/E0 %.5f K/E0 %.1e zmean %.5f" % (T[i], E[i]/E[0], K[i]/E[0], Z[i]))
