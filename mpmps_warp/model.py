"""Constants of a run: phase table, standard number densities n0, lambda, radii, coefficients.

n0 and lambda are computed once from the ideal initial lattice (Koshizuka & Oka 1996):

    n0     = sum_{j != i} w(|r_ij|; r_e)                     (fully surrounded particle)
    lambda = sum_j |r_ij|^2 w(|r_ij|; r_e) / sum_j w(|r_ij|; r_e)

each for the radius of the operator that uses it (number density, gradient, Laplacian).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .geometry import ParticleSet, lattice_offsets
from .kernels.weights import weight_numpy
from .scene import Scene


@dataclass(frozen=True)
class LatticeConstants:
    n0: float  # standard number density [-]
    lam: float  # lambda [m^2]
    neighbours: int  # lattice neighbours inside r_e


def lattice_constants(dim: int, kernel: str, re_over_l0: float, l0: float) -> LatticeConstants:
    k = lattice_offsets(dim, re_over_l0) * l0
    r = np.linalg.norm(k, axis=1)
    w = weight_numpy(kernel, r, re_over_l0 * l0)
    n0 = float(w.sum())
    lam = float((r * r * w).sum() / n0)
    return LatticeConstants(n0, lam, int(len(k)))


@dataclass
class Model:
    """Everything constant during a run (host-side numbers; arrays live in the state)."""

    dim: int
    l0: float  # m
    kernel: str
    re_number_density: float  # m
    re_gradient: float  # m
    re_laplacian: float  # m
    density_lattice: LatticeConstants
    gradient_lattice: LatticeConstants
    laplacian_lattice: LatticeConstants
    beta: float
    n_fluid: int
    n_wall: int
    n_dummy: int
    phase_density: np.ndarray  # (P,) kg/m^3
    phase_viscosity: np.ndarray  # (P,) m^2/s kinematic
    reference_density: float  # kg/m^3, density of the liquid (used for wall rows in the PPE)
    gravity: np.ndarray  # (3,) m/s^2
    domain_lower: np.ndarray  # (3,) m, a fluid particle outside this box has escaped
    domain_upper: np.ndarray  # (3,) m

    @property
    def n0(self) -> float:
        return self.density_lattice.n0

    @property
    def n_pressure(self) -> int:
        """Number of pressure unknowns: fluid + wall particles."""
        return self.n_fluid + self.n_wall

    @property
    def n_total(self) -> int:
        return self.n_fluid + self.n_wall + self.n_dummy

    @property
    def gradient_coefficient(self) -> float:
        """d / n0 of the gradient model."""
        return self.dim / self.gradient_lattice.n0

    @property
    def laplacian_coefficient(self) -> float:
        """2 d / (lambda n0) of the Laplacian model [1/m^2]."""
        lat = self.laplacian_lattice
        return 2.0 * self.dim / (lat.lam * lat.n0)

    @property
    def grid_cell(self) -> float:
        return max(self.re_number_density, self.re_gradient, self.re_laplacian)


def build_model(scene: Scene, particles: ParticleSet) -> Model:
    n = scene.numerics
    d, l0 = scene.dim, n.l0
    liquids = [p for p in scene.phases if p.kind == "liquid"]
    g = np.zeros(3)
    g[: d] = scene.gravity
    t = scene.tank
    thickness = particles.wall_layers * l0
    lower = np.zeros(3)
    upper = np.zeros(3)
    lower[:d] = np.asarray(t.lower) - thickness - l0
    upper[:d] = np.asarray(t.upper) + thickness + l0
    # the top is open: allow splashes up to one more tank height above the rim
    upper[d - 1] = t.upper[-1] + (t.upper[-1] - t.lower[-1])
    if d == 2:
        lower[2], upper[2] = -l0, l0
    return Model(
        dim=d,
        l0=l0,
        kernel=n.kernel,
        re_number_density=n.re_number_density * l0,
        re_gradient=n.re_gradient * l0,
        re_laplacian=n.re_laplacian * l0,
        density_lattice=lattice_constants(d, n.kernel, n.re_number_density, l0),
        gradient_lattice=lattice_constants(d, n.kernel, n.re_gradient, l0),
        laplacian_lattice=lattice_constants(d, n.kernel, n.re_laplacian, l0),
        beta=n.beta,
        n_fluid=particles.n_fluid,
        n_wall=particles.n_wall,
        n_dummy=particles.n_dummy,
        phase_density=np.array([p.density for p in scene.phases], dtype=np.float64),
        phase_viscosity=np.array([p.kinematic_viscosity for p in scene.phases], dtype=np.float64),
        reference_density=float(liquids[0].density),
        gravity=g,
        domain_lower=lower,
        domain_upper=upper,
    )
