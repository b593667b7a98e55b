"""Mean pressure of each particle row of a 2D still-water scene, averaged over the second half of
a run: where the pressure profile puts the free surface or the liquid-gas interface.

    python tools/pressure_rows.py still_water_air --l0 0.01 --t-end 0.4 --out /tmp/rows.txt
    python tools/pressure_rows.py hydrostatic --l0 0.02 --t-end 0.4
    python tools/pressure_rows.py hydrostatic --t-end 2 --set numerics.gradient_correction=True

Rows are binned by centre height (z / l0 - 1/2 rounded), over the middle 60 % of the tank's
length (no side-wall rows); "w" liquid, "a" gas, "W" the floor's wall layer. The pressure is given
as p / (rho_liquid g) in m, so a hydrostatic column reads the depth below its surface. Prints (and
with --out writes) one line per row and the height at which the liquid's interior profile
(a straight-line fit over its rows from the third to the third from the top) reaches p = 0.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenario", help="a scenario name under scenarios/ (2D)")
    p.add_argument("--l0", type=float, default=None)
    p.add_argument("--t-end", type=float, default=0.4)
    p.add_argument("--out", default=None, help="text file for the table (default: print only)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scene setting, as the CLI's --set (repeatable)")
    args = p.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    from mpmps_warp.scenario import load_scene
    from mpmps_warp.stepper import Simulation

    scene = load_scene(ROOT / "scenarios" / f"{args.scenario}.py", dim=2,
                       overrides=tuple(args.set))
    if args.l0 is not None:
        scene.numerics.l0 = args.l0
    sim = Simulation(scene.validate(), "cpu")
    m = sim.model
    l0 = m.l0
    rho = m.arrays.ppe_density.numpy()
    rho_l = m.reference_density
    lo, hi = scene.tank.lower[0], scene.tank.upper[0]
    floor = scene.tank.lower[1]
    middle = (lo + 0.2 * (hi - lo), hi - 0.2 * (hi - lo))
    rows: dict = {}
    while sim.state.time < args.t_end:
        sim.step()
        if sim.state.time <= args.t_end / 2:
            continue
        x = sim.state.positions.numpy()[: m.n_pressure]
        pr = sim.state.pressure.numpy()[: m.n_pressure]
        inside = (x[:, 0] > middle[0]) & (x[:, 0] < middle[1])
        for k in np.flatnonzero(inside):
            kind = ("w" if rho[k] >= 0.5 * rho_l else "a") if k < m.n_fluid else "W"
            row = int(round((x[k, 1] - floor) / l0 - 0.5))
            if kind == "W" and row >= 0:
                continue  # side walls
            rows.setdefault((row, kind), []).append(pr[k])
    g = float(np.linalg.norm(m.gravity))
    lines = [f"# {scene.name}, l0 = {l0:g} m, t = {args.t_end / 2:g}..{args.t_end:g} s, "
             f"{sim.state.step} steps: row centre [m], kind, p / (rho_l g) [m], samples"]
    liquid = []
    for (row, kind) in sorted(rows):
        v = np.asarray(rows[(row, kind)]) / (rho_l * g)
        z = floor + (row + 0.5) * l0
        lines.append(f"{z:+.4f}  {kind}  {v.mean():+.5f}  {len(v)}")
        if kind == "w":
            liquid.append((z, v.mean()))
    if len(liquid) < 5:
        raise SystemExit(f"{len(liquid)} liquid rows: too few for the interior fit (need 5)")
    z, h = np.array(liquid).T
    fit = slice(2, len(z) - 2)
    slope, icpt = np.polyfit(z[fit], h[fit], 1)
    lines.append(f"# interior liquid rows: p / (rho_l g) = {icpt:.5f} {slope:+.5f} z, zero at "
                 f"z = {-icpt / slope:.5f} m; top liquid row centre {z[-1]:.4f} m, its top edge "
                 f"{z[-1] + l0 / 2:.4f} m")
    text = "\n".join(lines)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
