#!/usr/bin/env python3
"""Speed versus accuracy: the 2D dam break over a grid of settings, error against wall time.

    python tools/sweep.py list                  # the grid (id, group, overrides)
    python tools/sweep.py run                   # run what the CSV lacks (resumable), then report
    python tools/sweep.py run --only base l0=0.005
    python tools/sweep.py report                # plots, convergence order, recommendations
    nohup python tools/sweep.py run > results/sweep.log 2>&1 &     # the full study, ~1 h CPU

Every setting runs the 2D dam break (scenarios/dambreak.py --dim 2) to the far-wall impact
(T = t sqrt(2g/a) = 3.4, t = 0.30 s); the ``stability`` group runs on to t = 1 s, through the
impact and the sloshing after it. One row per run is appended to ``results/sweep_dambreak2d.csv``
as soon as the run ends, so a partial sweep survives; ``run`` skips ids already in the CSV.

Error = RMS relative error of the surge front Z(T) against Martin & Moyce 1952 (n^2 = 2) over
its 14 points up to the impact (tools/_cases.py, the same metric as ``validate.py dambreak-2d``),
also against Koshizuka & Oka 1996 and for the residual column height. A run that goes unstable
is a result: status ``unstable`` with the engine's cause (NaN, escaping particles, runaway
velocity, PPE not converging), the time it failed, and no error.

``report`` writes ``docs/img/sweep_pareto.png`` (error vs wall time, Pareto front marked),
``docs/img/sweep_convergence.png``, ``results/sweep_summary.json`` and
``results/sweep_report.md`` (the README tables: recommendations, convergence order, breakage).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _cases as C  # noqa: E402

ROOT = C.ROOT
CSV = ROOT / "results" / "sweep_dambreak2d.csv"
SUMMARY = ROOT / "results" / "sweep_summary.json"
REPORT = ROOT / "results" / "sweep_report.md"
IMG = ROOT / "docs" / "img"
T_GRID = np.round(np.arange(0.0, C.DAM_T_END + 1e-9, 0.02), 4)

# the default settings of Numerics (scene.py), spelled out so every row is self-describing
BASE = {"l0": 0.01, "courant": 0.2, "re_number_density": 2.1, "re_gradient": 2.1,
        "re_laplacian": 3.1, "kernel": "shakibaeinia_jin", "ppe_tolerance": 1e-6,
        "ppe_solver": "scipy", "source_term": "mixed", "source_relaxation": 0.01,
        "precision": "float64"}
SHORT = {"l0": "l0", "courant": "C", "re_number_density": "re_n", "re_gradient": "re_g",
         "re_laplacian": "re_l", "kernel": "kernel", "ppe_tolerance": "tol",
         "ppe_solver": "solver", "source_term": "source", "source_relaxation": "gamma",
         "precision": "prec"}
KERNEL_SHORT = {"shakibaeinia_jin": "SJ", "koshizuka_oka": "KO"}


def _re(r):
    return {"re_number_density": r, "re_gradient": r, "re_laplacian": r}


def grid() -> list[dict]:
    """The settings: one-at-a-time variations around the default plus combinations that might
    sit on the Pareto front. Each: id, group, changes (Numerics keys -> values), t_end (s)."""
    g = []

    def add(group, t_end=None, **changes):
        if "re" in changes:
            changes.update(_re(changes.pop("re")))
        ident = ",".join(f"{SHORT[k]}={KERNEL_SHORT.get(v, v)}" for k, v in changes.items()) or "base"
        if t_end is not None:
            ident += f",t={t_end:g}s"
        g.append({"id": ident, "group": group, "changes": changes, "t_end": t_end})

    add("base")
    for l0 in (0.03, 0.015, 0.0125, 0.0075, 0.005, 0.00375, 0.0025):  # all divide a = 0.15 m
        add("resolution", l0=l0)
    for c in (0.05, 0.1, 0.3, 0.4, 0.6, 0.8, 1.0):
        add("courant", courant=c)
    for c in (0.1, 0.4):
        add("courant", l0=0.005, courant=c)
    add("courant", l0=0.0025, courant=0.4)
    for r in (1.6, 2.1, 2.5, 3.1, 4.0):
        add("radius", re=r)
    add("radius", re_laplacian=4.0)
    add("radius", re_number_density=3.1, re_gradient=3.1, re_laplacian=4.0)
    add("kernel", kernel="koshizuka_oka")
    add("kernel", kernel="koshizuka_oka", l0=0.005)
    add("kernel", kernel="koshizuka_oka", re=3.1)
    add("kernel", kernel="koshizuka_oka", courant=0.1)
    for tol in (1e-3, 1e-4, 1e-5, 1e-7, 1e-8):
        add("tolerance", ppe_tolerance=tol)
    add("solver", ppe_solver="warp")
    add("solver", precision="float32")
    add("source", source_term="density")
    add("source", source_term="density", l0=0.005)
    add("source", source_relaxation=0.05)
    add("source", source_relaxation=0.2)
    add("combined", l0=0.015, courant=0.1)
    add("combined", l0=0.0075, courant=0.4)
    add("combined", l0=0.005, ppe_tolerance=1e-4)
    add("combined", l0=0.005, courant=0.4, ppe_tolerance=1e-4)
    add("combined", l0=0.0025, courant=0.4, ppe_tolerance=1e-4)
    # through the impact and the sloshing after it: where does each variant break?
    for changes in ({}, {"kernel": "koshizuka_oka"}, {"kernel": "koshizuka_oka", "courant": 0.1},
                    {"kernel": "koshizuka_oka", **_re(3.1)}, {"courant": 0.4}, {**_re(3.1)},
                    {"source_term": "density"}, {"l0": 0.005}):
        add("stability", t_end=1.0, **changes)
    return g


def estimated_cost(setting: dict) -> float:
    """Relative cost (base = 1): particles x steps x PPE iterations ~ l0^-4, 1/Courant, time."""
    c = {**BASE, **setting["changes"]}
    t = (setting["t_end"] or 0.3) / 0.3
    return (0.01 / c["l0"]) ** 4 * (0.2 / c["courant"]) * t * (5.0 if c["ppe_solver"] == "warp" else 1.0)


def overrides(changes: dict) -> list[str]:
    return [f"numerics.{k}={v!r}" for k, v in changes.items()]


# ---------------------------------------------------------------------- CSV
FIELDS = (["id", "group"] + list(BASE) + ["t_end", "status", "cause", "t_reached",
          "err_mm_rms", "err_mm_max", "err_mm_mean", "err_ko_rms", "err_h_rms",
          "Z_T1", "Z_T2", "Z_T3", "err_mm_rms_delayed", "particles", "steps", "wall_s",
          "particle_steps_per_s", "ppe_it_mean", "ppe_it_max", "max_courant", "device",
          "load_avg", "finished"])


def series_path(csv_path: Path) -> Path:
    """Z(T) of every run on T_GRID, beside the CSV (JSON: id -> {"T": [...], "Z": [...]})."""
    return csv_path.with_name(csv_path.stem + "_series.json")


def read_csv(path: Path = CSV) -> list[dict]:
    if not path.exists():
        return []
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def append_row(row: dict, path: Path = CSV) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    new = not path.exists()
    with path.open("a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        if new:
            w.writeheader()
        w.writerow({k: row.get(k, "") for k in FIELDS})
        f.flush()
        os.fsync(f.fileno())


def run_one(setting: dict, device: str, max_wall: float | None) -> tuple[dict, dict]:
    load_avg = os.getloadavg()[0]
    res = C.dambreak(dim=2, overrides=overrides(setting["changes"]), device=device,
                     t_end=setting["t_end"], max_wall=max_wall)
    m = res.metrics
    # errors only for runs that reached the last reference point before the impact
    complete = m.get("front_mm_points", 0) == m.get("front_mm_points_expected", -1)
    ok = res.status == "ok" and complete

    def err(key):
        v = m.get(key, math.nan)
        return f"{v:.6g}" if ok and v is not None and math.isfinite(v) else ""

    settings = {**BASE, **setting["changes"]}
    row = {"id": setting["id"], "group": setting["group"], **settings,
           "t_end": setting["t_end"] if setting["t_end"] is not None else
           f"{C.DAM_T_END / math.sqrt(2 * C.G / C.DAM_A):.4f}",
           "status": res.status, "cause": res.cause.replace("\n", " ")[:400],
           "t_reached": f"{res.t_reached:.4f}",
           "err_mm_rms": err("front_mm_rms"), "err_mm_max": err("front_mm_max"),
           "err_mm_mean": err("front_mm_mean"), "err_ko_rms": err("front_ko_rms"),
           "err_h_rms": err("height_mm_rms"), "Z_T1": err("Z_at_T1"), "Z_T2": err("Z_at_T2"),
           "Z_T3": err("Z_at_T3"), "err_mm_rms_delayed": err("front_mm_rms_delayed"),
           "particles": res.particles, "steps": res.steps, "wall_s": f"{res.wall_time:.3f}",
           "particle_steps_per_s": f"{res.particle_steps_per_s:.4g}",
           "ppe_it_mean": f"{res.ppe_iterations_mean:.2f}", "ppe_it_max": res.ppe_iterations_max,
           "max_courant": f"{res.max_courant:.3f}", "device": res.device, "load_avg": f"{load_avg:.2f}",
           "finished": time.strftime("%Y-%m-%d %H:%M:%S")}
    T, Z = np.asarray(res.series["T"]), np.asarray(res.series["Z"])
    z_grid = np.interp(T_GRID, T, Z)
    z_grid[T_GRID > T[-1] + 1e-12] = np.nan
    return row, {"T": T_GRID.tolist(), "Z": [None if not math.isfinite(z) else round(float(z), 5)
                                              for z in z_grid]}


def cmd_run(args) -> int:
    settings = grid()
    if args.only:
        settings = [s for s in settings if s["id"] in args.only]
        missing = set(args.only) - {s["id"] for s in settings}
        if missing:
            print(f"error: unknown id(s) {', '.join(sorted(missing))}; see `sweep.py list`",
                  file=sys.stderr)
            return 2
    done = {r["id"] for r in read_csv(args.csv)}
    todo = [s for s in settings if s["id"] not in done or args.rerun]
    todo.sort(key=estimated_cost)  # cheap first: a partial sweep covers the most settings
    print(f"{len(settings)} settings, {len(settings) - len(todo)} already in {args.csv}, "
          f"{len(todo)} to run", flush=True)
    C.quiet_warp()
    spath = series_path(args.csv)
    series = json.loads(spath.read_text()) if spath.exists() else {}
    for k, s in enumerate(todo, 1):
        t0 = time.perf_counter()
        row, ser = run_one(s, args.device, args.max_wall)
        append_row(row, args.csv)
        series[s["id"]] = ser
        spath.write_text(json.dumps(series))
        print(f"[{k}/{len(todo)}] {s['id']:<40} {row['status']:<8} err {row['err_mm_rms'] or '-':>9} "
              f"wall {float(row['wall_s']):7.1f} s  ({time.perf_counter() - t0:.0f} s)  "
              f"{row['cause'][:120]}", flush=True)
    if not args.no_report:
        return cmd_report(args)
    return 0


# ---------------------------------------------------------------------- analysis
def _f(row, key):
    try:
        return float(row[key])
    except (KeyError, ValueError, TypeError):
        return math.nan


def pareto(rows: list[dict]) -> list[dict]:
    """Runs that no other run beats on both error and wall time (ties kept)."""
    pts = sorted(rows, key=lambda r: (_f(r, "wall_s"), _f(r, "err_mm_rms")))
    front, best = [], math.inf
    for r in pts:
        e = _f(r, "err_mm_rms")
        if e < best:
            front.append(r)
            best = e
    return front


def describe(row: dict) -> str:
    """The settings of a row that differ from the defaults, in --set form."""
    diff = []
    for k, v in BASE.items():
        raw = row.get(k, "")
        same = str(v) == raw
        try:
            same = same or float(raw) == float(v)
        except ValueError:
            pass
        if not same:
            diff.append(f"{k}={raw}")
    return ", ".join(diff) or "defaults"


def convergence(rows: list[dict], series: dict) -> dict:
    """Observed order in l0: self-convergence of Z(T) on halving l0 (Richardson) and the slope
    of the error against Martin & Moyce, over the resolution runs at the default settings."""
    res_rows = {float(r["l0"]): r for r in rows
                if r["group"] in ("base", "resolution") and r["status"] == "ok" and r["id"] in series}
    out = {"triplets": [], "fit_vs_mm": None}
    window = (T_GRID >= 0.4) & (T_GRID <= 3.1)

    def z(l0):
        return np.array([np.nan if v is None else v for v in series[res_rows[l0]["id"]]["Z"]])

    for h in sorted(res_rows, reverse=True):
        h2, h4 = h / 2, h / 4
        k2 = next((x for x in res_rows if abs(x - h2) < 1e-9), None)
        k4 = next((x for x in res_rows if abs(x - h4) < 1e-9), None)
        if k2 is None or k4 is None:
            continue
        zh, z2, z4 = z(h), z(k2), z(k4)
        d1 = float(np.sqrt(np.nanmean(((zh - z2) / z2)[window] ** 2)))
        d2 = float(np.sqrt(np.nanmean(((z2 - z4) / z4)[window] ** 2)))
        p = math.log(d1 / d2, 2) if d1 > 0 and d2 > 0 else math.nan
        # Richardson-extrapolated front and its error against the experiment
        ext = z4 + (z4 - z2) / (2 ** p - 1) if math.isfinite(p) and p > 0.05 else z4
        mm = C.martin_moyce_front()
        keep = mm["Z"] < C.DAM_TANK / C.DAM_A
        ze = np.interp(mm["T"][keep], T_GRID, ext)
        err_ext = float(np.sqrt(np.mean(((ze - mm["Z"][keep]) / mm["Z"][keep]) ** 2)))
        out["triplets"].append({"l0": [h, k2, k4], "diff_coarse": d1, "diff_fine": d2, "order": p,
                                "err_mm_rms_extrapolated": err_ext})
    pts = sorted((l0, _f(r, "err_mm_rms")) for l0, r in res_rows.items() if math.isfinite(_f(r, "err_mm_rms")))
    if len(pts) >= 3:
        x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
        out["fit_vs_mm"] = {"order": float(np.polyfit(x, y, 1)[0]), "points": pts}
    return out


def _z(series: dict, ident: str) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in series[ident]["Z"]], dtype=np.float64)


def reference_front(rows: list[dict], series: dict):
    """The model's converged front Z(T), estimated by Richardson extrapolation from the three
    finest default-setting runs l0, 2 l0, 4 l0 (order p measured from them; the finest run if
    there is no such triplet). Returns (Z on T_GRID, description)."""
    res_rows = {float(r["l0"]): r for r in rows
                if r["group"] in ("base", "resolution") and r["status"] == "ok" and r["id"] in series}
    if not res_rows:
        return None, None
    for h in sorted(res_rows):
        k2 = next((x for x in res_rows if abs(x - 2 * h) < 1e-9), None)
        k4 = next((x for x in res_rows if abs(x - 4 * h) < 1e-9), None)
        if k2 is None or k4 is None:
            continue
        z1, z2, z4 = _z(series, res_rows[h]["id"]), _z(series, res_rows[k2]["id"]), _z(series, res_rows[k4]["id"])
        window = (T_GRID >= 0.4) & (T_GRID <= 3.1)
        d_fine = np.sqrt(np.nanmean(((z2 - z1) / z1)[window] ** 2))
        d_coarse = np.sqrt(np.nanmean(((z4 - z2) / z2)[window] ** 2))
        p = math.log(d_coarse / d_fine, 2)
        if p > 0.3:
            return z1 + (z1 - z2) / (2 ** p - 1), (f"Richardson extrapolation from l0 = {h:g} / {k2:g} / "
                                                   f"{k4:g} m (p = {p:.2f})")
        break
    h = min(res_rows)
    return _z(series, res_rows[h]["id"]), f"finest run l0 = {h:g} m"


def add_numerical_error(rows: list[dict], series: dict) -> str | None:
    """``err_num``: RMS relative distance of Z(T), T in [0.4, 3.1], from the model's converged
    front (``reference_front``): the discretisation error, independent of the experiment, so an
    agreement with the experiment by cancellation of errors shows up. Also ``delay_T`` and
    ``err_delayed``: the constant delay of the run that fits Martin & Moyce best, and the RMS
    error after it (a diagnostic for the finite gate release, not a setting). Returns the
    reference's description."""
    z_ref, what = reference_front(rows, series)
    mm = C.martin_moyce_front()
    keep = mm["Z"] < C.DAM_TANK / C.DAM_A
    window = (T_GRID >= 0.4) & (T_GRID <= 3.1)
    for r in rows:
        r["err_num"] = r["delay_T"] = r["err_delayed"] = ""
        if r["status"] != "ok" or r["id"] not in series or z_ref is None:
            continue
        z = _z(series, r["id"])
        d = ((z - z_ref) / z_ref)[window]
        r["err_num"] = f"{float(np.sqrt(np.nanmean(d ** 2))):.6g}"
        good = np.isfinite(z)
        best = C._best_delay(T_GRID[good], z[good], mm["T"][keep], mm["Z"][keep])
        r["delay_T"] = f"{best['best_delay_T']:.3g}"
        r["err_delayed"] = f"{best['front_mm_rms_delayed']:.6g}"
    return what


