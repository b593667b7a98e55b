"""mpmps_warp: a multiphase MPS (Moving Particle Semi-implicit) simulator on NVIDIA Warp."""

from .errors import MPSError, ScenarioError, SimulationError
from .scene import FluidBlock, Numerics, Phase, Physics, Scene, Tank

__version__ = "0.1.0"

__all__ = [
    "FluidBlock", "MPSError", "Numerics", "Phase", "Physics", "Scene", "ScenarioError",
    "SimulationError", "Tank", "__version__",
]
