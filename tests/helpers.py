"""Helpers shared by the tests (importable as `from helpers import scenario`)."""

from __future__ import annotations

import runpy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def scenario(name: str, **kwargs):
    """The Scene built by scenarios/<name>.py's scene(**kwargs)."""
    return runpy.run_path(str(SCENARIOS / f"{name}.py"))["scene"](**kwargs)