def classify(row: dict) -> str:
    """Short reason for a run that did not finish, from the engine's message."""
    import re

    cause = row.get("cause", "")
    if row["status"] == "aborted":
        return "wall-time budget spent"
    if "Courant number" in cause:
        return "time step: Courant > 1 in one step (adaptive dt lags the acceleration)"
    if "runaway velocity" in cause:
        return "pressure blow-up (runaway velocity)"
    if "left the domain" in cause:
        m = re.search(r"at \(([-0-9.e]+), ([-0-9.e]+)", cause)
        box = re.search(r"-> \(([-0-9.e]+), ([-0-9.e]+)\)", cause)
        if m:
            x, y = float(m.group(1)), float(m.group(2))
            top = 0.45  # scenarios/dambreak.py tank height
            y_max = float(box.group(2)) if box else math.inf
            if y >= y_max - 0.02:
                return (f"spurious jet (a particle reaches the domain top y = {y:.3g} m at x = {x:.3g} m, "
                        f"{y - top:.2g} m above the walls)")
            if y > top:
                return (f"splash over the wall (a particle leaves at x = {x:.3g}, y = {y:.3g} m, above "
                        f"the {top} m walls)")
            return f"wall penetration (a particle passes the wall at x = {x:.3g}, y = {y:.3g} m)"
        return "particle left the domain"
    if "non-finite" in cause:
        return "NaN / inf"
    if "PPE did not converge" in cause:
        return "PPE did not converge"
    return cause[:80]


