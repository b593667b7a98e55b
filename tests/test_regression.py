"""Regression reference: the engine's state after N steps, byte for byte.

The references in tests/data/regression/ were first produced by commit 18a9b23 (before the
engine restructuring, issue "Engine structure") on the CPU device with warp-lang 1.19.0 and SciPy
CG, numpy 2.4 / scipy 1.17, and reproduced exactly by the restructured engine. They were
regenerated once, deliberately, when the host solver's inner products left the BLAS
(solvers/host_cg.py): SciPy CG's OpenBLAS ddot summed in an order that depended on the thread
count, so the bytes held only for two threads. Against the 18a9b23 references the new ones
differ by round-off grown over the steps (max |dx|): 1.7e-12 m (2D, 300 steps), 2.8e-17 m (3D,
10 steps), 1.5e-15 m (no viscosity or collisions), 1.8e-8 m (Koshizuka-Oka kernel with the
density source, whose pressure amplifies round-off: 8.6e-5 of p_max), 0 (float32, fixed dt).
They were regenerated a second time when the pmin pressure gradient found p_min,i in its own
neighbour loop instead of a second one (kernels/correction.py: sum_j (p_j - p_i) e_ij + (p_i -
p_min,i) sum_j e_ij, one pass; issue 14's fused passes). Against the previous references (max
|dx|, max |dp| / p_max): 1.1e-11 m, 5e-10 (2D, 300 steps); 2.8e-17 m, 1e-15 (3D, 10 steps);
1.3e-15 m, 2e-13 (no viscosity or collisions); 4.3e-9 m, 2e-5 (Koshizuka-Oka kernel with the
density source); 3e-8 m, 3e-6 (float32, fixed dt: float32's own round-off). The 300-step case
was regenerated once more when the particle reordering became the default
(numerics.reorder_interval = 100: sorted before steps 101 and 201, the state compared in
particle-id order): 2.1e-12 m, 8e-11 of p_max. The 3D case was regenerated when
scenarios/dambreak.py put its 3D walls on wet walls with a wall collision distance of 0.9 l0
(issue 9, a change of physics on purpose: after 10 steps max |dx| 3.3e-4 m, max |du| 0.048 m/s,
max |dp| 216 Pa of p_max 1,152 Pa, from the dummies' mirror pressure beside the walls), and
again the same day when they became wet_layer walls (no mirror pressure; against the wet_wall
reference max |dx| 1.4e-4 m, max |du| 0.021 m/s, max |dp| 86 Pa), and once more when wet_layer's
walls took the submerged-liquid rule (max |dx| 4.9e-5 m, max |du| 0.0087 m/s, max |dp| 38 Pa). A
change that is meant to leave results alone must reproduce them exactly; a change that alters
the physics on purpose regenerates them with ``python tools/regression.py --update`` and says so
in its commit message.

The cases cover the default 2D dam break (the acceptance case: 300 steps), the 3D path and the
variants chosen when kernels are generated (weight function, source term, switched-off stages,
float32 and a fixed dt). The bytes no longer depend on the BLAS thread count (tested below with
one thread in a subprocess).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mpmps_warp.validation.regression import CASES, run_case

DATA = Path(__file__).resolve().parent / "data" / "regression"
FIELDS = ("positions", "velocities", "pressure")


@pytest.mark.parametrize("name", sorted(CASES))
def test_state_matches_reference_byte_for_byte(name):
    ref = np.load(DATA / f"{name}.npz")
    got = run_case(name)
    assert int(got["step"]) == int(ref["step"])
    assert got["time"].tobytes() == ref["time"].tobytes()
    for field in FIELDS:
        a, b = got[field], ref[field]
        assert a.dtype == b.dtype and a.shape == b.shape, field
        if a.tobytes() != b.tobytes():
            diff = np.max(np.abs(a.astype(np.float64) - b.astype(np.float64)))
            pytest.fail(f"{name}: {field} differs from the reference (max |diff| = {diff:.3g})")


def test_state_does_not_depend_on_the_blas_thread_count():
    # the in-process test above runs with the machine's default threads; here one thread
    import os
    import subprocess
    import sys

    code = ("import numpy as np, warp as wp; wp.config.quiet = True\n"
            "from mpmps_warp.validation.regression import run_case\n"
            "st = run_case('dambreak3d_10')\n"
            f"ref = np.load({str(DATA / 'dambreak3d_10.npz')!r})\n"
            "print(all(np.array_equal(st[k], ref[k]) for k in ('positions', 'velocities', "
            "'pressure')))")
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                          cwd=Path(__file__).resolve().parents[1])
    assert proc.returncode == 0, proc.stderr[-600:]
    assert proc.stdout.strip().splitlines()[-1] == "True"
