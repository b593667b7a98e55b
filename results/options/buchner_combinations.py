"""Buchner P1 metrics for combinations of settings, one run each (the record of 2026-12-15).

    OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 python results/options/buchner_combinations.py \
        combos.txt [l0] > out.jsonl

combos.txt: one run per line, space-separated ``--set`` overrides (e.g.
``numerics.gradient_correction=True numerics.wall_boundary='wet_wall'``). One JSON line per run:
rise T, plateau, peak (relative to the data), noise, share of exactly-zero readings, containment
corrections, steps, wall seconds (validation/pressure.py defines the metrics). The record
buchner_combinations.jsonl was written by this script on the 2-core CPU (l0 = 0.02 m); its
``code`` field names the commit (the gradient correction changed in a2f9f93).
"""

import json
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import warp as wp  # noqa: E402

wp.config.quiet = True
from mpmps_warp.validation.pressure import buchner  # noqa: E402


def main() -> None:
    combos = [ln.split() for ln in Path(sys.argv[1]).read_text().strip().splitlines()]
    l0 = float(sys.argv[2]) if len(sys.argv) > 2 else 0.02
    for c in combos:
        t = time.time()
        r = buchner(overrides=tuple(c), l0=l0)
        m = r.metrics

        def get(k):
            return round(m.get(k, math.nan), 3)
        print(json.dumps({"set": c, "status": r.status, "cause": r.cause[:60],
                          "rise": get("rise_T"), "plateau": get("plateau_rel"),
                          "peak": get("peak_rel"), "noise": get("noise"),
                          "zero": get("zero_fraction"), "cont": m.get("containment"),
                          "steps": r.steps, "wall": round(time.time() - t, 1)}), flush=True)


if __name__ == "__main__":
    main()
