"""Summary and plot of a SPHERIC test 2 series (the --series CSV of scenarios/spheric_test2.py):
water heights H1-H4 and box pressures P1-P8 against time, their extremes and when they occur.

    python tools/spheric_summary.py spheric2.csv --out summary.json --plot spheric2.png

Times are in s from the release; heights in m, pressures in Pa. The first arrival at a gauge is
the first time its height exceeds 0.01 m (H1-H3, initially dry); at the box the first time P1
exceeds 1 kPa.

    python tools/spheric_summary.py spheric2.csv --experiment --out summary.json --plot spheric2.png

``--experiment`` adds the comparison with the experiment (the "experiment" key of the JSON and a
second figure, ``<plot>_experiment.png``):

- box pressures P1-P8 against the arrival time, peak and impulse quoted from the benchmark's
  workbook by a secondary source (``spheric_test2_pressure_figures_quoted.csv``, whose header
  says which and that it was not verified): arrival = first time p exceeds 10 % of the
  experiment's peak; peak raw (one step) and of the 5 ms running mean (from the cumulative
  integral of the raw series); impulse = integral of p over [0, min(6 s, t_end)]; the relative
  figures are None unless the series covers 0-6 s (``span_s`` says what it covers);
- water heights H1-H4 against the experiment's series as copied in Lethe's repository
  (``spheric_test2_kleefsman2005_heights_lethe.csv``), where that file is present: arrival (first
  height above 0.01 m), maximum, and the RMS difference over the common time span on a 1 ms grid
  as a share of the experiment's maximum.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np


def load(path: str) -> dict:
    opener = __import__("gzip").open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"{path}: no data rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def summary(d: dict) -> dict:
    t = d["time"]
    out = {"t_end": float(t[-1]), "steps": int(d["step"][-1])}
    for k in [c for c in d if c[:1] in "HP" and c[1:].isdigit()]:
        v = d[k]
        i = int(np.argmax(v))
        item = {"max": float(v[i]), "t_max": float(t[i])}
        first = np.flatnonzero(v > (0.01 if k[0] == "H" else 1000.0))
        item["first_arrival"] = float(t[first[0]]) if len(first) else None
        for when in (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0):
            if when <= t[-1]:
                item[f"at_{when:g}s"] = float(np.interp(when, t, v))
        out[k] = item
    return out


def _resample(t, v, t_end, step=1e-3):
    tg = np.arange(0.0, t_end + 0.5 * step, step)
    return tg, np.interp(tg, t, v)


def _cumulative(t, v):
    """Integral of the piecewise-linear series v(t) from t[0] to each t[k] (trapezoids)."""
    return np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])


def _running_mean(t, c, width, t_end, step=1e-3):
    """Mean of the piecewise-linear v(t) over [tau - width/2, tau + width/2] on a grid of
    ``step`` up to t_end, from c = _cumulative(t, v), the integral of the raw series, so samples
    finer than the grid are not aliased."""
    tg = np.arange(t[0] + 0.5 * width, min(t_end, t[-1]) - 0.5 * width + 0.5 * step, step)
    return (np.interp(tg + 0.5 * width, t, c) - np.interp(tg - 0.5 * width, t, c)) / width


def _quoted_pressures() -> dict:
    from mpmps_warp.validation.references import data_file

    lines = [ln for ln in data_file("spheric_test2_pressure_figures_quoted.csv").read_text()
             .splitlines() if ln.strip() and not ln.startswith("#")]
    rows = list(csv.DictReader(lines))
    return {r["sensor"]: {k: float(v) for k, v in r.items() if k != "sensor"} for r in rows}


# the heights file keeps Lethe's column labels; which column is which gauge is read off the data
# (its header): the column "H1" wets first, so it is the gauge at x = 1.488 m, our H3, and its
# "H3" the one behind the box at x = 0.496 m, our H1
HEIGHTS_FILE = "spheric_test2_kleefsman2005_heights_lethe.csv"
HEIGHT_COLUMN_OF = {"H1": "H3_m", "H2": "H2_m", "H3": "H1_m", "H4": "H4_m"}


def experiment(d: dict) -> dict:
    """Our series against the experiment's figures (module doc)."""
    t = d["time"]
    t_end = min(6.0, float(t[-1]))
    out = {"pressures": {}, "heights": {}}
    covers = t[0] <= 1e-9 and t[-1] >= 6.0 - 1e-9  # the experiment's figures are over 0-6 s
    within = t <= t_end + 1e-12
    for k, e in _quoted_pressures().items():
        if k not in d:
            continue
        p = d[k]
        c = _cumulative(t, p)
        mean5 = _running_mean(t, c, 5e-3, t_end)
        above = np.flatnonzero(within & (p > 0.1 * e["peak_Pa"]))
        impulse = float(np.interp(t_end, t, c) - np.interp(0.0, t, c))
        out["pressures"][k] = {
            "span_s": [float(t[0]), t_end],
            "arrival_s": float(t[above[0]]) if len(above) else None,
            "arrival_exp_s": e["arrival_s"],
            "peak_Pa": float(p[within].max()),
            "peak_5ms_Pa": float(mean5.max()) if len(mean5) else None,
            "peak_exp_Pa": e["peak_Pa"], "impulse_Pa_s": impulse,
            "impulse_exp_Pa_s": e["impulse_Pa_s"],
            # relative figures only where the series covers the experiment's 0-6 s
            "impulse_rel": impulse / e["impulse_Pa_s"] - 1.0 if covers else None,
            "peak_5ms_rel": (float(mean5.max()) / e["peak_Pa"] - 1.0
                             if covers and len(mean5) else None)}
    try:
        from mpmps_warp.validation.references import read_reference

        h, _ = read_reference(HEIGHTS_FILE)
    except (FileNotFoundError, OSError):
        return out
    te = h["time_s"]
    span = min(t_end, float(te[-1]))
    for k, col in HEIGHT_COLUMN_OF.items():
        if k not in d:
            continue
        tg, ours = _resample(t, d[k], span)
        exp = np.interp(tg, te, h[col])
        wet, wet_e = np.flatnonzero(d[k] > 0.01), np.flatnonzero(h[col] > 0.01)
        out["heights"][k] = {
            "data_column": col, "span_s": span,
            "arrival_s": float(t[wet[0]]) if len(wet) and k != "H4" else None,
            "arrival_exp_s": float(te[wet_e[0]]) if len(wet_e) and k != "H4" else None,
            "max_m": float(ours.max()), "max_exp_m": float(exp.max()),
            "rms_m": float(np.sqrt(np.mean((ours - exp) ** 2))),
            "rms_of_exp_max": float(np.sqrt(np.mean((ours - exp) ** 2)) / exp.max())}
    out["heights_series"] = {"time": te, **{k: h[c] for k, c in HEIGHT_COLUMN_OF.items()}}
    return out


