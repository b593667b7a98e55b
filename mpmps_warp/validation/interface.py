"""Validation cases of the interface terms (issue 12): surface tension and bed roughness.

- ``laplace-<d>d-<model>`` (scenarios/droplet.py, ``shape="circle"``): a static droplet of
  radius R = 0.25 m in gas, no gravity. The Laplace jump dp = p_in - p_out against
  (d - 1) sigma / R_eff (R_eff of the painted particles' volume, N l0^d = pi R^2 or 4/3 pi R^3),
  p_in the mean pressure of the liquid within R/2 of the centre, p_out that of the gas between
  1.5 R and 0.45 m; time-averaged over the second half of the run (``dp_rel``, target 5 %),
  with its step-to-step spread (``dp_std``). Spurious currents: the largest fluid speed,
  averaged over that window (``u_spurious``) and its maximum, and Ca = mu_l u / sigma. The
  potential model holds a cohesive pressure besides the Laplace jump: the flat surface's
  ``p_cohesion`` (the pair forces across a plane per area on the ideal lattice) is reported and
  ``dp_rel_net`` = (dp - p_cohesion) / exact - 1.
- ``droplet-<d>d-<model>`` (``shape="square"``): the square relaxing to a circle: circularity,
  the Laplace jump and the spurious currents over the last fifth of the run.
- ``hysing<case>-2d`` (scenarios/rising_bubble.py): centre of mass y_c, rise velocity V and
  circularity c of the bubble against Hysing et al. (2009): y_c(t = 3), V_max and c_min with
  their times, relative errors (targets for case 1: 1 %, 3 %, 2 %).
- ``dambreak-rough-2d`` (scenarios/dambreak_rough.py): the dry-bed dam break's front and column
  height against Martin & Moyce (cases.dambreak); the grain diameter is
  ``--set phases.2.grain_diameter=d``.

    python -m mpmps_warp.validation.interface laplace-2d-csf --set numerics.l0=0.0125
    python -m mpmps_warp.validation.interface hysing1-2d --param l0=0.025 --out results
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

from .cases import CaseResult, _Sampler, _summary, dambreak, load, run_case
from .references import data_file

REFERENCE = "hysing_2009_rising_bubble_reference.csv"
SERIES = {1: "hysing_2009_case1_series_digitized.csv"}  # the reference curves, digitized
EARLY, LATE = 0.8, 1.0  # s: V against the curve before EARLY and from LATE on (metrics)
RADIUS, BOX = 0.25, 1.0  # m, the static droplet of scenarios/droplet.py


def hysing_reference(case: int) -> dict:
    """{quantity: value} of the TP2D reference values of test case ``case``."""
    lines = [ln for ln in data_file(REFERENCE).read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    return {r["quantity"]: float(r["value"]) for r in csv.DictReader(lines)
            if r["case"] == str(case)}


def hysing_series(case: int) -> dict:
    """{"y_c": (t, value), "V": (t, value)} of the digitized reference curves of test case
    ``case`` (arrays), {} where none are at hand (case 2)."""
    if case not in SERIES:
        return {}
    lines = [ln for ln in data_file(SERIES[case]).read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    return {q: (np.array([float(r["t"]) for r in rows if r["quantity"] == q]),
                np.array([float(r["value"]) for r in rows if r["quantity"] == q]))
            for q in ("y_c", "V")}


def cohesive_pressure(scene) -> float:
    """The potential model's pressure under a flat surface on the ideal lattice (Pa): the
    attraction of the pairs across a plane per unit area, C sum_{k_z > 0} k_z f(r) k_z / |k|
    / l0^(d-1), f(r) = (r - l0)(r_e - r)."""
    from ..geometry import lattice_offsets
    from ..kernels.surface_tension import potential_coefficient

    n, d = scene.numerics, scene.dim
    l0, re = n.l0, n.re_laplacian * n.l0
    c = potential_coefficient(scene.physics.surface_tension, d, l0, n.re_laplacian)
    k = lattice_offsets(d, n.re_laplacian)
    k = k[k[:, -1] > 0]
    r = np.linalg.norm(k, axis=1) * l0
    return float(c * np.sum(k[:, -1] ** 2 * (r - l0) * (re - r) * l0 / r) / l0 ** (d - 1))


# ---------------------------------------------------------------------- droplets
def _droplet_probe(gas: bool, dim: int):
    def probe(sim, info):
        m = sim.model
        x = sim.fluid_positions()[:, :dim]
        p = sim.state.pressure.numpy()[: m.n_fluid].astype(np.float64)
        v = sim.state.velocities.numpy()[: m.n_fluid].astype(np.float64)
        c = x[m.liquid].mean(axis=0)
        r = np.linalg.norm(x - c, axis=1)
        p_in = p[m.liquid & (r < 0.5 * RADIUS)].mean()
        outside = ~m.liquid & (r > 1.5 * RADIUS) & (r < 0.45 * BOX)
        p_out = p[outside].mean() if gas and outside.any() else 0.0
        speed = np.sqrt((v ** 2).sum(axis=1))
        return (info.time, p_in - p_out, speed.max(), speed[m.liquid].max())
    return probe


def droplet(dim: int = 2, model: str = "csf", shape: str = "circle", overrides=(), params=(),
            device="cpu", t_end: float | None = None, max_wall=None, observers=()) -> CaseResult:
    """Static droplet (``shape="circle"``) or a square relaxing: Laplace jump and currents."""
    from ..probes import circularity

    scene = load("droplet", dim, (f"numerics.surface_tension_model={model}",) + tuple(overrides),
                 params=(f"shape={shape!r}",) + tuple(params))
    gas = scene.has_gas
    base = _droplet_probe(gas, dim)
    every = max(1, int(round(0.02 * scene.t_end / scene.numerics.l0)))

    def probe(sim, info):
        row = base(sim, info)
        circ = math.nan
        if dim == 2 and (sim.stats.steps % every == 0):
            circ = circularity(sim.liquid_positions(), sim.model.l0)
        return row + (circ,)

    sampler = _Sampler(probe)
    kind = "laplace" if shape == "circle" else "droplet"
    res, sim = run_case(f"{kind}-{dim}d-{model}", scene, t_end or scene.t_end, device,
                        [sampler, *observers], max_wall,
                        {"dim": dim, "model": model, "shape": shape,
                         "overrides": list(overrides), "params": list(params)})
    s = np.array(sampler.rows, dtype=np.float64).reshape(-1, 5)
    if not len(s) or sim is None:
        return res
    _droplet_metrics(res, scene, sim, s, kind)
    return res


def _droplet_metrics(res: CaseResult, scene, sim, s: np.ndarray, kind: str) -> None:
    m, dim, l0 = sim.model, scene.dim, scene.numerics.l0
    sigma = scene.physics.surface_tension
    n_liquid = int(m.liquid.sum())
    r_eff = (math.sqrt(n_liquid * l0 ** 2 / math.pi) if dim == 2
             else (3.0 * n_liquid * l0 ** 3 / (4.0 * math.pi)) ** (1.0 / 3.0))
    exact = (dim - 1) * sigma / r_eff
    t = s[:, 0]
    window = t >= (0.5 if kind == "laplace" else 0.8) * t[-1]
    dp = s[window, 1]
    mu = scene.phase("liquid").density * scene.phase("liquid").kinematic_viscosity
    met = {"dp_exact": exact, "R_eff": r_eff, "dp_mean": float(dp.mean()),
           "dp_rel": float(dp.mean() / exact - 1.0), "dp_std": float(dp.std() / exact),
           "u_spurious": float(s[window, 2].mean()), "u_spurious_max": float(s[window, 2].max()),
           "u_spurious_liquid": float(s[window, 3].mean()),
           "capillary_number": float(mu * s[window, 2].mean() / sigma),
           "window_s": [float(t[window][0]), float(t[-1])], "l0": l0, "R_over_l0": r_eff / l0}
    if scene.numerics.surface_tension_model == "potential":
        met["p_cohesion"] = cohesive_pressure(scene)
        met["dp_rel_net"] = float((dp.mean() - met["p_cohesion"]) / exact - 1.0)
    circ = s[:, 4]
    if np.isfinite(circ).any():
        met["circularity_end"] = float(circ[np.isfinite(circ)][-1])
        met["circularity_start"] = float(circ[np.isfinite(circ)][0])
    res.metrics = met
    res.series = {"t": t, "dp": s[:, 1] / exact, "u_max": s[:, 2], "circularity": circ}


# ---------------------------------------------------------------------- rising bubble
def rising_bubble(case: int = 1, overrides=(), params=(), device="cpu", t_end=None,
                  max_wall=None, observers=(), sample_dt: float = 0.01) -> CaseResult:
    """Hysing et al. (2009) test case ``case``: y_c, V and circularity of the bubble."""
    from ..probes import circularity

    scene = load("rising_bubble", None, overrides, params=(f"case={case}",) + tuple(params))
    nxt = [0.0]

    def probe(sim, info):
        m = sim.model
        x = sim.fluid_positions()
        v = sim.state.velocities.numpy()[: m.n_fluid]
        b = ~m.liquid
        circ = math.nan
        if info.time >= nxt[0] - 1e-12:
            circ = circularity(x[b], m.l0)
            nxt[0] += sample_dt
        speed = np.sqrt((v.astype(np.float64) ** 2).sum(axis=1)).max()
        return (info.time, x[b, 1].mean(), float(v[b, 1].mean()), circ, speed)

    sampler = _Sampler(probe)
    res, sim = run_case(f"hysing{case}-2d", scene, t_end or scene.t_end, device,
                        [sampler, *observers], max_wall,
                        {"case": case, "overrides": list(overrides), "params": list(params),
                         "l0": scene.numerics.l0})
    s = np.array(sampler.rows, dtype=np.float64).reshape(-1, 5)
    if len(s):
        _bubble_metrics(res, case, scene, s)
    return res


def _bubble_metrics(res: CaseResult, case: int, scene, s: np.ndarray) -> None:
    ref = hysing_reference(case)
    t, yc, vc, circ = s[:, 0], s[:, 1], s[:, 2], s[:, 3]
    ok = np.isfinite(circ)
    # V is noisy step to step: its maximum is taken on the mean over 0.05 s windows
    width = max(1, int(round(0.05 / max(np.median(np.diff(t)), 1e-12)))) if len(t) > 1 else 1
    v_smooth = np.convolve(vc, np.ones(width) / width, mode="same")
    if len(t) > width:  # the ends, where the window is cut, are left out
        v_smooth[: width // 2] = v_smooth[len(t) - width // 2:] = np.nan
    k = int(np.nanargmax(v_smooth))
    m = {"l0": scene.numerics.l0, "t_end": float(t[-1]),
         "V_max": float(v_smooth[k]), "t_V_max": float(t[k]),
         "V_max_raw": float(vc.max()), "u_max_fluid": float(s[:, 4].max())}
    if ok.any():
        j = int(np.argmin(np.where(ok, circ, np.inf)))
        m.update({"c_min": float(circ[j]), "t_c_min": float(t[j]),
                  "c_start": float(circ[ok][0]), "c_end": float(circ[ok][-1])})
    if t[-1] >= 3.0 - 1e-6:
        m["y_c_t3"] = float(np.interp(3.0, t, yc))
    for key in ("y_c_t3", "c_min", "V_max"):
        refkey = key if key in ref else key + "1"  # case 2 has V_max1 and V_max2
        if key in m and refkey in ref:
            m[f"{key}_ref"] = ref[refkey]
            m[f"{key}_rel"] = m[key] / ref[refkey] - 1.0
    curves = hysing_series(case)
    if curves:  # the mean relative V against the reference curve, early and late
        tr, vr = curves["V"]
        inside = (tr >= t[0]) & (tr <= t[-1])
        rel = np.interp(tr[inside], t, np.nan_to_num(v_smooth, nan=0.0)) / vr[inside] - 1.0
        tin = tr[inside]
        for key, sel in (("V_early_rel", tin < EARLY), ("V_late_rel", tin >= LATE)):
            if sel.any():
                m[key] = float(rel[sel].mean())
    res.metrics = m
    res.series = {"t": t, "y_c": yc, "V": vc, "V_smooth": v_smooth, "circularity": circ}
    res.table = [{"ref": f"Hysing {q}", "x": 0.0, "data": m[f"{q}_ref"], "sim": m[q],
                  "rel": m[f"{q}_rel"]} for q in ("y_c_t3", "V_max", "c_min") if f"{q}_rel" in m]


# ---------------------------------------------------------------------- rough bed
def dambreak_rough(overrides=(), **kw) -> CaseResult:
    """The dry-bed dam break on the rough bed (front and column height vs Martin & Moyce)."""
    return dambreak(dim=2, overrides=overrides, scenario="dambreak_rough", **kw)


CASES = {
    "laplace-2d-csf": lambda **kw: droplet(dim=2, model="csf", **kw),
    "laplace-2d-potential": lambda **kw: droplet(dim=2, model="potential", **kw),
    "laplace-3d-csf": lambda **kw: droplet(dim=3, model="csf", **kw),
    "droplet-2d-csf": lambda **kw: droplet(dim=2, model="csf", shape="square", **kw),
    "droplet-2d-potential": lambda **kw: droplet(dim=2, model="potential", shape="square", **kw),
    "hysing1-2d": lambda **kw: rising_bubble(case=1, **kw),
    "hysing2-2d": lambda **kw: rising_bubble(case=2, **kw),
    "dambreak-rough-2d": dambreak_rough,
}


# ---------------------------------------------------------------------- command line
def plot(res: CaseResult, path: Path) -> None:
    """The case's series: dp / exact and the spurious speed (droplets), or y_c, V and the
    circularity against Hysing's reference values (rising bubble)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s, m = res.series, res.metrics
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    if res.case.startswith("hysing"):
        ref = hysing_reference(int(res.case[6]))
        ok = np.isfinite(s["circularity"])
        for ax, key, lab, rk in ((axes[0], "y_c", "centre of mass $y_c$ [m]", "y_c_t3"),
                                 (axes[1], "V_smooth", "rise velocity $V$ [m/s]", "V_max"),
                                 (axes[2], "circularity", "circularity", "c_min")):
            x = np.asarray(s["t"])[ok] if key == "circularity" else s["t"]
            y = np.asarray(s[key])[ok] if key == "circularity" else s[key]
            ax.plot(x, y, "-", color="C0", label="MPS")
            rk = rk if rk in ref else rk + "1"
            tk = {"y_c_t3": 3.0}.get(rk, ref.get("t_" + rk))
            ax.plot([tk], [ref[rk]], "o", mfc="none", color="k", label="Hysing et al. 2009 (TP2D)")
            _reference_curve(ax, int(res.case[6]), {"y_c": "y_c", "V_smooth": "V"}.get(key))
            ax.set(xlabel="t [s]", ylabel=lab)
            ax.legend(fontsize=8)
    else:
        axes[0].plot(s["t"], s["dp"], "-", color="C0", lw=0.8)
        axes[0].axhline(1.0, color="k", ls="--", lw=0.8)
        axes[0].set(xlabel="t [s]", ylabel="$\\Delta p$ / ((d-1) $\\sigma$ / R)")
        axes[1].semilogy(s["t"], s["u_max"], "-", color="C1", lw=0.8)
        axes[1].set(xlabel="t [s]", ylabel="max |u| [m/s] (spurious currents)")
        ok = np.isfinite(np.asarray(s["circularity"]))
        axes[2].plot(np.asarray(s["t"])[ok], np.asarray(s["circularity"])[ok], "-", color="C2")
        axes[2].set(xlabel="t [s]", ylabel="circularity")
    given = res.settings.get("overrides", []) + res.settings.get("params", [])
    fig.suptitle(f"{res.case} ({', '.join(given) or 'defaults'}); {res.particles} particles, "
                 f"{res.steps} steps, {res.wall_time:.0f} s", fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _reference_curve(ax, case: int, quantity: str | None) -> None:
    """The digitized reference curve of ``quantity`` ('y_c' or 'V'), where there is one."""
    curves = hysing_series(case)
    if quantity in curves:
        ax.plot(*curves[quantity], "s", ms=4, mfc="none", color="0.4",
                label="Hysing et al. 2009, curve (digitized)")


def _cause(rec: dict) -> str:
    """The failure of a record in a few words, fit for a table cell."""
    return rec["cause"].split(":")[1].split(";")[0].strip().replace("|", "")


def _records(folder: Path) -> list[dict]:
    out = []
    for f in sorted(folder.glob("interface_*.json")):
        rec = json.loads(f.read_text())
        rec["tag"] = f.stem.split("_", 2)[2] if f.stem.count("_") >= 2 else ""
        out.append(rec)
    return out


def _fmt(v, pct=False):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{100 * v:+.1f} %" if pct else (f"{v:.4g}" if isinstance(v, float) else str(v))


def report(folder: Path, img: Path) -> str:
    """Markdown tables of the records in ``folder`` and the combined plots (Hysing cases over
    resolutions, rough-bed fronts) in ``img``."""
    recs = _records(folder)
    lines = ["| case | l0 | R/l0 | dp/exact - 1 | step spread | max u gas+liquid / liquid [m/s] | "
             "Ca | net of cohesion | circularity start / end | steps | wall s |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in recs:
        if r["case"].startswith(("laplace", "droplet")):
            m = r["metrics"]
            lines.append(" | ".join(["", r["case"], _fmt(m.get("l0")), _fmt(m.get("R_over_l0")),
                         _fmt(m.get("dp_rel"), True), _fmt(m.get("dp_std"), True),
                         f"{m.get('u_spurious', math.nan):.2g} / "
                         f"{m.get('u_spurious_liquid', math.nan):.2g}",
                         _fmt(m.get("capillary_number")), _fmt(m.get("dp_rel_net"), True),
                         f"{_fmt(m.get('circularity_start'))} / {_fmt(m.get('circularity_end'))}",
                         str(r["steps"]), f"{r['wall_time']:.0f}", ""]).strip())
    lines += ["", "| case | l0 | y_c(3) (rel) | V_max (rel) | t(V_max) | c_min (rel) | t(c_min) "
              "| particles | steps | wall s |", "| --- | --- | --- | --- | --- | --- | --- | --- "
              "| --- | --- |"]
    bubbles = [r for r in recs if r["case"].startswith("hysing")]
    for r in sorted(bubbles, key=lambda r: (r["case"], -r["metrics"].get("l0", 0))):
        m = r["metrics"]
        if r["status"] != "ok":
            lines.append(f"| {r['case']} | {_fmt(m.get('l0'))} | {r['status']} at t = "
                         f"{r['t_reached']:.3f} s ({_cause(r)})"
                         f" | | | | | {r['particles']} | {r['steps']} | {r['wall_time']:.0f} |")
            continue
        cells = [f"{_fmt(m.get(q))} ({_fmt(m.get(q + '_rel'), True)})" for q in ("y_c_t3", "V_max")]
        lines.append(" | ".join(["", r["case"], _fmt(m.get("l0")), *cells, _fmt(m.get("t_V_max")),
                                 f"{_fmt(m.get('c_min'))} ({_fmt(m.get('c_min_rel'), True)})",
                                 _fmt(m.get("t_c_min")), str(r["particles"]), str(r["steps"]),
                                 f"{r['wall_time']:.0f}", ""]).strip())
    lines += ["", "| grain d [m] | l0 [m] | Z(T=1) vs M&M | Z(T=2) | Z(T=3) | front RMS vs M&M | "
              "best delay dT | H RMS | steps |", "| --- | --- | --- | --- | --- | --- | --- | --- "
              "| --- |"]
    for r in sorted(_rough(recs), key=lambda r: (r["l0"], r["d"])):
        m = r["metrics"]
        cells = [f"{m[f'Z_at_T{T}']:.3f} ({_fmt(m[f'front_mm_rel_at_T{T}'], True)})"
                 for T in (1, 2, 3)]
        lines.append(" | ".join(["", f"{r['d']:g}", f"{r['l0']:g}", *cells,
                                 f"{100 * m['front_mm_rms']:.1f} %", f"{m['best_delay_T']:.2f}",
                                 f"{100 * m['height_mm_rms']:.1f} %", str(r["steps"]), ""]).strip())
    _report_plots(recs, img)
    return "\n".join(lines)


def _rough(recs: list[dict]) -> list[dict]:
    """The rough-bed dam breaks, with their grain diameter ``d`` and ``l0`` from the overrides
    (defaults of scenarios/dambreak_rough.py otherwise)."""
    out = []
    for r in recs:
        if r["case"] != "dambreak-rough-2d":
            continue
        given = dict(o.split("=", 1) for o in r["settings"].get("overrides", []))
        r["d"] = float(given.get("phases.2.grain_diameter", 0.002))
        r["l0"] = float(given.get("numerics.l0", 0.01))
        out.append(r)
    return out


def _rough_plot(recs: list[dict], img: Path, plt) -> None:
    from .references import martin_moyce_front

    runs = _rough(recs)
    if not runs:
        return
    mm = martin_moyce_front()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, l0 in zip(axes, sorted({r["l0"] for r in runs}, reverse=True)):
        for r in sorted((r for r in runs if r["l0"] == l0), key=lambda r: r["d"]):
            ax.plot(r["series"]["T"], r["series"]["Z"], label=f"d = {1000 * r['d']:g} mm")
        ax.plot(mm["T"], mm["Z"], "o", mfc="none", color="k", label="Martin & Moyce 1952")
        ax.set(xlim=(0, 3.4), ylim=(1, 4), xlabel="T = t sqrt(2g/a)", ylabel="Z = x / a",
               title=f"rough-bed dam break, l0 = {l0:g} m")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(img / "interface_dambreak-rough-2d_fronts.png", dpi=100)
    plt.close(fig)


def _report_plots(recs: list[dict], img: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    img.mkdir(parents=True, exist_ok=True)
    for case in sorted({r["case"] for r in recs
                        if r["case"].startswith("hysing") and r["status"] == "ok"}):
        ref = hysing_reference(int(case[6]))
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
        runs = sorted((r for r in recs if r["case"] == case and r["status"] == "ok"),
                      key=lambda r: -r["metrics"]["l0"])
        for r in runs:
            s, lab = r["series"], f"l0 = 1/{1 / r['metrics']['l0']:.0f}"
            c = np.asarray(s["circularity"], dtype=float)
            axes[0].plot(s["t"], s["y_c"], label=lab)
            axes[1].plot(s["t"], s["V_smooth"], label=lab)
            axes[2].plot(np.asarray(s["t"])[np.isfinite(c)], c[np.isfinite(c)], label=lab)
        v = "V_max" if "V_max" in ref else "V_max1"
        for ax, (t, y, lab), q in zip(axes, ((3.0, ref["y_c_t3"], "$y_c$ [m]"),
                                             (ref["t_" + v], ref[v], "rise velocity [m/s]"),
                                             (ref["t_c_min"], ref["c_min"], "circularity")),
                                      ("y_c", "V", None)):
            ax.plot([t], [y], "o", mfc="none", color="k", ms=8, label="Hysing et al. 2009 (TP2D)")
            _reference_curve(ax, int(case[6]), q)
            ax.set(xlabel="t [s]", ylabel=lab)
            ax.legend(fontsize=7)
        fig.suptitle(f"{case}: MPS at {len(runs)} resolutions against the benchmark's reference "
                     "values", fontsize=9)
        fig.tight_layout()
        fig.savefig(img / f"interface_{case}_convergence.png", dpi=100)
        plt.close(fig)
    _rough_plot(recs, img, plt)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("cases", nargs="+", choices=sorted(CASES) + ["report"],
                   help="cases to run, or 'report': tables and combined plots of --out")
    p.add_argument("--set", dest="overrides", action="append", default=[])
    p.add_argument("--param", dest="params", action="append", default=[])
    p.add_argument("--tag", default="")
    p.add_argument("--out", type=Path, default=Path("out") / "interface",
                   help="folder of the JSON records and plots")
    p.add_argument("--img", type=Path, default=None, help="folder of the plots (default --out)")
    p.add_argument("--t-end", type=float, default=None)
    p.add_argument("--device", default="cpu", help="Warp device, e.g. cuda:0 (default cpu)")
    args = p.parse_args(argv)
    if args.cases == ["report"]:
        print(report(args.out, args.img or args.out))
        return 0
    from .cases import quiet_warp

    quiet_warp()
    for name in args.cases:
        kw = {"overrides": tuple(args.overrides), "t_end": args.t_end, "device": args.device}
        if not name.startswith("dambreak"):
            kw["params"] = tuple(args.params)
        res = CASES[name](**kw)
        stem = f"interface_{name}" + (f"_{args.tag}" if args.tag else "")
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / f"{stem}.json").write_text(json.dumps(res.to_json(), indent=1, default=float))
        if res.steps and res.series and not name.startswith("dambreak"):
            plot(res, (args.img or args.out) / f"{stem}.png")
        print(f"{name} {args.tag}: status {res.status} {res.cause}; {res.particles} particles, "
              f"{res.steps} steps, {res.wall_time:.1f} s")
        for k, v in res.metrics.items():
            print(f"  {k:<24} {v}")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