def stability_flags(rows: list[dict]) -> dict:
    """id -> note, for runs whose settings include a variant that failed in the ``stability``
    group (run on to t = 1 s): 'exclude' for a blow-up, a wall penetration or a spurious jet,
    'note' for a splash over the open tank's wall (the run stops there; not a failure of the
    method)."""
    grid_changes = {g["id"]: g["changes"] for g in grid()}
    patterns = []
    for r in rows:
        if r["group"] == "stability" and r["status"] != "ok" and r["id"] in grid_changes:
            why = classify(r)
            patterns.append((grid_changes[r["id"]], "note" if why.startswith("splash over") else "exclude",
                             f"{r['id']}: {why} at t = {_f(r, 't_reached'):.2f} s"))
    flags = {}
    for r in rows:
        ch = grid_changes.get(r["id"], {})
        for pat, kind, text in patterns:
            if all(k in ch and ch[k] == v for k, v in pat.items()) and (pat or not ch):
                prev = flags.get(r["id"])
                if prev is None or (kind == "exclude" and prev[0] == "note"):
                    flags[r["id"]] = (kind, text)
    return flags


def recommendations(rows: list[dict], targets=(0.10, 0.05, 0.02), key="err_mm_rms") -> list[dict]:
    """For each error target, the cheapest (wall time) finished run whose ``key`` meets it,
    leaving out settings whose variant broke after the impact in the stability group."""
    flags = stability_flags(rows)
    ok = [r for r in rows if r["status"] == "ok" and math.isfinite(_f(r, key))
          and r["group"] != "stability" and flags.get(r["id"], ("",))[0] != "exclude"]
    out = []
    for tgt in targets:
        meets = [r for r in ok if _f(r, key) <= tgt]
        if meets:
            r = min(meets, key=lambda r: _f(r, "wall_s"))
            out.append({"target": tgt, "met": True, "id": r["id"], "settings": describe(r),
                        "note": flags.get(r["id"], ("", ""))[1],
                        "err": _f(r, "err_mm_rms"), "err_ko": _f(r, "err_ko_rms"),
                        "err_num": _f(r, "err_num"), "wall_s": _f(r, "wall_s"),
                        "particles": int(r["particles"]), "steps": int(r["steps"]),
                        "psps": _f(r, "particle_steps_per_s"), "ppe_it": _f(r, "ppe_it_mean")})
        else:
            r = min(ok, key=lambda r: _f(r, key)) if ok else None
            out.append({"target": tgt, "met": False, "best_id": r["id"] if r else None,
                        "best_settings": describe(r) if r else None,
                        "best_err": _f(r, key) if r else math.nan,
                        "best_wall_s": _f(r, "wall_s") if r else math.nan})
    return out


