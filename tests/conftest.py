"""Shared test set-up: Warp on the CPU device, quiet."""

from __future__ import annotations

import warp as wp

wp.config.log_level = wp.LOG_ERROR
wp.init()
