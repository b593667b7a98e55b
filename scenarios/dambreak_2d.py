"""Dam break on a dry bed, 2D section of scenarios/dambreak.py (450 particles at l0 = 0.01 m)."""

import runpy
from pathlib import Path


def scene():
    return runpy.run_path(str(Path(__file__).with_name("dambreak.py")))["scene"](dim=2)
