"""Which fluid particles the tank-containment stage puts back, where, when and how far.

    python tools/containment_events.py scenarios/dambreak.py --set numerics.l0=0.015
    python tools/containment_events.py scenarios/dambreak.py --set "numerics.wall_boundary='wet_wall'" \\
        --json out/containment_wet_wall.json

The containment stage (kernels/containment.py) counts a fluid particle whose centre is found
beyond a tank face, i.e. closer than l0/2 to the plane of the wall layer's particle centres (the
wall row sits l0/2 outside the face). This tool wraps that stage: before and after each launch it
copies the fluid positions to the host and records every particle the stage moved, with the
time, its position and velocity before, the displacement, its free-surface flag and pressure.
It prints, per tank face, the number of corrections, the distinct particles, the time span, the
largest depth beyond the face in l0 (a depth of 0.5 l0 would put the centre on the wall row's
plane), the share flagged free surface, how many were beyond the wall row's plane, and how many
were above an open tank's rim, where the faces go on as the headroom's sides but there is no wall. With
``--json`` the events go to that file. Costs one host copy per step (the CPU run is ~1.5x slower).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def watch(sim) -> list:
    """Wrap sim's containment stage; returns the (growing) list of events."""
    import numpy as np

    m, st = sim.model, sim.state
    stage = next((s for s in sim.stages if s.name == "tank containment"), None)
    if stage is None:
        raise SystemExit("this scene has no containment stage (numerics.wall_containment=False)")
    launch, events = stage.launch, []

    def wrapped():
        x0 = st.positions.numpy()[: m.n_fluid].copy()
        v0 = st.velocities.numpy()[: m.n_fluid].copy()
        launch()
        x1 = st.positions.numpy()[: m.n_fluid]
        moved = np.nonzero((x0 != x1).any(axis=1))[0]
        if len(moved):
            flags, p = st.free_surface.numpy(), st.pressure.numpy()
            for i in moved:
                events.append({"step": st.step + 1, "t": st.time,
                               "i": int(sim.order.ids_of([i])[0]),  # particle id (reorder.py)
                               "x": x0[i].tolist(), "v": v0[i].tolist(),
                               "dx": (x1[i] - x0[i]).tolist(), "free_surface": int(flags[i]),
                               "p": float(p[i])})

    stage.launch = wrapped
    return events


def faces(events: list, l0: float, rim: float | None = None) -> list[dict]:
    """Per tank face: counts, time span, depth beyond the face [l0], free-surface share, and
    (open tanks, ``rim`` the walls' top in the last axis) how many were above the rim."""
    import numpy as np

    if not events:
        return []
    dx = np.array([e["dx"] for e in events])
    t = np.array([e["t"] for e in events])
    height = np.array([e["x"][len(e["x"]) - 1] for e in events])
    axis = np.abs(dx).argmax(axis=1)
    side = np.sign(dx[np.arange(len(dx)), axis])  # + : pushed up, off a lower face
    out = []
    for a in range(3):
        for s, name in ((1.0, "lower"), (-1.0, "upper")):
            sel = np.nonzero((axis == a) & (side == s))[0]
            if not len(sel):
                continue
            depth = np.abs(dx[sel, a]) / l0
            out.append({"face": f"{'xyz'[a]} {name}", "corrections": int(len(sel)),
                        "particles": len({events[k]["i"] for k in sel}),
                        "t_first": float(t[sel].min()), "t_last": float(t[sel].max()),
                        "depth_max_l0": float(depth.max()),
                        "beyond_wall_row": int((depth >= 0.5).sum()),
                        "above_rim": int((height[sel] > rim).sum()) if rim is not None else 0,
                        "free_surface_share": float(np.mean([events[k]["free_surface"]
                                                             for k in sel]))})
    return out


def main(argv=None) -> int:
    from mpmps_warp.scenario import add_scene_arguments

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_scene_arguments(ap)
    ap.add_argument("--t-end", type=float, default=None)
    ap.add_argument("--json", default=None, help="write the events and the face table here")
    a = ap.parse_args(argv)

    import warp as wp

    wp.config.quiet = True
    from mpmps_warp.errors import SimulationError
    from mpmps_warp.scenario import load_scene
    from mpmps_warp.stepper import Simulation

    scene = load_scene(a.scenario, a.dim, a.overrides, a.params)
    t_end = scene.t_end if a.t_end is None else a.t_end
    # launch by launch: the wrapped stage reads the positions back, which a captured graph forbids
    sim = Simulation(scene, a.device, graph=False)
    events = watch(sim)
    t0, status = time.perf_counter(), "ok"
    try:
        while sim.state.time < t_end - 1e-12:
            sim.step()
    except SimulationError as exc:
        status = f"stopped: {exc}"
    wall = time.perf_counter() - t0
    rim = sim.model.tank_upper[scene.dim - 1] if scene.tank.open_top else None
    table = faces(events, sim.model.l0, rim)
    print(f"{scene.name}, l0 = {sim.model.l0:g} m, {sim.model.n_fluid} fluid: {sim.state.step} "
          f"steps to t = {sim.state.time:.4g} s, {len(events)} corrections, "
          f"{len({e['i'] for e in events})} particles, {wall:.0f} s; {status}")
    print("| face | corrections | particles | t [s] | depth beyond face, max [l0] | beyond the "
          "wall row | flagged free surface | above the rim (no wall) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for r in table:
        print(f"| {r['face']} | {r['corrections']} | {r['particles']} | {r['t_first']:.3f}-"
              f"{r['t_last']:.3f} | {r['depth_max_l0']:.3f} | {r['beyond_wall_row']} | "
              f"{100 * r['free_surface_share']:.0f} % | {r['above_rim']} |")
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps({
            "command": "python tools/containment_events.py " + " ".join(
                sys.argv[1:] if argv is None else argv),
            "date": time.strftime("%Y-%m-%d %H:%M:%S"), "scene": scene.name,
            "l0": sim.model.l0, "steps": sim.state.step, "time": sim.state.time,
            "status": status, "faces": table, "events": events}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
