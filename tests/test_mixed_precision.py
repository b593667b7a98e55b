"""Mixed-precision PPE (issue 14, Deliver 2; ``numerics.ppe_matrix_precision = "float32"``):
the matrix is stored in float32, rounded once from the float64 assembly, while the right-hand
side, the CG's vectors and inner products and every row sum stay in float64 (solvers/ppe.py)."""

from __future__ import annotations

import numpy as np
import pytest
import warp as wp

from mpmps_warp.errors import ScenarioError
from mpmps_warp.probes import front_position
from mpmps_warp.stepper import Simulation

from helpers import scenario

DEVICES = ["cpu"] + (["cuda:0"] if wp.is_cuda_available() else [])


def dambreak(matrix_precision, solver="scipy", preconditioner="jacobi", layout=None,
             device="cpu", clamp=False):
    sc = scenario("dambreak", dim=2)
    sc.numerics.ppe_matrix_precision = matrix_precision
    sc.numerics.ppe_solver = solver
    sc.numerics.ppe_preconditioner = preconditioner
    sc.numerics.clamp_negative_pressure = clamp  # keep the solver's p for the residual check
    return Simulation(sc, device, ppe_layout=layout)


CASES = [("scipy", "jacobi", None), ("warp", "jacobi", "bsr"), ("warp", "jacobi", "sell"),
         ("warp", "multigrid", "sell"), ("warp", "multigrid_additive", "bsr"),
         ("scipy", "multigrid", None)]


@pytest.mark.parametrize("device", DEVICES)
@pytest.mark.parametrize("solver,preconditioner,layout", CASES)
def test_float32_matrix_is_the_rounded_float64_one_and_cg_reaches_the_tolerance(
        device, solver, preconditioner, layout):
    # Given the first step of the 2D dam break (652 PPE rows) in float64 and in mixed precision
    # (the same state, so the same matrix up to the rounding of its entries)
    ref = dambreak("auto", device=device)
    ref.step()
    a64, b64 = ref.ppe.to_scipy()
    p64 = ref.state.pressure.numpy()
    sim = dambreak("float32", solver, preconditioner, layout, device)
    info = sim.step()
    a, b = sim.ppe.to_scipy()
    p = sim.state.pressure.numpy().astype(np.float64)
    # Then the matrix is stored in float32, entry for entry the float64 matrix rounded, and the
    # right-hand side (float64) is bitwise the same
    assert sim.ppe.matrix.values.dtype is wp.float32 and sim.ppe.rhs.dtype is wp.float64
    assert sim.state.pressure.dtype is wp.float64
    np.testing.assert_array_equal(a.indices, a64.indices)
    np.testing.assert_array_equal(a.data, a64.data.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(b, b64)
    # and CG converges to a true relative residual within the tolerance (1e-6) on the stored
    # float32 matrix, summed in float64 (measured 4.3e-7); against the float64 matrix the
    # entries' rounding leaves 1.2e-6 (measured), a round-off floor of this system
    assert info.ppe.converged
    tol = sim.scene.numerics.ppe_tolerance
    assert np.linalg.norm(b - a @ p) <= tol * np.linalg.norm(b)
    assert np.linalg.norm(b64 - a64 @ p) <= 5 * tol * np.linalg.norm(b64)
    # and the pressure is the float64 run's to 1e-5 of its largest value (measured 1.0e-6)
    assert np.abs(p - p64).max() <= 1e-5 * np.abs(p64).max()


def test_mixed_precision_dambreak_follows_the_float64_one():
    # Given the 2D dam break to t ~ 0.16 s (200 steps) in float64 and with the float32 matrix
    runs = {k: dambreak(k, clamp=True) for k in ("auto", "float32")}
    for _ in range(200):
        for sim in runs.values():
            sim.step()
    # Then the surge fronts agree within 0.01 l0, and the pressures within 1 % of their largest
    l0 = runs["auto"].model.l0
    fronts = [front_position(sim.fluid_positions(), l0) for sim in runs.values()]
    assert abs(fronts[0] - fronts[1]) <= 0.01 * l0
    assert fronts[0] > 0.3  # the front has run out (0.15 m wide column; measured 0.348 m)
    p = [sim.state.pressure.numpy() for sim in runs.values()]
    assert np.abs(p[0] - p[1]).max() <= 0.01 * np.abs(p[0]).max()
    # and the mixed run's matrix takes 4 B per entry instead of 8
    values = [sim.ppe.matrix.values for sim in runs.values()]
    assert values[1].capacity * 2 == values[0].capacity


def test_unknown_matrix_precision_is_refused_with_the_choices():
    sc = scenario("dambreak", dim=2)
    sc.numerics.ppe_matrix_precision = "float16"
    with pytest.raises(ScenarioError, match=r"numerics\.ppe_matrix_precision.*float32"):
        Simulation(sc, "cpu")
