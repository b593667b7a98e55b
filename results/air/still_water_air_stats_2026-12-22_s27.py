"""Still water under air (2D): floor stats after 0.5 s and the liquid's mean speed at the end."""
import sys, subprocess, numpy as np
out = sys.argv[1]; sets = sys.argv[2:]
cmd = [sys.executable, "-m", "mpmps_warp", "scenarios/still_water_air.py", "--dim", "2", "--quiet",
       "--series", out + ".csv", "--h5", out + ".h5", "--h5-every", "100000"]
for s in sets: cmd += ["--set", s]
r = subprocess.run(cmd, capture_output=True, text=True)
print((r.stdout + r.stderr).strip().splitlines()[-1][:200])
import csv
rows = list(csv.DictReader(open(out + ".csv")))
t = np.array([float(r["time"]) for r in rows]); f = np.array([float(r["floor"]) for r in rows])
l0 = 0.01; ref = 1000 * 9.81 * 0.2 + 1.2 * 9.81 * (0.2 - l0 / 2)
g = 9.81
m = t > 0.5; x = f[m] / ref
print(f"floor mean {100*(x.mean()-1):+.2f} %, std {100*x.std():.2f} %, {x.min():.3f} .. {x.max():.3f}, within 1 %: {100*np.mean(abs(x-1)<0.01):.0f} %")
import h5py
with h5py.File(out + ".h5") as h:
    S = h["snapshots"]; k = sorted(S.keys())[-1]
    ph = h["particles/phase"][:]; v = S[k]["velocities"][:]
    liq = ph[:len(v)] == 0
    sp = np.linalg.norm(v[liq], axis=1)
    print(f"liquid speed at t_end: mean {1000*sp.mean():.1f} mm/s, max {sp.max():.3f} m/s")
