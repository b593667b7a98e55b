"""Where the static droplet's Laplace jump comes from (issue 12, docs/validation.md): a circular
(2D) or spherical (3D) droplet of R = 0.25 m in gas, as tests/test_surface_tension.py's
``droplet(n, dim)`` (l0 = 1/n), run to --t-end; prints dp / exact - 1 with three gas windows and
the time-averaged radial profile of p / exact and n / n_far over the second half of the run.

``--const-kappa`` replaces the csf stage's smoothed curvature by (d - 1) / R_eff (same sign) on
every particle where it is non-zero, after the stage computes it: the jump the force and the
pressure solve give with an exact curvature. ``--force-gradient V`` builds the surface-tension
force with the pressure-gradient variant V while the correction keeps the scene's (a mismatched
pairing, for the balanced-force check). Both patch stages_interface at run time only.

    python tools/laplace_diag.py --dim 3 --n 16 --t-end 2                       # +5.8 %
    python tools/laplace_diag.py --dim 3 --n 16 --const-kappa                   # +7.2 %
    python tools/laplace_diag.py --dim 3 --n 16 --set numerics.density_smoothing=False
    python tools/laplace_diag.py --dim 3 --n 16 --set numerics.csf_colour="'density'"  # +3.1 %
"""

from __future__ import annotations

import argparse
import ast
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--dim", type=int, default=3)
    p.add_argument("--n", type=int, default=16, help="1 / l0 (R = n / 4 spacings)")
    p.add_argument("--t-end", type=float, default=2.0)
    p.add_argument("--const-kappa", action="store_true")
    p.add_argument("--force-gradient", default="")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   help="numerics.X=VALUE (a Python literal)")
    a = p.parse_args(argv)

    import mpmps_warp.stages_interface as si
    from mpmps_warp.stepper import Simulation
    from mpmps_warp.validation.cases import quiet_warp
    from test_surface_tension import R, droplet

    quiet_warp()
    exact_box = [None]
    launch = si._launch

    def patched(kernel, dim, ctx, inputs, outputs):
        launch(kernel, dim, ctx, inputs, outputs)
        if a.const_kappa and kernel.key.endswith("smooth_curvature"):
            k = outputs[0].numpy()  # a view on the CPU
            k[k != 0] = np.sign(k[k != 0]) * exact_box[0]

    si._launch = patched
    if a.force_gradient:
        make = si.make_csf_kernels
        si.make_csf_kernels = lambda k, s, free, b, g, v, *o: make(k, s, free, b,
                                                                   a.force_gradient, v, *o)

    sc = droplet(a.n, a.dim)
    for item in a.overrides:
        key, value = item.split("=", 1)
        obj, *path = key.split(".")
        target = getattr(sc, obj)
        for name in path[:-1]:
            target = getattr(target, name)
        setattr(target, path[-1], ast.literal_eval(value))
    sim = Simulation(sc, "cpu")
    m, d = sim.model, a.dim
    l0, nl = m.l0, int(m.liquid.sum())
    r_eff = (math.sqrt(nl / math.pi) * l0 if d == 2
             else (3 * nl * l0 ** 3 / (4 * math.pi)) ** (1 / 3))
    exact = exact_box[0] = (d - 1) / r_eff  # sigma = 1 N/m
    nb = int(0.5 / (0.5 * l0)) + 1
    acc = np.zeros((4, nb))
    rows, t = [], 0.0
    while t < a.t_end:
        t = sim.step().time
        x = sim.fluid_positions()[:, :d]
        pr = sim.state.pressure.numpy()[: m.n_fluid].astype(np.float64)
        r = np.linalg.norm(x - x[m.liquid].mean(0), axis=1)
        gas = ~m.liquid
        p_in = pr[m.liquid & (r < 0.5 * R)].mean()
        rows.append((t, p_in - pr[gas & (r > 1.5 * R) & (r < 0.45)].mean(),
                     p_in - pr[gas & (r > 1.5 * R) & (r < 0.40)].mean(),
                     p_in - pr[gas & (r > 1.2 * R) & (r < 0.35)].mean()))
        if t >= 0.5 * a.t_end:
            b = np.minimum((r / (0.5 * l0)).astype(int), nb - 1)
            nd = sim.state.number_density.numpy()[: m.n_fluid]
            for k, w in enumerate((np.ones_like(pr), pr, nd, m.liquid.astype(float))):
                acc[k] += np.bincount(b, w, nb)
    s = np.array(rows)
    w = s[:, 0] >= 0.5 * s[-1, 0]
    print(f"dim {d}, l0 = 1/{a.n}, R_eff = {r_eff / l0:.3f} l0, {len(s)} steps, "
          f"exact {exact:.4f} Pa")
    for k, lab in ((1, "1.5 R .. 0.45 m"), (2, "1.5 R .. 0.40 m"), (3, "1.2 R .. 0.35 m")):
        print(f"  dp / exact - 1, gas {lab}: {s[w, k].mean() / exact - 1:+.4f} "
              f"(spread {s[w, k].std() / exact:.4f})")
    cnt = np.maximum(acc[0], 1)
    far = int(round(1.75 * R / (0.5 * l0)))
    print("  r/R     liquid  p/exact  n/n_far   (time-averaged over the second half)")
    for b in range(int(2 * R / (0.5 * l0)) + 1):
        if acc[0, b]:
            n_rel = acc[2, b] / cnt[b] / (acc[2, far] / cnt[far])
            print(f"  {b * 0.5 * l0 / R:5.2f}  {acc[3, b] / cnt[b]:6.2f}  "
                  f"{acc[1, b] / cnt[b] / exact:7.3f}  {n_rel:7.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