def cmd_report(args) -> int:
    rows = read_csv(args.csv)
    if not rows:
        print(f"no rows in {args.csv}: run `sweep.py run` first", file=sys.stderr)
        return 1
    spath = series_path(args.csv)
    series = json.loads(spath.read_text()) if spath.exists() else {}
    main_rows = [r for r in rows if r["group"] != "stability"]
    ok = [r for r in main_rows if r["status"] == "ok" and math.isfinite(_f(r, "err_mm_rms"))]
    ref_what = add_numerical_error(rows, series)
    front = pareto(ok)
    conv = convergence(rows, series)
    conv["numerical_reference"] = ref_what
    num_recs = recommendations(rows, key="err_num")
    recs = recommendations(rows)
    broken = [r for r in rows if r["status"] != "ok"]
    summary = {"runs": len(rows), "ok": sum(r["status"] == "ok" for r in rows),
               "not_ok": len(broken), "pareto": [r["id"] for r in front],
               "convergence": conv, "recommendations": recs,
               "recommendations_numerical": num_recs,
               "breakage": [{"id": r["id"], "status": r["status"], "t_reached": _f(r, "t_reached"),
                             "why": classify(r), "cause": r["cause"]} for r in broken],
               "runs_table": [{k: r.get(k, "") for k in FIELDS + ["err_num", "delay_T", "err_delayed"]}
                              for r in rows]}
    SUMMARY.write_text(json.dumps(summary, indent=1, default=float))
    md = markdown(rows, front, conv, recs, broken, num_recs)
    REPORT.write_text(md)
    plot_pareto(main_rows, front, IMG / "sweep_pareto.png")
    plot_convergence(rows, series, conv, IMG / "sweep_convergence.png")
    print(md)
    print(f"wrote {SUMMARY}, {REPORT}, {IMG / 'sweep_pareto.png'}, {IMG / 'sweep_convergence.png'}")
    return 0


