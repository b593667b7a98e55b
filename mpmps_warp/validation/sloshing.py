"""The standing wave (first sloshing mode) of scenarios/standing_wave.py: period and damping.

A closed tank [0, L] x [0, h] whose free surface starts at rest as eta = a cos(k x), k = pi / L.
Linear theory (Dean & Dalrymple 1991, ch. 4): omega^2 = g k tanh(kh), and an interior viscous
decay of the amplitude as exp(-2 nu k^2 t) (Lamb 1932, section 348), 2 nu k^2 T = 9e-5 per period
for the default case: anything measurably larger is the scheme's damping.

Two measures of the first-mode amplitude are taken after every step:

- **a_cm**, from the liquid's horizontal centre of mass. In 2D (and per unit width in 3D) with a
  flat bed, M x_cm = rho int x (h + eta) dx, and eta = sum_n a_n cos(n pi x / L) gives
  x_cm - L / 2 = -(2 L / (pi^2 h)) (a_1 + a_3 / 9 + a_5 / 25 + ...), so
  a_cm = -(x_cm - L / 2) pi^2 h / (2 L) is the first mode's amplitude up to a ninth of the third
  mode's. It uses every particle, so it carries none of the free surface's l0 roughness.
- **a_surface**, the cos(k x) coefficient of the least-squares fit c + a_1 cos(kx) + a_2 cos(2kx)
  to the free surface: the top edge (highest centre + l0/2) of the liquid in each l0-wide column.

:func:`fit_damped` fits a(t) = A exp(-delta t) cos(omega t + phi) + c over a window; the period
is 2 pi / omega and the damping per period 1 - exp(-delta T) (the fraction of the amplitude lost
in one period; delta T is the logarithmic decrement). :func:`peak_decay` gives the same from the
successive extrema, without assuming an exponential.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..waves import G


def linear_period(depth: float, length: float, g: float = G) -> float:
    """First sloshing mode of a tank ``length`` long in ``depth`` of water: 2 pi / omega,
    omega^2 = g k tanh(kh), k = pi / length."""
    k = math.pi / length
    return 2.0 * math.pi / math.sqrt(g * k * math.tanh(k * depth))


def viscous_damping_per_period(depth: float, length: float, nu: float, g: float = G) -> float:
    """1 - exp(-2 nu k^2 T): the interior (irrotational) viscous loss of amplitude per period;
    the wall boundary layers, not resolved at any l0 used here, are not in it."""
    k = math.pi / length
    return 1.0 - math.exp(-2.0 * nu * k * k * linear_period(depth, length, g))


def mode_amplitude_cm(x: np.ndarray, depth: float, length: float, x0: float = 0.0) -> float:
    """a_cm from the liquid particles' x coordinates (equal masses), the tank from x0 to
    x0 + length (see the module's docstring)."""
    xc = float(np.mean(x)) - (x0 + 0.5 * length)
    return -xc * math.pi ** 2 * depth / (2.0 * length)


def surface_profile(pos: np.ndarray, l0: float, length: float, x0: float = 0.0):
    """(x, z_top) of the l0-wide columns that hold liquid: the column's centre and the top
    edge (highest particle centre + l0 / 2) of its liquid. ``pos``: (N, dim) liquid positions,
    the last axis vertical."""
    n = max(int(round(length / l0)), 1)
    col = np.clip(((pos[:, 0] - x0) / l0).astype(np.int64), 0, n - 1)
    top = np.full(n, -np.inf)
    np.maximum.at(top, col, pos[:, -1])
    ok = np.isfinite(top)
    return x0 + (np.arange(n)[ok] + 0.5) * l0, top[ok] + 0.5 * l0


def mode_amplitude_surface(pos: np.ndarray, l0: float, length: float, x0: float = 0.0) -> float:
    """a_surface: the cos(pi x / L) coefficient of the fit c + a_1 cos(kx) + a_2 cos(2kx) to the
    columns' top edges (:func:`surface_profile`)."""
    x, z = surface_profile(pos, l0, length, x0)
    k = math.pi / length
    a = np.stack([np.ones_like(x), np.cos(k * (x - x0)), np.cos(2 * k * (x - x0))], axis=1)
    return float(np.linalg.lstsq(a, z, rcond=None)[0][1])


def fit_damped(t, a, period_guess: float, t0: float = 0.0, t1: float | None = None) -> dict:
    """Least-squares fit of a(t) = A exp(-delta t) cos(omega t + phi) + c over [t0, t1].

    Returns period, delta [1/s], damping_per_period = 1 - exp(-delta T), log_decrement = delta
    T, amplitude A (at t = 0), offset c and the fit's RMS residual (nan everywhere when the fit
    fails)."""
    from scipy.optimize import curve_fit

    t, a = np.asarray(t, dtype=float), np.asarray(a, dtype=float)
    sel = (t >= t0) & (t <= (t[-1] if t1 is None else t1))
    ts, ys = t[sel], a[sel]
    nan = {"period": math.nan, "delta": math.nan, "damping_per_period": math.nan,
           "log_decrement": math.nan, "amplitude": math.nan, "offset": math.nan,
           "rms_residual": math.nan}
    if ts.size < 10:
        return nan

    def model(tt, amp, delta, omega, phi, c):
        return amp * np.exp(-delta * tt) * np.cos(omega * tt + phi) + c

    omega0 = 2.0 * math.pi / period_guess
    # a linear fit at omega0 gives the starting amplitude and phase
    m = np.stack([np.cos(omega0 * ts), -np.sin(omega0 * ts), np.ones_like(ts)], axis=1)
    cc, ss, c0 = np.linalg.lstsq(m, ys, rcond=None)[0]
    p0 = [math.hypot(cc, ss), 0.0, omega0, math.atan2(ss, cc), c0]
    try:
        p, _ = curve_fit(model, ts, ys, p0=p0, maxfev=20000)
    except (RuntimeError, ValueError):
        return nan
    amp, delta, omega, phi, c = p
    if amp < 0:
        amp, phi = -amp, phi + math.pi
    period = 2.0 * math.pi / abs(omega)
    return {"period": float(period), "delta": float(delta),
            "damping_per_period": float(1.0 - math.exp(-delta * period)),
            "log_decrement": float(delta * period), "amplitude": float(amp), "offset": float(c),
            "rms_residual": float(np.sqrt(np.mean((model(ts, *p) - ys) ** 2)))}


def peak_decay(t, a, period: float, offset: float = 0.0) -> dict:
    """The successive extrema of a(t) - offset (one per half period, found as the largest |a| in
    each half-period window from t = 0): their times and magnitudes, and the damping per period
    from the fit log|a| = b - delta t through them."""
    t, a = np.asarray(t, dtype=float), np.asarray(a, dtype=float) - offset
    half = 0.5 * period
    times, mags = [], []
    start = t[0] - 0.25 * period  # windows centred on the extrema of a cosine starting at t = 0
    k = 0
    while start + (k + 1) * half <= t[-1] + 1e-12:
        sel = (t >= start + k * half) & (t < start + (k + 1) * half)
        if sel.any():
            i = np.flatnonzero(sel)[np.argmax(np.abs(a[sel]))]
            times.append(float(t[i]))
            mags.append(float(abs(a[i])))
        k += 1
    out = {"times": times, "magnitudes": mags, "damping_per_period": math.nan}
    if len(mags) >= 3 and min(mags) > 0:
        slope = np.polyfit(times, np.log(mags), 1)[0]
        out["damping_per_period"] = float(1.0 - math.exp(slope * period))
    return out


class SloshingProbe:
    """Observer (``on_step``): t, a_cm, a_surface, kinetic and total energy after every step;
    ``initial`` (N, dim) liquid positions give the t = 0 row."""

    def __init__(self, depth: float, length: float, l0: float, initial: np.ndarray):
        self.depth, self.length, self.l0 = depth, length, l0
        self.rows = []
        self._add(0.0, np.asarray(initial, dtype=float), math.nan, math.nan)

    def _add(self, t, pos, kinetic, energy) -> None:
        self.rows.append((t, mode_amplitude_cm(pos[:, 0], self.depth, self.length),
                          mode_amplitude_surface(pos, self.l0, self.length), kinetic, energy))

    def on_step(self, sim, info) -> None:
        self._add(info.time, sim.liquid_positions()[:, : sim.scene.dim], info.kinetic_energy,
                  info.energy)

    def series(self) -> dict:
        arr = np.asarray(self.rows, dtype=float)
        return {"t": arr[:, 0], "a_cm": arr[:, 1], "a_surface": arr[:, 2],
                "kinetic_energy": arr[:, 3], "energy": arr[:, 4]}


def run(params: dict | None = None, overrides=(), device: str = "cpu", dim: int = 2,
        fit_from: float = 0.5, keep_series: bool = True) -> dict:
    """Run scenarios/standing_wave.py with scenario ``params`` ({name: value}) and ``--set``
    ``overrides`` ("numerics.x=value"); fit period and damping from ``fit_from`` periods on.

    Returns a dict: settings, status, cost (wall time, steps, particles), the linear theory,
    per measure (a_cm, a_surface) the exponential fit and the extrema's decay, the mean kinetic
    energy over the last period (J, J/m in 2D) and the matching RMS speed sqrt(2 KE / M) of the
    liquid (m/s: what is left of the wave plus the particles' noise); with ``keep_series`` the
    sampled series too."""
    from ..geometry import liquid_points
    from .cases import load, run_case

    params = dict(params or {})
    scene = load("standing_wave", dim, overrides=tuple(overrides),
                 params=tuple(f"{k}={v}" for k, v in params.items()))
    block = scene.blocks[0]
    depth = block.upper[-1] - block.lower[-1]
    length = block.upper[0] - block.lower[0]
    nu = scene.phases[0].kinematic_viscosity if scene.physics.viscosity else 0.0
    period0 = linear_period(depth, length)
    probe = SloshingProbe(depth, length, scene.numerics.l0, liquid_points(scene)[0])
    start = time.perf_counter()
    res, sim = run_case("standing-wave", scene, scene.t_end, device=device, observers=[probe],
                        settings={"params": params, "overrides": list(overrides)})
    out = {"params": params, "overrides": list(overrides), "status": res.status,
           "cause": res.cause, "device": res.device, "code": res.settings.get("code"),
           "particles": res.particles, "steps": res.steps, "t_reached": res.t_reached,
           "wall_time": res.wall_time, "elapsed": time.perf_counter() - start,
           "l0": scene.numerics.l0, "depth": depth, "length": length,
           "amplitude": block.amplitude, "period_linear": period0,
           "viscous_damping_per_period": (viscous_damping_per_period(depth, length, nu)
                                          if nu > 0 else 0.0)}
    if res.t_reached < fit_from * period0 + 2.0 * period0:  # under two periods to fit
        return out
    s = probe.series()
    for name in ("a_cm", "a_surface"):
        fit = fit_damped(s["t"], s[name], period0, t0=fit_from * period0)
        fit["period_error"] = (fit["period"] / period0 - 1.0) if math.isfinite(fit["period"]) \
            else math.nan
        peaks = peak_decay(s["t"], s[name], period0,
                           fit["offset"] if math.isfinite(fit["offset"]) else 0.0)
        out[name] = {"fit": fit, "peaks": peaks, "initial": float(s[name][0])}
    last = s["t"] >= s["t"][-1] - period0  # the last period: what is left of the wave + noise
    mass = scene.phases[0].density * res.particles * scene.numerics.l0 ** dim
    out["kinetic_last_period"] = float(np.nanmean(s["kinetic_energy"][last]))
    out["v_rms_last_period"] = math.sqrt(2.0 * out["kinetic_last_period"] / mass)
    if keep_series:
        out["series"] = {k: np.round(v, 8).tolist() for k, v in s.items()}
    return out