def plot_experiment(d: dict, e: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 4, figsize=(15, 6))
    hs = e.get("heights_series")
    for i, k in enumerate(("H1", "H2", "H3", "H4")):
        a = ax[0, i]
        if hs is not None:
            a.plot(hs["time"], hs[k], "k-", lw=0.8, label="experiment")
        if k in d:
            a.plot(d["time"], d[k], lw=0.8, label="mpmps_warp")
        a.set(title=k, xlabel="t [s]", ylabel="height [m]", xlim=(0, 6))
        a.legend(fontsize=7)
    names = [k for k in ("P1", "P2", "P3", "P4", "P5", "P6", "P7", "P8") if k in e["pressures"]]
    x = np.arange(len(names))
    for a, key, lab in ((ax[1, 0], "impulse", "impulse [Pa s]"), (ax[1, 1], "peak", "peak [Pa]")):
        ours = [e["pressures"][k][f"{key}_Pa_s" if key == "impulse" else "peak_5ms_Pa"]
                or np.nan for k in names]
        exp = [e["pressures"][k][f"{key}_exp_Pa_s" if key == "impulse" else "peak_exp_Pa"]
               for k in names]
        a.bar(x - 0.2, exp, 0.4, color="k", label="experiment (quoted)")
        a.bar(x + 0.2, ours, 0.4, label="mpmps_warp" + (" (5 ms mean)" if key == "peak" else ""))
        a.set_xticks(x, names)
        a.set_ylabel(lab)
        a.legend(fontsize=7)
    a = ax[1, 2]
    a.plot(x, [e["pressures"][k]["arrival_exp_s"] for k in names], "ko", label="experiment")
    a.plot(x, [e["pressures"][k]["arrival_s"] or np.nan for k in names], "s", label="mpmps_warp")
    a.set_xticks(x, names)
    a.set_ylabel("arrival [s]")
    a.legend(fontsize=7)
    a = ax[1, 3]
    for k in ("P1", "P5"):
        if k in d:
            a.plot(d["time"], d[k] / 1000.0, lw=0.6, label=k)
    a.set(xlabel="t [s]", ylabel="p [kPa]", xlim=(0, 6))
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("csv")
    p.add_argument("--out", default=None)
    p.add_argument("--plot", default=None)
    p.add_argument("--experiment", action="store_true",
                   help="compare with the experiment's figures (module doc)")
    args = p.parse_args(argv)
    d = load(args.csv)
    s = summary(d)
    if args.experiment:
        e = experiment(d)
        if args.plot:
            stem = args.plot[:-4] if args.plot.endswith(".png") else args.plot
            plot_experiment(d, e, stem + "_experiment.png")
        e.pop("heights_series", None)
        s["experiment"] = e
    text = json.dumps(s, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for k in ("H1", "H2", "H3", "H4"):
            if k in d:
                a.plot(d["time"], d[k], label=k)
        a.set_ylabel("water height [m]")
        a.legend()
        for k in ("P1", "P3", "P5", "P7"):
            if k in d:
                b.plot(d["time"], d[k] / 1000.0, label=k)
        b.set_ylabel("pressure [kPa]")
        b.set_xlabel("t [s]")
        b.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