def markdown(rows, front, conv, recs, broken, num_recs) -> str:
    L = []

    def rec_table(recs, what):
        L.append(f"| for a {what} of about | cheapest run that meets it (changes from the defaults) "
                 "| front error vs M&M / K&O | discretisation error | cost: wall s (particles x steps, "
                 "PPE it./step) |")
        L.append("| --- | --- | --- | --- | --- |")
        for r in recs:
            if r["met"]:
                num = f"{100 * r['err_num']:.1f} %" if math.isfinite(r["err_num"]) else "-"
                note = f" (after the impact: {r['note']})" if r.get("note") else ""
                L.append(f"| {100 * r['target']:.0f} % | `{r['settings']}`{note} | {100 * r['err']:.1f} % / "
                         f"{100 * r['err_ko']:.1f} % | {num} | {r['wall_s']:.1f} s ({r['particles']} x "
                         f"{r['steps']}, {r['ppe_it']:.0f}) |")
            else:
                L.append(f"| {100 * r['target']:.0f} % | not reached by any run; the closest is "
                         f"`{r['best_settings']}` at {100 * r['best_err']:.1f} % | | | "
                         f"{r['best_wall_s']:.1f} s |")
        L.append("")

    excluded = sorted(k for k, v in stability_flags(rows).items() if v[0] == "exclude")
    if excluded:
        L.append("Settings left out of the recommendations because their variant broke after the "
                 "impact (stability group): " + ", ".join(f"`{k}`" for k in excluded) + ".\n")
    L.append("**Recommendations against the experiment** (2D dam break to the far-wall impact, CPU; "
             "error = RMS relative surge-front error vs Martin & Moyce n^2 = 2):\n")
    rec_table(recs, "front error vs Martin & Moyce")
    L.append(f"**Recommendations against the converged model** (discretisation error = RMS relative "
             f"distance of Z(T) from the {conv.get('numerical_reference')}):\n")
    rec_table(num_recs, "discretisation error")
    L.append("**Convergence in l0** (default settings otherwise):\n")
    L.append("| l0 triplet (m) | RMS rel. change of Z(T) coarse -> mid | mid -> fine | observed "
             "order p | Richardson-extrapolated front: error vs M&M |")
    L.append("| --- | --- | --- | --- | --- |")
    for t in conv["triplets"]:
        L.append(f"| {' / '.join(f'{x:g}' for x in t['l0'])} | {100 * t['diff_coarse']:.2f} % | "
                 f"{100 * t['diff_fine']:.2f} % | {t['order']:.2f} | {100 * t['err_mm_rms_extrapolated']:.1f} % |")
    if conv["fit_vs_mm"]:
        f = conv["fit_vs_mm"]
        L.append(f"\nSlope of log(error vs M&M) against log(l0) over {len(f['points'])} resolutions: "
                 f"{f['order']:.2f} (negative: the error against the experiment grows as l0 shrinks).")
    L.append("")
    L.append("**All runs** (bold: on the Pareto front of front error vs M&M against wall time; "
             "'delayed': RMS error after the best constant delay dT of the run, a diagnostic for "
             "the finite gate release):\n")
    L.append("| id | group | status | front err M&M | K&O | H err | discretisation err | delayed "
             "(dT) | Z(T=1) | particles | steps | wall s | particle-steps/s | PPE it. mean | "
             "max Courant |")
    L.append("|" + " --- |" * 15)
    ids = {r["id"] for r in front}
    for r in rows:
        e = (lambda k: f"{100 * _f(r, k):.1f} %" if math.isfinite(_f(r, k)) else "-")
        name = f"**{r['id']}**" if r["id"] in ids else r["id"]
        status = r["status"] if r["status"] == "ok" else f"{r['status']} at t = {_f(r, 't_reached'):.3f} s"
        delayed = f"{e('err_delayed')} ({r['delay_T']})" if r.get("delay_T") else "-"
        L.append(f"| {name} | {r['group']} | {status} | {e('err_mm_rms')} | {e('err_ko_rms')} | "
                 f"{e('err_h_rms')} | {e('err_num')} | {delayed} | {r['Z_T1'][:5] or '-'} | "
                 f"{r['particles']} | {r['steps']} | {_f(r, 'wall_s'):.1f} | "
                 f"{_f(r, 'particle_steps_per_s'):.3g} | {r['ppe_it_mean']} | {r['max_courant']} |")
    if broken:
        L.append("\n**Where it breaks:**\n")
        L.append("| id | status | t (s) | why | engine message |")
        L.append("| --- | --- | --- | --- | --- |")
        for r in broken:
            msg = r["cause"].split("; likely cause")[0][:200]
            L.append(f"| {r['id']} | {r['status']} | {_f(r, 't_reached'):.3f} | {classify(r)} | {msg} |")
    return "\n".join(L) + "\n"


