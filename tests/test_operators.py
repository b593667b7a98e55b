"""MPS operators on the ideal lattice, and the model constants n0 and lambda.

On a square/cubic lattice the MPS gradient of a linear field and the Laplacian of a quadratic field
are exact for every fully surrounded particle (the lattice sums of r r^T w and r^2 w are isotropic
and equal n0/d I and lambda n0), so the tolerance is round-off.
"""

from __future__ import annotations

import numpy as np
import pytest

from mpmps_warp.kernels.weights import weight_numpy
from mpmps_warp.model import lattice_constants
from mpmps_warp.operators import gradient, laplacian

L0 = 0.01
KERNELS = ["koshizuka_oka", "shakibaeinia_jin"]


def lattice(dim, n=11):
    axes = [np.arange(n) * L0] * dim
    g = np.meshgrid(*axes, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


def interior(x, dim, re_over_l0, n=11):
    margin = np.ceil(re_over_l0) * L0
    lo, hi = margin, (n - 1) * L0 - margin
    return np.all((x >= lo - 1e-12) & (x <= hi + 1e-12), axis=1)


def test_n0_and_lambda_match_hand_computation_2d_koshizuka_oka():
    # Given the 2D lattice within r_e = 2.1 l0: 4 neighbours at l0, 4 at sqrt(2) l0, 4 at 2 l0
    w1, w2, w3 = 2.1 / 1 - 1, 2.1 / np.sqrt(2) - 1, 2.1 / 2 - 1
    n0 = 4 * (w1 + w2 + w3)
    lam = 4 * (w1 * 1 + w2 * 2 + w3 * 4) / n0 * L0 ** 2
    # When the model computes them
    c = lattice_constants(2, "koshizuka_oka", 2.1, L0)
    # Then they agree to round-off
    assert c.neighbours == 12
    assert c.n0 == pytest.approx(n0, rel=1e-12)
    assert c.lam == pytest.approx(lam, rel=1e-12)


def test_n0_3d_koshizuka_oka_counts_shells():
    # 3D, r_e = 2.1 l0: shells at 1 (6), sqrt2 (12), sqrt3 (8), 2 (6) l0
    shells = {1.0: 6, np.sqrt(2): 12, np.sqrt(3): 8, 2.0: 6}
    n0 = sum(m * (2.1 / r - 1) for r, m in shells.items())
    c = lattice_constants(3, "koshizuka_oka", 2.1, L0)
    assert c.neighbours == 32
    assert c.n0 == pytest.approx(n0, rel=1e-12)


def test_shakibaeinia_jin_weight_is_smooth_and_vanishes_at_re():
    re = 2.1
    r = np.array([0.0, 1.0, 2.1, 2.5])
    w = weight_numpy("shakibaeinia_jin", r, re)
    assert w[0] == pytest.approx(1.0)
    assert w[1] == pytest.approx((1 - 1 / re) ** 3 * (1 + 1 / re) ** 3)
    assert w[2] == 0.0 and w[3] == 0.0


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", KERNELS)
def test_gradient_of_linear_field_is_exact_on_interior_lattice(dim, kernel):
    n = 11
    x = lattice(dim, n)
    a = np.array([1.5, -2.0, 0.7][:dim])
    phi = x @ a + 3.0
    g = gradient(x, phi, L0, dim, re_over_l0=2.1, kernel=kernel)
    inside = interior(x, dim, 2.1, n)
    assert inside.sum() > 0
    np.testing.assert_allclose(g[inside], np.broadcast_to(a, g[inside].shape), rtol=0, atol=1e-9)
    # and near the boundary it is not exact (the test can fail): the sum is truncated
    assert np.abs(g[~inside] - a).max() > 1e-3


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("re_over_l0", [2.1, 3.1])
def test_laplacian_of_quadratic_field_is_exact_on_interior_lattice(dim, kernel, re_over_l0):
    n = 11
    x = lattice(dim, n)
    c = x.mean(0)
    phi = ((x - c) ** 2).sum(1)  # lap = 2 d
    lap = laplacian(x, phi, L0, dim, re_over_l0=re_over_l0, kernel=kernel)
    inside = interior(x, dim, re_over_l0, n)
    assert inside.sum() > 0
    np.testing.assert_allclose(lap[inside], 2.0 * dim, rtol=1e-9)
    # one component only: x^2 has lap = 2
    lap_x = laplacian(x, (x[:, 0] - c[0]) ** 2, L0, dim, re_over_l0=re_over_l0, kernel=kernel)
    np.testing.assert_allclose(lap_x[inside], 2.0, rtol=1e-9)


def test_float32_operators_agree_with_float64():
    x = lattice(2, 11)
    phi = (x ** 2).sum(1)
    l64 = laplacian(x, phi, L0, 2, precision="float64")
    l32 = laplacian(x, phi, L0, 2, precision="float32")
    inside = interior(x, 2, 3.1)
    np.testing.assert_allclose(l32[inside], l64[inside], rtol=2e-3)
