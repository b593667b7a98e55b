"""The enhanced-MPS options side by side (issue "Accurate wall pressure"): for each setting of
:data:`OPTIONS`, the Buchner P1 metrics (validation/pressure.py), still water over a few seconds
(the floor sensor's extremes after 0.5 s and the mean speed at the end) and the 2D dam-break front
against Martin & Moyce, each with its cost per step on the device used. A setting that blows up
is a result (status and cause), not an error.
"""

from __future__ import annotations

import math

from .cases import dambreak
from .pressure import buchner, hydrostatic_long

# name -> --set overrides; the defaults first
OPTIONS = {
    "default": (),
    "wet_wall": ("numerics.wall_boundary='wet_wall'",),
    "mirror": ("numerics.wall_boundary='mirror'",),
    "asymmetry": ("numerics.free_surface='asymmetry'",),
    "shifting": ("numerics.shifting='lind2012'",),
    "hs": ("numerics.source_term='hs'",),
    "ecs": ("numerics.source_term='ecs'",),
    "density_source": ("numerics.source_term='density'",),
    "cmps": ("numerics.pressure_gradient='cmps'",),
    "gradient_correction": ("numerics.gradient_correction=True",),
    "hl": ("numerics.laplacian='hl'",),
    "no_slip_extrapolated": ("numerics.no_slip_velocity='extrapolated'",),
    "surface_hydrostatic": ("numerics.surface_pressure='hydrostatic'",),
    "gc+surface_hydrostatic": ("numerics.gradient_correction=True",
                               "numerics.surface_pressure='hydrostatic'"),
    "gc+hs": ("numerics.gradient_correction=True", "numerics.source_term='hs'"),
    "gc+shifting": ("numerics.gradient_correction=True", "numerics.shifting='lind2012'"),
    "wet_wall+cmps+hs": ("numerics.wall_boundary='wet_wall'", "numerics.pressure_gradient='cmps'",
                         "numerics.source_term='hs'"),
    "gc+asymmetry": ("numerics.gradient_correction=True", "numerics.free_surface='asymmetry'"),
    "gc+wet_wall": ("numerics.gradient_correction=True", "numerics.wall_boundary='wet_wall'"),
    "gc+wet_wall+hs+asymmetry": ("numerics.gradient_correction=True",
                                 "numerics.wall_boundary='wet_wall'", "numerics.source_term='hs'",
                                 "numerics.free_surface='asymmetry'"),
    "collision_0.8": ("numerics.collision_distance=0.8",),
    "gc+collision_0.8": ("numerics.gradient_correction=True", "numerics.collision_distance=0.8"),
    # the still-water set (docs/validation.md, "Particle pairing and the collision distance")
    "gc+collision_0.8+surface+kappa": ("numerics.gradient_correction=True",
                                       "numerics.collision_distance=0.8",
                                       "numerics.surface_pressure='hydrostatic'",
                                       "numerics.compressibility=1e-8"),
}

COLUMNS = ("option", "buchner_status", "rise_T", "plateau_rel", "peak_rel", "noise",
           "zero_fraction", "buchner_ms_per_step", "still_status", "floor_min", "floor_max",
           "mean_speed_end", "still_ms_per_step", "front_status", "front_mm_rms",
           "front_mm_rel_at_T1", "front_ms_per_step")


def _ms(res) -> float:
    return 1e3 * res.wall_time / res.steps if res.steps else math.nan


def measure(name: str, device: str = "cpu", still_seconds: float = 3.0, l0: float = 0.02) -> dict:
    overrides = OPTIONS[name]
    row = {"option": name}
    b = buchner(overrides=overrides, device=device, l0=l0)
    row.update(buchner_status=b.status, buchner_ms_per_step=_ms(b),
               **{k: b.metrics.get(k, math.nan) for k in ("rise_T", "plateau_rel", "peak_rel",
                                                          "noise", "zero_fraction")})
    h = hydrostatic_long(dim=2, overrides=overrides, device=device, t_end=still_seconds)
    row.update(still_status=h.status, still_ms_per_step=_ms(h),
               **{k: h.metrics.get(k, math.nan) for k in ("floor_min", "floor_max",
                                                          "mean_speed_end")})
    d = dambreak(dim=2, overrides=overrides, device=device)
    row.update(front_status=d.status, front_ms_per_step=_ms(d),
               **{k: d.metrics.get(k, math.nan) for k in ("front_mm_rms", "front_mm_rel_at_T1")})
    return row
