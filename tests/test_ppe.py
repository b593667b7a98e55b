"""The pressure Poisson equation: structure, exact solve, and solver-path agreement."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse.linalg as spla
import warp as wp

from mpmps_warp.stepper import Simulation

from helpers import scenario


@pytest.fixture(scope="module")
def settled_sim():
    # Given a small 2D tank of still water (l0 = 0.02 m: 15 x 15 fluid particles), unclamped,
    # after a few steps so the matrix has free-surface, wall and interior rows
    sc = scenario("hydrostatic", dim=2)
    sc.numerics.l0 = 0.02
    sc.numerics.clamp_negative_pressure = False
    sc.numerics.ppe_tolerance = 1e-10
    sim = Simulation(sc, "cpu")
    for _ in range(3):
        sim.step()
    return sim


def test_matrix_is_symmetric_with_dirichlet_rows_on_the_free_surface(settled_sim):
    sim = settled_sim
    a, b = sim.ppe.to_scipy()
    assert a.shape == (sim.model.n_pressure,) * 2
    assert abs(a - a.T).max() <= 1e-9 * abs(a).max()
    surface = sim.state.free_surface.numpy().astype(bool)
    assert 0 < surface.sum() < len(surface)
    rows = a[surface]
    # Dirichlet rows: identity, zero right-hand side
    np.testing.assert_array_equal(a.diagonal()[surface], 1.0)
    assert rows.nnz == surface.sum()
    np.testing.assert_array_equal(b[surface], 0.0)
    # interior rows: diagonally dominant M-matrix (positive diagonal, non-positive off-diagonal)
    inner = a[~surface].tocoo()
    rows_idx = np.flatnonzero(~surface)[inner.row]
    off = inner.data[rows_idx != inner.col]
    assert (off <= 0).all()
    diag = a.diagonal()[~surface]
    offsum = -np.asarray(a[~surface].sum(axis=1)).ravel() + diag
    assert (diag >= offsum - 1e-9 * diag).all()


def test_solve_matches_spsolve(settled_sim):
    sim = settled_sim
    a, b = sim.ppe.to_scipy()
    exact = spla.spsolve(a.tocsc(), b)
    p = sim.state.pressure.numpy()  # the last step's solution (clamping is off)
    assert np.linalg.norm(p - exact) <= 1e-6 * np.linalg.norm(exact)
    # hydrostatic scale: the largest pressure is of order rho g H
    assert 0.5 < exact.max() / (1000 * 9.81 * 0.3) < 1.5


@pytest.mark.parametrize("tol", [1e-6, 1e-9])
def test_warp_and_scipy_solvers_agree(settled_sim, tol):
    sim = settled_sim
    a, b = sim.ppe.to_scipy()
    p_w = wp.zeros(sim.model.n_pressure, dtype=sim.scalar, device="cpu")
    p_s = wp.zeros(sim.model.n_pressure, dtype=sim.scalar, device="cpu")
    info_w = sim.ppe.solve(p_w, "warp", tol, 5000)
    info_s = sim.ppe.solve(p_s, "scipy", tol, 5000)
    assert info_w.converged and info_s.converged
    assert info_w.residual <= tol * 1.01 and info_s.residual <= tol * 1.01
    # both solve the same system: the difference is bounded by the residual tolerance
    xw, xs = p_w.numpy(), p_s.numpy()
    for x in (xw, xs):
        assert np.linalg.norm(b - a @ x) <= 1.01 * tol * np.linalg.norm(b)
    exact = spla.spsolve(a.tocsc(), b)
    cond_bound = 1e4  # generous bound on ||A^-1|| ||A|| for this small SPD system
    assert np.linalg.norm(xw - xs) <= cond_bound * tol * np.linalg.norm(exact)


def test_warm_start_takes_fewer_iterations(settled_sim):
    sim = settled_sim
    p = wp.zeros(sim.model.n_pressure, dtype=sim.scalar, device="cpu")
    cold = sim.ppe.solve(p, "scipy", 1e-8, 5000)
    warm = sim.ppe.solve(p, "scipy", 1e-8, 5000)  # starts from the converged solution
    assert warm.iterations < cold.iterations


def test_host_cg_follows_scipy_cg_and_needs_no_blas():
    # Given a 2D lattice Poisson matrix (SPD) and a Jacobi preconditioner, the host CG of
    # solvers/host_cg.py takes SciPy's iterations: the same count and the same solution up to
    # round-off (only the inner products are summed differently)
    import scipy.sparse as sp
    from scipy.sparse.linalg import cg as scipy_cg

    from mpmps_warp.solvers import host_cg

    n = 30
    lap1 = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    a = (sp.kron(sp.eye(n), lap1) + sp.kron(lap1, sp.eye(n)) + 0.01 * sp.eye(n * n)).tocsr()
    b = np.random.default_rng(3).standard_normal(n * n)
    dinv = 1.0 / a.diagonal()
    counts = {"host": 0, "scipy": 0}

    def counter(key):
        def cb(_):
            counts[key] += 1
        return cb

    x, info = host_cg.pcg(a.dot, lambda r: dinv * r, b, np.zeros_like(b),
                          1e-10 * host_cg.norm(b), 2000, callback=counter("host"))
    y, info_s = scipy_cg(a, b, rtol=1e-10, atol=0.0, maxiter=2000, M=sp.diags(dinv),
                         callback=counter("scipy"))
    assert info == info_s == 0
    assert abs(counts["host"] - counts["scipy"]) <= 1 and counts["host"] > 50
    np.testing.assert_allclose(x, y, rtol=0, atol=1e-9 * np.abs(y).max())
    assert np.linalg.norm(b - a @ x) <= 1e-10 * np.linalg.norm(b)
    # the inner product is a pairwise sum, the same for any BLAS and thread count
    u = np.random.default_rng(4).standard_normal(100_000)
    assert host_cg.dot(u, u) == float(np.add.reduce(u * u))
