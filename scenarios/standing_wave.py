"""A standing wave (linear sloshing, first mode) in a closed rectangular tank: the scheme's wave
damping without a wavemaker or an absorber.

Still water of depth h = 0.2 m fills a tank L = 0.4 m long (k = pi / L, kh = pi / 2); the free
surface starts at rest as eta = a cos(k x) (a crest at x = 0, a trough at x = L) with
a = ``amplitude`` (0.02 m = 0.1 h by default) and is left to slosh. Linear theory: omega^2 =
g k tanh(kh), T = 0.7474 s here, and an amplitude decaying as exp(-2 nu k^2 t) in the interior
(nu = 1e-6 m^2/s: 0.009 % per period; tools/wave_damping.py prints the estimate). l0 = h /
``per_depth`` (20: 800 liquid particles in 2D), the numerics of the wave flumes
(motion.wave_flume: dt_max = 0.25 l0 / sqrt(g h), multigrid PPE), so the damping measured here is
the flume's scheme at the same resolution per depth. Gauges at both ends (WaterGauge, x = l0 / 2
and L - l0 / 2).

    python -m mpmps_warp scenarios/standing_wave.py --series sloshing.csv
    python -m mpmps_warp scenarios/standing_wave.py --param per_depth=10 --param amplitude=0.01
    python tools/wave_damping.py --out out/damping            # period and damping per period

docs/waves.md ("Standing-wave damping") reports the measured period and damping.
"""

import math

from mpmps_warp import FluidWaveBlock, Numerics, Phase, Scene, Tank, WaterGauge
from mpmps_warp import waves

DEPTH = 0.2  # m
LENGTH = 0.4  # m, first mode: wavelength 2 L
THICKNESS = 0.1  # m, 3D only


def scene(dim: int = 2, per_depth: int = 20, amplitude: float = 0.02, depth: float = DEPTH,
          length: float = LENGTH, periods: float = 6.0) -> Scene:
    """``amplitude``: a [m] of eta = a cos(pi x / L) at t = 0; ``periods``: t_end in linear-theory
    periods of the first mode."""
    l0 = depth / per_depth
    k = math.pi / length
    period = 2.0 * math.pi / math.sqrt(waves.G * k * math.tanh(k * depth))
    height = depth + abs(amplitude) + max(0.25 * depth, 4 * l0)  # room for the crest
    height = math.ceil(height / l0 - 1e-9) * l0
    if dim == 3:
        lower, upper = (0.0, 0.0, 0.0), (length, THICKNESS, depth)
        tank_upper = (length, THICKNESS, height)
        gauges = [WaterGauge("eta_left", (0.5 * l0, 0.5 * THICKNESS)),
                  WaterGauge("eta_right", (length - 0.5 * l0, 0.5 * THICKNESS))]
    else:
        lower, upper, tank_upper = (0.0, 0.0), (length, depth), (length, height)
        gauges = [WaterGauge("eta_left", 0.5 * l0), WaterGauge("eta_right", length - 0.5 * l0)]
    return Scene(
        name=f"standing-wave-{dim}d",
        dim=dim,
        phases=[Phase("water", "liquid", density=1000.0, kinematic_viscosity=1.0e-6),
                Phase("wall", "solid", density=1000.0)],
        blocks=[FluidWaveBlock("water", lower, upper, amplitude=amplitude)],
        tank=Tank((0.0,) * dim, tank_upper),
        t_end=periods * period,
        numerics=Numerics(l0=l0, dt_max=0.25 * l0 / math.sqrt(waves.G * depth),
                          ppe_preconditioner="multigrid"),
        probes=gauges,
        description=f"first sloshing mode, a = {amplitude:g} m, h = {depth:g} m, L = {length:g} m "
                    f"(T = {period:.4f} s by linear theory)",
        reference="linear theory: omega^2 = g k tanh(kh), k = pi / L",
    )
