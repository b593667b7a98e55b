"""The scheme's wave damping: the standing wave of scenarios/standing_wave.py, one run per setting.

    python tools/wave_damping.py --out out/damping                         # the default only
    python tools/wave_damping.py --out out/damping "physics.collision=False" \\
        "numerics.courant=0.1" "per_depth=10" "per_depth=10 amplitude=0.01"

Each positional argument is one run: space-separated assignments, a dotted one a ``--set``
override of the scene (numerics.x=..., physics.x=...), an undotted one a parameter of the
scenario's scene() (per_depth, amplitude, depth, length, periods). The default run (no
assignment) comes first unless --no-default. ``--param NAME=VALUE`` applies to every run.

For each run: the period of the first mode and its error against linear theory, and the damping
per period (the fraction of the amplitude lost in one period) from an exponential fit of the
mode amplitude a_cm (the liquid's centre of mass, mpmps_warp/validation/sloshing.py) and of the
free surface's cos(kx) coefficient a_surface, the damping from the extrema of a_cm, the RMS
speed of the liquid over the last period (the wave's remnant plus the particles' noise), the
wall time and the steps. Writes
OUT/wave_damping.json (series included), OUT/wave_damping.md (the table) after every run and
OUT/wave_damping.png (a_cm against t per run) at the end. OUT defaults to out/wave_damping
(ignored by git); an existing tracked file is never overwritten.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

COLUMNS = ("setting", "a0 [m]", "l0 [m]", "T [s]", "T error", "damping/period (a_cm)",
           "extrema", "damping/period (surface)", "v_rms end [m/s]", "steps", "wall [s]", "status")


def parse_spec(spec: str) -> tuple[dict, list]:
    """'per_depth=10 numerics.courant=0.1' -> ({'per_depth': 10}, ['numerics.courant=0.1'])."""
    from mpmps_warp.overrides import parse_value

    params, overrides = {}, []
    for token in spec.split():
        if "=" not in token:
            raise SystemExit(f"wave_damping: {token!r} is not NAME=VALUE")
        key, value = token.split("=", 1)
        if "." in key:
            overrides.append(token)
        else:
            params[key] = parse_value(value)
    return params, overrides


def _fmt(v, spec=".4g") -> str:
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else format(v, spec)
    return str(v)


def row(label: str, r: dict) -> list[str]:
    cm, sf = r.get("a_cm", {}), r.get("a_surface", {})
    fit, sfit = cm.get("fit", {}), sf.get("fit", {})
    pct = lambda v: "-" if not isinstance(v, float) or not math.isfinite(v) else f"{100 * v:+.2f} %"  # noqa: E731
    dmp = lambda v: "-" if not isinstance(v, float) or not math.isfinite(v) else f"{100 * v:.2f} %"  # noqa: E731
    return [label, _fmt(cm.get("initial", math.nan), ".4f"), _fmt(r["l0"], ".4g"),
            _fmt(fit.get("period", math.nan), ".4f"), pct(fit.get("period_error", math.nan)),
            dmp(fit.get("damping_per_period", math.nan)),
            dmp(cm.get("peaks", {}).get("damping_per_period", math.nan)),
            dmp(sfit.get("damping_per_period", math.nan)),
            _fmt(r.get("v_rms_last_period", math.nan), ".3f"), str(r["steps"]),
            f"{r['wall_time']:.1f}", r["status"]]


def _tracked(path: Path) -> bool:
    try:
        rel = path.resolve().relative_to(ROOT)
    except ValueError:
        return False
    done = subprocess.run(["git", "-C", str(ROOT), "ls-files", "--error-unmatch", str(rel)],
                          capture_output=True)
    return done.returncode == 0


def write(out: Path, runs: list, name: str = "wave_damping") -> None:
    for suffix in (".json", ".md"):
        if _tracked(out / f"{name}{suffix}"):
            raise SystemExit(f"wave_damping: {out / (name + suffix)} is tracked by git; give "
                             "another --out")
    (out / f"{name}.json").write_text(json.dumps(runs, indent=1))
    lines = ["| " + " | ".join(COLUMNS) + " |", "|" + " --- |" * len(COLUMNS)]
    lines += ["| " + " | ".join(row(r["label"], r)) + " |" for r in runs]
    (out / f"{name}.md").write_text("\n".join(lines) + "\n")


def plot(out: Path, runs: list, name: str = "wave_damping") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if _tracked(out / f"{name}.png"):
        raise SystemExit(f"wave_damping: {out / (name + '.png')} is tracked by git")
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for r in runs:
        s = r.get("series")
        if not s:
            continue
        ax.plot(s["t"], s["a_cm"], lw=1, label=r["label"])
    if runs and math.isfinite(runs[0]["period_linear"]):
        t0 = runs[0]["period_linear"]
        ax.set_title(f"first sloshing mode (linear theory T = {t0:.4f} s)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("a_cm [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(out / f"{name}.png", dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    from mpmps_warp.errors import ScenarioError
    from mpmps_warp.validation.cases import quiet_warp
    from mpmps_warp.validation.sloshing import run

    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("settings", nargs="*", help="one run each: 'numerics.x=v per_depth=10 ...'")
    p.add_argument("--out", default=str(ROOT / "out" / "wave_damping"),
                   help="output folder (default out/wave_damping, ignored by git)")
    p.add_argument("--param", action="append", default=[], help="NAME=VALUE for every run")
    p.add_argument("--no-default", action="store_true", help="skip the default run")
    p.add_argument("--device", default="cpu")
    p.add_argument("--dim", type=int, default=2)
    p.add_argument("--fit-from", type=float, default=0.5,
                   help="start of the fit window in linear-theory periods (default 0.5)")
    args = p.parse_args(argv)
    specs = ([] if args.no_default else [""]) + list(args.settings)
    common, common_over = parse_spec(" ".join(args.param))
    quiet_warp()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = []
    print("| " + " | ".join(COLUMNS) + " |", flush=True)
    for spec in specs:
        params, overrides = parse_spec(spec)
        try:
            r = run({**common, **params}, common_over + overrides, device=args.device,
                    dim=args.dim, fit_from=args.fit_from)
        except ScenarioError as exc:  # a setting the scene refuses: a row, not a crash
            r = {"params": params, "overrides": overrides, "status": "refused",
                 "cause": str(exc), "l0": math.nan, "steps": 0, "wall_time": 0.0,
                 "period_linear": math.nan}
        r["label"] = spec or "default"
        runs.append(r)
        write(out, runs)
        print("| " + " | ".join(row(r["label"], r)) + " |", flush=True)
    plot(out, runs)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
