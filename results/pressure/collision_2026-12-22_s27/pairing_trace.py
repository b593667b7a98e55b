"""Particle pairing before a Courant-0.5 stop: the 2D dam break at l0 = 0.01 m, Courant 0.54.

    python results/pressure/collision_2026-12-22_s27/pairing_trace.py OUTDIR [--set KEY=VALUE ...]

Runs `python -m mpmps_warp scenarios/dambreak.py --dim 2 --set numerics.courant=0.54` with an HDF5
snapshot every step into OUTDIR, then prints per step from 24 on: the fluid pairs closer than 0.8 l0,
the smallest fluid-fluid distance, the 90th/99th percentile of n*/n0 of the unflagged fluid and the
largest pressure.
"""
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
from scipy.spatial import cKDTree

out = Path(sys.argv[1]); out.mkdir(parents=True, exist_ok=True)
h5 = out / "run.h5"
for f in out.glob("run*.h5"):
    f.unlink()
cmd = [sys.executable, "-m", "mpmps_warp", "scenarios/dambreak.py", "--dim", "2", "--quiet",
       "--set", "numerics.courant=0.54", "--t-end", "0.2", "--h5", str(h5), "--h5-every", "1",
       "--failure-checkpoint", "none", *sys.argv[2:]]
r = subprocess.run(cmd, capture_output=True, text=True)
print((r.stdout + r.stderr).strip().splitlines()[-1])
l0 = 0.01
with h5py.File(h5) as f:
    S = f["snapshots"]
    keys = sorted(S.keys())
    role = f["particles/role"][:]
    nf = int((role == 0).sum())
    n0 = S[keys[0]]["number_density"][:nf].max()
    print("step  pairs<0.8l0  min_dist/l0  n/n0_p90  n/n0_p99  p_max[Pa]")
    for k in keys[24:]:
        g = S[k]
        x = g["positions"][:nf, :2] / l0
        d = cKDTree(x).query(x, k=2)[0][:, 1]
        inner = g["free_surface"][:nf] == 0
        n = g["number_density"][:nf][inner] / n0
        print(f"{int(k):4d}  {int((d < 0.8).sum() // 1):11d}  {d.min():11.3f}  {np.percentile(n, 90):8.3f}"
              f"  {np.percentile(n, 99):8.3f}  {g['pressure'][:nf].max():9.0f}")
