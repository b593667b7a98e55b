"""SciPy's CG against the host CG of mpmps_warp/solvers/host_cg.py on the same PPE matrix.

    python tools/bench_host_cg.py                                   # the machine's BLAS threads
    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python tools/bench_host_cg.py

The matrix is the 3D dam break's (scenarios/dambreak.py, l0 = 0.01 m) after three steps, the
preconditioner Jacobi, the tolerance 1e-6 relative, from zero; three repetitions, alternating.
Prints wall milliseconds and iterations per solve (nothing is written).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> int:
    import scipy.sparse as sp
    import warp as wp
    from scipy.sparse.linalg import cg

    wp.config.quiet = True
    from mpmps_warp.scenario import load_scene
    from mpmps_warp.solvers import host_cg
    from mpmps_warp.stepper import Simulation

    sim = Simulation(load_scene(ROOT / "scenarios" / "dambreak.py", dim=3), "cpu")
    for _ in range(3):
        sim.step()
    a, b = sim.ppe.to_scipy()
    print(f"rows {a.shape[0]}, {a.nnz / a.shape[0]:.1f} entries per row")
    dinv = 1.0 / a.diagonal()
    for _ in range(3):
        n = [0]

        def count(_):
            n[0] += 1
        t = time.perf_counter()
        cg(a, b, rtol=1e-6, atol=0.0, maxiter=5000, M=sp.diags(dinv), callback=count)
        scipy_ms, scipy_it = 1e3 * (time.perf_counter() - t), n[0]
        n[0] = 0
        t = time.perf_counter()
        host_cg.pcg(a.dot, lambda r: dinv * r, b, np.zeros_like(b), 1e-6 * host_cg.norm(b),
                    5000, callback=count)
        host_ms = 1e3 * (time.perf_counter() - t)
        print(f"scipy cg {scipy_ms:.1f} ms ({scipy_it} it)   host cg {host_ms:.1f} ms "
              f"({n[0]} it)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