GROUP_STYLE = {"base": ("k", "*"), "resolution": ("C0", "o"), "courant": ("C1", "s"),
               "radius": ("C2", "^"), "kernel": ("C3", "v"), "tolerance": ("C4", "D"),
               "solver": ("C5", "P"), "source": ("C6", "X"), "combined": ("C7", "h"),
               "stability": ("C8", "p")}


def plot_pareto(rows, front, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, axn) = plt.subplots(1, 2, figsize=(15, 6), gridspec_kw={"width_ratios": [3, 2]})
    ok = [r for r in rows if math.isfinite(_f(r, "err_mm_rms"))]
    bad = [r for r in rows if not math.isfinite(_f(r, "err_mm_rms"))]
    for g, (c, mk) in GROUP_STYLE.items():
        sel = [r for r in ok if r["group"] == g]
        if sel:
            ax.scatter([_f(r, "wall_s") for r in sel], [100 * _f(r, "err_mm_rms") for r in sel],
                       color=c, marker=mk, s=40, label=g, zorder=3)
    if front:
        xs = [_f(r, "wall_s") for r in front]
        ys = [100 * _f(r, "err_mm_rms") for r in front]
        ax.step(xs, ys, where="post", color="k", lw=1, zorder=2, label="Pareto front")
        for r, x, y in zip(front, xs, ys):
            ax.annotate(r["id"], (x, y), fontsize=6, xytext=(4, 3), textcoords="offset points")
    top = max([100 * _f(r, "err_mm_rms") for r in ok] + [10]) * 1.1
    for r in bad:
        x = max(_f(r, "wall_s"), 0.05)
        ax.scatter([x], [top], marker="x", color="C3", zorder=3)
        ax.annotate(f"{r['id']}: {r['status']} at t = {_f(r, 't_reached'):.2f} s", (x, top),
                    fontsize=6, rotation=90, xytext=(-2, 5), textcoords="offset points",
                    va="bottom", ha="center")
    for t in (2, 5, 10):
        ax.axhline(t, color="0.7", lw=0.7, ls="--")
    ax.set_xscale("log")
    ax.set(xlabel="wall time to the far-wall impact [s] (CPU, stepping only)",
           ylabel="surge-front RMS relative error vs Martin & Moyce [%]",
           title="2D dam break: error vs Martin & Moyce against cost (x: did not finish)")
    ax.set_ylim(0, top * 1.55)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    num = [r for r in ok if math.isfinite(_f(r, "err_num")) and _f(r, "err_num") > 0]
    for g, (c, mk) in GROUP_STYLE.items():
        sel = [r for r in num if r["group"] == g]
        if sel:
            axn.scatter([_f(r, "wall_s") for r in sel], [100 * _f(r, "err_num") for r in sel],
                        color=c, marker=mk, s=30, label=g)
    nfront = pareto([{**r, "err_mm_rms": r["err_num"]} for r in num])
    if nfront:
        axn.step([_f(r, "wall_s") for r in nfront], [100 * _f(r, "err_num") for r in nfront],
                 where="post", color="k", lw=1)
        for r in nfront:
            axn.annotate(r["id"], (_f(r, "wall_s"), 100 * _f(r, "err_num")), fontsize=6,
                         xytext=(4, 3), textcoords="offset points")
    axn.set_xscale("log")
    axn.set_yscale("log")
    axn.set(xlabel="wall time [s]", ylabel="discretisation error of Z(T) [%]",
            title="distance from the converged model (Richardson, l0 -> 0), Pareto front")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_convergence(rows, series, conv, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    res_rows = sorted([r for r in rows if r["group"] in ("base", "resolution") and r["status"] == "ok"
                       and r["id"] in series], key=lambda r: -float(r["l0"]))
    mm = C.martin_moyce_front()
    cmap = plt.get_cmap("viridis")
    for k, r in enumerate(res_rows):
        z = np.array([np.nan if v is None else v for v in series[r["id"]]["Z"]])
        ax1.plot(T_GRID, z, color=cmap(k / max(1, len(res_rows) - 1)), lw=1,
                 label=f"l0 = {float(r['l0']):g} m ({r['particles']} particles)")
    ax1.plot(mm["T"], mm["Z"], "o", mfc="none", color="k", label="Martin & Moyce, $n^2=2$")
    ax1.set(xlabel=r"$T = t\sqrt{2g/a}$", ylabel=r"$Z = x_{front}/a$", xlim=(0, 3.4), ylim=(1, 4.2),
            title="surge front at each resolution")
    ax1.legend(fontsize=7)
    l0s = np.array([float(r["l0"]) for r in res_rows])
    ax2.loglog(l0s, [100 * _f(r, "err_mm_rms") for r in res_rows], "o-", label="front error vs Martin & Moyce")
    ax2.loglog(l0s, [100 * _f(r, "err_ko_rms") for r in res_rows], "s-", label="front error vs Koshizuka & Oka")
    ax2.loglog(l0s, [100 * _f(r, "err_num") for r in res_rows], "D-", color="k",
               label="discretisation error (vs Richardson l0 -> 0)")
    for t in conv["triplets"]:
        ax2.loglog(t["l0"][:2], [100 * t["diff_coarse"], 100 * t["diff_fine"]], "^:", color="0.5", lw=0.8)
    ax2.plot([], [], "^:", color="0.5", label="RMS change of Z(T) from l0 to l0/2")
    ref = l0s[l0s <= 0.0101]
    if ref.size:
        ax2.loglog(ref, 100 * 0.04 * ref / ref.max(), "--", color="0.7", lw=0.8, label="slope 1")
    ax2.set_xticks(l0s)
    ax2.set_xticklabels([f"{x:g}" for x in l0s], rotation=45, fontsize=7)
    ax2.minorticks_off()
    ax2.set(xlabel="l0 [m]", ylabel="RMS relative [%]", title="error against data, and convergence in l0")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("command", choices=("list", "run", "report"))
    p.add_argument("--only", nargs="*", help="run only these ids")
    p.add_argument("--rerun", action="store_true", help="run ids already in the CSV again (appends)")
    p.add_argument("--device", default="cpu")
    p.add_argument("--csv", type=Path, default=CSV)
    p.add_argument("--max-wall", type=float, default=1200.0,
                   help="stop a run after this many seconds of stepping (status aborted)")
    p.add_argument("--no-report", action="store_true")
    args = p.parse_args(argv)
    if args.command == "list":
        for s in grid():
            print(f"{s['id']:<44} {s['group']:<11} {' '.join(overrides(s['changes']))}"
                  + (f"  (to t = {s['t_end']} s)" if s["t_end"] else ""))
        print(f"{len(grid())} settings")
        return 0
    if args.command == "run":
        return cmd_run(args)
    return cmd_report(args)


if __name__ == "__main__":
    sys.exit(main())
