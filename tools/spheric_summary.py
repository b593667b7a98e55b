"""Summary and plot of a SPHERIC test 2 series (the --series CSV of scenarios/spheric_test2.py):
water heights H1-H4 and box pressures P1-P8 against time, their extremes and when they occur.

    python tools/spheric_summary.py spheric2.csv --out summary.json --plot spheric2.png

Times are in s from the release; heights in m, pressures in Pa. The first arrival at a gauge is
the first time its height exceeds 0.01 m (H1-H3, initially dry); at the box the first time P1
exceeds 1 kPa.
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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("csv")
    p.add_argument("--out", default=None)
    p.add_argument("--plot", default=None)
    args = p.parse_args(argv)
    d = load(args.csv)
    s = summary(d)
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
