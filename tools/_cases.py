"""Validation cases shared by tools/validate.py, tools/sweep.py and tests/test_validation.py.

Each case builds its scene from a scenario file, runs it (catching instability as a result, not a
crash), samples a probe every step and compares it with reference data from ``validation/``:

- ``dambreak-2d`` / ``dambreak-3d`` (scenarios/dambreak.py, dry bed, column a = 0.15 m, 2a high,
  tank 4a): surge front Z(T) = x_front / a at T = t sqrt(2 g / a) against Martin & Moyce 1952
  (n^2 = 2) and Koshizuka & Oka 1996; residual column height H(tau) = h / (2a) at
  tau = t sqrt(g / a) against Martin & Moyce. Run to the far-wall impact (T = 3.4).
- ``hydrostatic-2d`` / ``hydrostatic-3d`` (scenarios/hydrostatic.py, depth H = 0.3 m): pressure
  profile against rho g (H_s - z), floor (wall-particle) pressure against rho g H, pressure noise
  = standard deviation of p / (rho g H) over the bottom-row fluid particles in the settled window.
- ``wetbed-2d-0.1`` / ``wetbed-2d-0.45`` (scenarios/dambreak_wet.py): bore position against
  Stoker's wet-bed solution (constant bore speed c_m), until the bore nears the far wall.

Front conventions (the brief of probes.py): the dry-bed front is ``probes.front_position``, the
edge (centre + l0/2) of the liquid connected to the bulk. The wet-bed bore front is the downstream
end of the region whose *equivalent depth* (particle count of an l0-wide column x particle
volume / (l0 x width)) exceeds a quarter of Stoker's jump, hr + (h2 - hr) / 4 (the toe; the
mid-jump level is reported as well).
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

VALIDATION = ROOT / "validation"
SCENARIOS = ROOT / "scenarios"
G = 9.81  # m/s^2, as the scenarios use

# dry-bed dam break (scenarios/dambreak.py)
DAM_A = 0.15  # m, column width a
DAM_TANK = 0.60  # m, so Z_wall = 4
DAM_T_END = 3.4  # end of the comparison window in T = t sqrt(2g/a): the far-wall impact


# ---------------------------------------------------------------------- reference data
def read_reference(name: str) -> tuple[dict, list[str]]:
    """Columns of ``validation/<name>`` as float arrays, and its '#' header lines."""
    path = VALIDATION / name
    header, rows, cols = [], [], None
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            header.append(line[1:].strip())
        elif line.strip():
            if cols is None:
                cols = [c.strip() for c in line.split(",")]
            else:
                rows.append([float(v) for v in line.split(",")])
    data = np.array(rows, dtype=np.float64)
    return {c: data[:, k] for k, c in enumerate(cols)}, header


def martin_moyce_front():
    return read_reference("martin_moyce_1952_n2_2_front_ocellaris.csv")[0]


def martin_moyce_height():
    return read_reference("martin_moyce_1952_n2_2_height_ocellaris.csv")[0]


def koshizuka_oka_front():
    return read_reference("koshizuka_oka_1996_front_pysph.csv")[0]


def stoker(h0: float, hr: float, g: float = G) -> tuple[float, float]:
    """Stoker's wet-bed dam break: bore speed c_m (m/s) and middle depth h2 (m).

    Bore (shock) from the still layer hr into the middle state (h2, u2):
    mass u2 = c_m (1 - hr/h2), momentum c_m^2 = g h2 (h2 + hr) / (2 hr); the middle state lies on
    the rarefaction from the reservoir: u2 + 2 sqrt(g h2) = 2 sqrt(g h0).
    """
    from scipy.optimize import brentq

    if not 0.0 < hr < h0:
        raise ValueError(f"need 0 < hr < h0, got hr = {hr}, h0 = {h0}")

    def speed(h2):
        return math.sqrt(g * h2 * (h2 + hr) / (2.0 * hr))

    def residual(h2):
        return speed(h2) * (1.0 - hr / h2) + 2.0 * math.sqrt(g * h2) - 2.0 * math.sqrt(g * h0)

    h2 = brentq(residual, hr * (1.0 + 1e-12), h0, xtol=1e-14, rtol=1e-14)
    return speed(h2), h2


def stoker_tilupy_residual(c_m: float, h0: float, hr: float, g: float = G) -> float:
    """The implicit c_m equation as printed in validation/analytic_dam_break_hydrostatic.csv."""
    s = math.sqrt(1.0 + 8.0 * c_m ** 2 / (g * hr)) - 1.0
    return c_m * hr - hr * s * (c_m / 2.0 - math.sqrt(g * h0) + math.sqrt(g * hr / 2.0 * s))


# ---------------------------------------------------------------------- running
@dataclass
class CaseResult:
    """Outcome of one validation run. ``status`` is ok | unstable | error | aborted."""

    case: str
    status: str = "ok"
    cause: str = ""
    metrics: dict = field(default_factory=dict)
    table: list = field(default_factory=list)  # per reference point comparisons
    settings: dict = field(default_factory=dict)
    device: str = ""
    particles: int = 0  # fluid particles
    particles_total: int = 0  # fluid + wall + dummy
    steps: int = 0
    t_reached: float = 0.0  # s
    wall_time: float = 0.0  # s spent in Simulation.step (kernels + PPE), warm kernels
    elapsed: float = 0.0  # s including set-up and probes
    ppe_iterations_mean: float = 0.0
    ppe_iterations_max: int = 0
    max_courant: float = 0.0
    series: dict = field(default_factory=dict)  # arrays for plots (not saved to CSV)

    @property
    def particle_steps_per_s(self) -> float:
        return self.particles * self.steps / self.wall_time if self.wall_time > 0 else 0.0

    def to_json(self) -> dict:
        d = asdict(self)
        d["particle_steps_per_s"] = self.particle_steps_per_s
        d["series"] = {k: np.round(np.asarray(v, dtype=np.float64), 6).tolist()
                       for k, v in self.series.items()}  # plot data, 1e-6 is plenty
        return d


def quiet_warp():
    import warp as wp

    wp.config.log_level = wp.LOG_ERROR
    wp.config.quiet = True
    wp.init()
    return wp


def load(scenario: str, overrides=(), **kwargs):
    """Scene from scenarios/<scenario>.py's scene(**kwargs), with dotted --set overrides."""
    import runpy

    from mpmps_warp.scene import apply_override

    scene = runpy.run_path(str(SCENARIOS / f"{scenario}.py"))["scene"](**kwargs)
    for o in overrides:
        apply_override(scene, o)
    return scene.validate()


def code_version() -> str:
    """HEAD commit of the checkout, + '+dirty' when the engine (mpmps_warp/, scenarios/) has
    uncommitted changes: results record which engine produced them."""
    import subprocess

    try:
        head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "diff", "--quiet", "HEAD", "--",
                                "mpmps_warp", "scenarios"], timeout=10).returncode != 0
        return head + ("+dirty" if dirty else "") if head else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


_WARM = set()


def _warm_up(scene, device):
    """Compile/load the Warp modules of this (kernel, precision, solver) once per process, on a
    tiny still-water scene, so wall times measure stepping and not compilation."""
    from mpmps_warp import FluidBlock, Numerics, Phase, Scene, Tank
    from mpmps_warp.stepper import Simulation

    n = scene.numerics
    key = (str(device), n.kernel, n.precision, n.ppe_solver, scene.dim)
    if key in _WARM:
        return
    d = scene.dim
    lo, up = (0.0,) * d, (0.06,) * d
    tiny = Scene(name="warm-up", dim=d,
                 phases=[Phase("water", "liquid", 1000.0, 1e-6), Phase("wall", "solid", 1000.0)],
                 blocks=[FluidBlock("water", lo, up)], tank=Tank(lo, (0.06,) * (d - 1) + (0.08,)),
                 t_end=1.0, numerics=Numerics(l0=0.01, kernel=n.kernel, precision=n.precision,
                                              ppe_solver=n.ppe_solver))
    sim = Simulation(tiny, device)
    for _ in range(2):
        sim.step()
    _WARM.add(key)


def run(case: str, scene, t_end: float, device="cpu", on_step=None, max_wall: float | None = None,
        settings: dict | None = None) -> tuple[CaseResult, object]:
    """Run ``scene`` to ``t_end`` calling ``on_step(sim, info)``; never raises for instability.

    Returns the result skeleton (status, cost) and the Simulation (None if it could not be built).
    """
    from mpmps_warp.errors import MPSError, SimulationError
    from mpmps_warp.stepper import Simulation

    res = CaseResult(case=case, settings={**(settings or {}), "code": code_version()})
    start = time.perf_counter()
    sim = None
    try:
        _warm_up(scene, device)
        sim = Simulation(scene, device)
        res.device = f"{sim.device} ({sim.device.name}), {sim.scalar.__name__}, PPE {sim.solver}"
        m = sim.model
        res.particles, res.particles_total = m.n_fluid, m.n_total
        while sim.state.time < t_end - 1e-12:
            info = sim.step()
            if on_step is not None:
                on_step(sim, info)
            if max_wall is not None and sim.stats.wall_time > max_wall:
                res.status = "aborted"
                res.cause = (f"wall-time budget {max_wall:g} s spent at t = {sim.state.time:.4g} s "
                             f"of {t_end:.4g} s")
                break
    except SimulationError as exc:
        res.status = "unstable"
        res.cause = str(exc)
    except MPSError as exc:
        res.status = "error"
        res.cause = str(exc)
    except Exception as exc:  # noqa: BLE001 - a sweep records every failure as a result
        res.status = "error"
        res.cause = f"{type(exc).__name__}: {exc}"
    res.elapsed = time.perf_counter() - start
    if sim is not None:
        r = sim.stats
        res.steps, res.t_reached, res.wall_time = r.steps, sim.state.time, r.wall_time
        res.ppe_iterations_mean = r.ppe_iterations_total / r.steps if r.steps else 0.0
        res.ppe_iterations_max = r.ppe_iterations_max
        res.max_courant = r.max_courant
    return res, sim


def _rel_errors(sim_values, ref_values):
    sim_values, ref_values = np.asarray(sim_values), np.asarray(ref_values)
    return (sim_values - ref_values) / ref_values


def _summary(prefix: str, rel: np.ndarray) -> dict:
    rel = rel[np.isfinite(rel)]
    if rel.size == 0:
        return {f"{prefix}_rms": math.nan, f"{prefix}_max": math.nan, f"{prefix}_mean": math.nan}
    return {f"{prefix}_rms": float(np.sqrt(np.mean(rel ** 2))),
            f"{prefix}_max": float(np.max(np.abs(rel))),
            f"{prefix}_mean": float(np.mean(rel))}


# ---------------------------------------------------------------------- dry-bed dam break
def dambreak(dim: int = 2, overrides=(), device="cpu", t_end_T: float = DAM_T_END,
             t_end: float | None = None, max_wall=None) -> CaseResult:
    """Dry-bed dam break: front Z(T) vs Martin & Moyce and Koshizuka & Oka, H(tau) vs M & M.

    Runs to T = ``t_end_T`` (default: the far-wall impact), or ``t_end`` seconds if given; the
    errors are always taken over the reference points up to the impact (Z_data < tank / a).
    """
    from mpmps_warp import probes

    scene = load("dambreak", overrides, dim=dim)
    a, l0 = DAM_A, scene.numerics.l0
    t_scale = math.sqrt(2.0 * G / a)  # T = t * t_scale
    t_stop = t_end if t_end is not None else t_end_T / t_scale
    rows = []

    def on_step(sim, info):
        x = sim.fluid_positions()
        rows.append((info.time, probes.front_position(x, l0) / a,
                     probes.front_position(x, l0, connected=False) / a,
                     probes.column_height(x, l0, 0.0, dim) / (2.0 * a)))

    settings = {"dim": dim, "overrides": list(overrides)}
    res, _ = run(f"dambreak-{dim}d", scene, t_stop, device, on_step, max_wall, settings)
    s = np.array(rows, dtype=np.float64).reshape(-1, 4)
    t = np.concatenate([[0.0], s[:, 0]])
    front = np.concatenate([[1.0], s[:, 1]])
    front_max = np.concatenate([[1.0], s[:, 2]])
    height = np.concatenate([[1.0], s[:, 3]])
    T, tau = t * t_scale, t * math.sqrt(G / a)
    res.series = {"T": T, "Z": front, "Z_max": front_max, "tau": tau, "H": height}
    z_wall = DAM_TANK / a

    def sample(x_sim, y_sim, x_ref):
        """Simulated values at the reference abscissae (nan where the run did not get there)."""
        out = np.interp(x_ref, x_sim, y_sim)
        out[x_ref > x_sim[-1] + 1e-12] = np.nan
        return out

    mm, ko, mh = martin_moyce_front(), koshizuka_oka_front(), martin_moyce_height()
    keep = mm["Z"] < z_wall  # the experiment's tank was longer: points beyond 4a are unreachable
    z_mm = sample(T, front, mm["T"][keep])
    rel_mm = _rel_errors(z_mm, mm["Z"][keep])
    keep_ko = ko["T"] > 0
    z_ko = sample(T, front, ko["T"][keep_ko])
    rel_ko = _rel_errors(z_ko, ko["Z"][keep_ko])
    t_impact_tau = T[-1] / math.sqrt(2.0)  # tau = T / sqrt(2)
    keep_h = mh["tau"] <= min(t_impact_tau, DAM_T_END / math.sqrt(2.0))
    h_sim = sample(tau, height, mh["tau"][keep_h])
    rel_h = _rel_errors(h_sim, mh["H"][keep_h])

    m = {}
    m.update(_summary("front_mm", rel_mm))
    m.update(_summary("front_ko", rel_ko))
    m.update(_summary("height_mm", rel_h))
    m["front_mm_points"] = int(np.isfinite(rel_mm).sum())
    m["front_mm_points_expected"] = int(keep.sum())
    for T_probe in (1.0, 2.0, 3.0):
        z = float(sample(T, front, np.array([T_probe]))[0])
        z_ref = float(np.interp(T_probe, mm["T"], mm["Z"]))
        m[f"Z_at_T{T_probe:g}"] = z
        m[f"Z_mm_at_T{T_probe:g}"] = z_ref
        m[f"front_mm_rel_at_T{T_probe:g}"] = (z - z_ref) / z_ref
    # diagnostic only: the run shifted in time by the best constant delay (finite gate release)
    m.update(_best_delay(T, front, mm["T"][keep], mm["Z"][keep]))
    res.metrics = m
    res.table = (
        [{"ref": "Martin & Moyce Z", "x": float(x), "data": float(y), "sim": float(v),
          "rel": float(r)} for x, y, v, r in zip(mm["T"][keep], mm["Z"][keep], z_mm, rel_mm)]
        + [{"ref": "Koshizuka & Oka Z", "x": float(x), "data": float(y), "sim": float(v),
            "rel": float(r)} for x, y, v, r in zip(ko["T"][keep_ko], ko["Z"][keep_ko], z_ko, rel_ko)]
        + [{"ref": "Martin & Moyce H", "x": float(x), "data": float(y), "sim": float(v),
            "rel": float(r)} for x, y, v, r in zip(mh["tau"][keep_h], mh["H"][keep_h], h_sim, rel_h)]
    )
    return res


def _best_delay(T, Z, T_ref, Z_ref) -> dict:
    """RMS relative front error after delaying the simulation by the best constant dT >= 0."""
    best = (math.inf, 0.0)
    for dT in np.arange(0.0, 1.0001, 0.01):
        z = np.interp(T_ref - dT, T, Z, left=1.0)
        z[T_ref - dT > T[-1]] = np.nan
        rel = (z - Z_ref) / Z_ref
        rel = rel[np.isfinite(rel)]
        if rel.size:
            rms = float(np.sqrt(np.mean(rel ** 2)))
            if rms < best[0]:
                best = (rms, float(dT))
    return {"front_mm_rms_delayed": best[0], "best_delay_T": best[1]}


# ---------------------------------------------------------------------- hydrostatic tank
def hydrostatic(dim: int = 2, overrides=(), device="cpu", t_end: float = 0.5,
                window: tuple = (0.25, 0.5), max_wall=None) -> CaseResult:
    """Still water: time-averaged pressure profile, floor pressure and bottom-row noise."""
    scene = load("hydrostatic", overrides, dim=dim)
    l0 = scene.numerics.l0
    rho = scene.phase("water").density
    H = scene.blocks[0].upper[-1] - scene.tank.lower[-1]
    p_scale = rho * G * H
    samples = {"wall": [], "fluid": [], "z": [], "bottom": []}
    geo = {}

    def on_step(sim, info):
        m = sim.model
        if not geo:
            x_all = sim.state.positions.numpy()
            wall = x_all[m.n_fluid: m.n_pressure]
            inner = np.ones(len(wall), bool)
            for axis in range(dim - 1):
                inner &= (wall[:, axis] > scene.tank.lower[axis]) & (wall[:, axis] < scene.tank.upper[axis])
            geo["floor"] = m.n_fluid + np.flatnonzero(inner & (wall[:, dim - 1] < scene.tank.lower[-1]))
        if not (window[0] <= info.time <= window[1] + 1e-12):
            return
        p = sim.state.pressure.numpy().astype(np.float64)
        x = sim.fluid_positions()
        z = x[:, dim - 1]
        samples["wall"].append(p[geo["floor"]] / p_scale)
        samples["fluid"].append(p[: m.n_fluid] / p_scale)
        samples["z"].append(z)
        samples["bottom"].append(p[: m.n_fluid][z < l0] / p_scale)

    settings = {"dim": dim, "overrides": list(overrides), "window_s": list(window)}
    res, sim = run(f"hydrostatic-{dim}d", scene, t_end, device, on_step, max_wall, settings)
    if not samples["wall"]:
        res.metrics = {"floor_pressure_ratio": math.nan}
        if res.status == "ok":
            res.status, res.cause = "error", "no samples in the settling window"
        return res
    wall = np.concatenate(samples["wall"])
    bottom = np.concatenate(samples["bottom"])
    p_fluid = np.mean(samples["fluid"], axis=0)  # time average per particle
    z_fluid = np.mean(samples["z"], axis=0)
    H_s = H - 0.5 * l0  # centre of the top layer, where the free-surface p = 0 is imposed
    p_ref = (H_s - z_fluid) / H  # rho g (H_s - z) / (rho g H)
    err = p_fluid - p_ref
    z_all = np.concatenate(samples["z"])
    p_series = np.array(samples["fluid"])  # (samples, fluid particles)
    row = np.mean(np.array(samples["z"]), axis=0) < l0  # bottom-row particles (time-mean height)
    m = {
        "floor_pressure_ratio": float(np.mean(wall)),  # p_floor / (rho g H), target 1 +- 2 %
        "floor_pressure_error": float(np.mean(wall) - 1.0),
        "floor_pressure_std": float(np.std(wall)),
        "bottom_pressure_ratio": float(np.mean(bottom)),
        "bottom_pressure_expected": float(np.mean((H_s - z_all[z_all < l0]) / H)),
        # the noise figure: std of p / (rho g H) over all (particle, time) samples of the
        # bottom-row fluid particles in the settled window; its temporal part (std in time of each
        # particle, averaged) and spatial part (std over the particles of their time means)
        "pressure_noise": float(np.std(bottom)),
        "pressure_noise_temporal": float(np.mean(np.std(p_series[:, row], axis=0))),
        "pressure_noise_spatial": float(np.std(np.mean(p_series[:, row], axis=0))),
        "profile_rms": float(np.sqrt(np.mean(err ** 2))),  # in units of rho g H
        "profile_max": float(np.max(np.abs(err))),
        "profile_mean": float(np.mean(err)),
        "samples": len(samples["wall"]),
        "bottom_row_particles": int(row.sum()),
        "floor_wall_particles": int(len(geo["floor"])),
        "surface_drop_m": float(H_s - z_fluid.max()),  # settling of the top layer
    }
    res.metrics = m
    res.series = {"z": z_fluid, "p": p_fluid, "p_ref": p_ref, "H": [H], "l0": [l0],
                  "wall_mean": [float(np.mean(wall))]}
    # table: profile binned by layer
    layers = np.round((z_fluid - 0.5 * l0) / l0).astype(int)
    for k in np.unique(layers)[:: max(1, len(np.unique(layers)) // 10)]:
        sel = layers == k
        zk = float(np.mean(z_fluid[sel]))
        res.table.append({"ref": "rho g (H_s - z)", "x": zk / H, "data": float(np.mean(p_ref[sel])),
                          "sim": float(np.mean(p_fluid[sel])),
                          "rel": float(np.mean(err[sel]))})
    res.table.append({"ref": "floor rho g H", "x": -0.5 * l0 / H, "data": 1.0,
                      "sim": float(np.mean(wall)), "rel": float(np.mean(wall) - 1.0)})
    return res


# ---------------------------------------------------------------------- wet-bed dam break
WET_A = 0.15  # m, dam position (column width)
WET_H0 = 0.30  # m
WET_MARGIN = 0.10  # m, the comparison ends when Stoker's bore is this far from the far wall
WET_TOE = 0.25  # the bore's toe: where the depth exceeds hr + WET_TOE (h2 - hr)


def bore_front(x_fluid: np.ndarray, l0: float, dim: int, width: float, threshold: float,
               x_start: float) -> float:
    """Downstream end (m) of the region x >= x_start whose equivalent depth exceeds ``threshold``.

    Equivalent depth of an l0-wide column = particles in it x l0^dim / (l0 x width) (2D: per
    unit width, count x l0), so splashes add only their volume; it is smoothed over 3 columns
    (3 l0) against particle-count noise. Returns x_start if no column exceeds it.
    """
    x = np.asarray(x_fluid)[:, 0]
    x = x[x >= x_start]
    if x.size == 0:
        return float(x_start)
    bins = np.floor((x - x_start) / l0).astype(int)
    counts = np.bincount(bins).astype(np.float64)
    depth = counts * l0 ** dim / (l0 * (width if dim == 3 else 1.0))
    if depth.size >= 3:
        depth = np.convolve(np.concatenate([[depth[0]], depth, [depth[-1]]]),
                            np.ones(3) / 3.0, mode="valid")
    above = np.flatnonzero(depth > threshold)
    if above.size == 0:
        return float(x_start)
    return float(x_start + (above[-1] + 1) * l0)


def finite_reservoir_front(h0: float, hr: float, a: float, length: float, times, cells=1500,
                           g: float = G) -> np.ndarray:
    """Bore position (m) of the 1D shallow-water equations for *this* tank: reservoir [0, a] of
    depth h0, layer hr up to a wall at ``length`` (HLL finite volumes, reflective walls), at
    ``times``; the bore is where h crosses Stoker's mid-jump depth. It tells how long Stoker's
    infinite-reservoir solution describes the finite tank (the reflected rarefaction from the back
    wall slows the bore later)."""
    c_m, h2 = stoker(h0, hr, g)
    thr = hr + 0.5 * (h2 - hr)
    dx = length / cells
    x = (np.arange(cells) + 0.5) * dx
    h = np.where(x < a, h0, hr)
    hu = np.zeros(cells)
    times = np.sort(np.asarray(times, dtype=np.float64))
    out, t, k = np.full(times.size, np.nan), 0.0, 0
    while k < times.size:
        if t >= times[k] - 1e-12:
            idx = np.flatnonzero(h > thr)
            out[k] = x[idx[-1]] + 0.5 * dx if idx.size else a
            k += 1
            continue
        u = hu / h
        dt = min(0.4 * dx / float(np.max(np.abs(u) + np.sqrt(g * h))), times[k] - t)
        hl, hul = np.concatenate([[h[0]], h]), np.concatenate([[-hu[0]], hu])
        hr_, hur = np.concatenate([h, [h[-1]]]), np.concatenate([hu, [-hu[-1]]])
        ul, ur = hul / hl, hur / hr_
        sl = np.minimum(ul - np.sqrt(g * hl), ur - np.sqrt(g * hr_))
        sr = np.maximum(ul + np.sqrt(g * hl), ur + np.sqrt(g * hr_))
        fl = np.stack([hul, hul * ul + 0.5 * g * hl ** 2])
        fr = np.stack([hur, hur * ur + 0.5 * g * hr_ ** 2])
        ql, qr = np.stack([hl, hul]), np.stack([hr_, hur])
        f = np.where(sl >= 0, fl, np.where(sr <= 0, fr, (sr * fl - sl * fr + sl * sr * (qr - ql))
                                           / (sr - sl)))
        h = h - dt / dx * (f[0, 1:] - f[0, :-1])
        hu = hu - dt / dx * (f[1, 1:] - f[1, :-1])
        t += dt
    return out


def wetbed(ratio: float = 0.1, dim: int = 2, overrides=(), device="cpu", t_end: float | None = None,
           t_min: float | None = None, max_wall=None) -> CaseResult:
    """Wet-bed dam break: bore position against Stoker's constant bore speed c_m.

    The bore front is its *toe*: the downstream end of the water deeper than
    hr + WET_TOE (h2 - hr), a quarter of Stoker's jump (``bore_front``). The mid-jump level
    (hr + (h2 - hr) / 2) is reported too (``*_mid`` metrics): on an undular bore (hr/h0 = 0.45,
    bore Froude number 1.4) the water rises over about a quarter wavelength behind the toe, a
    dispersive effect shallow-water theory lacks, so the mid-jump level lags the toe.

    Errors: relative error of the distance the bore has run from the dam, (x_f - a) / (c_m t) - 1,
    at 0.02 s intervals from ``t_min`` (default 2 sqrt(h0 / g), once the column's vertical collapse
    has turned into a shallow-water flow) until Stoker's bore or the simulated toe is WET_MARGIN
    from the far wall (or ``t_end``); the bore speed is the least-squares slope of x_f(t) over that window."""
    scene = load("dambreak_wet", overrides, dim=dim, ratio=ratio)
    l0 = scene.numerics.l0
    tank = scene.tank.upper[0]
    layer = scene.blocks[1]
    hr = round((layer.upper[-1] - layer.lower[-1]) / l0) * l0  # the depth the lattice really has
    h0 = round((scene.blocks[0].upper[-1] - scene.blocks[0].lower[-1]) / l0) * l0
    width = scene.tank.upper[1] - scene.tank.lower[1] if dim == 3 else l0
    c_m, h2 = stoker(h0, hr)
    levels = {"": hr + WET_TOE * (h2 - hr), "_mid": hr + 0.5 * (h2 - hr)}
    t_wall = (tank - WET_MARGIN - WET_A) / c_m  # Stoker's bore WET_MARGIN short of the far wall
    t_stop = t_end if t_end is not None else t_wall
    t_first = t_min if t_min is not None else 2.0 * math.sqrt(h0 / G)
    rows = []

    def on_step(sim, info):
        x = sim.fluid_positions()
        rows.append([info.time] + [bore_front(x, l0, dim, width, lv, WET_A) for lv in levels.values()])

    settings = {"dim": dim, "ratio": ratio, "overrides": list(overrides)}
    res, _ = run(f"wetbed-{dim}d-{ratio:g}", scene, t_stop, device, on_step, max_wall, settings)
    s = np.array(rows, dtype=np.float64).reshape(-1, 1 + len(levels))
    t = np.concatenate([[0.0], s[:, 0]])
    res.series = {"t": t, "c_m": [c_m], "a": [WET_A], "h0": [h0], "hr": [hr], "h2": [h2]}
    # the window also ends when the simulated toe comes within WET_MARGIN of the far wall
    near = np.flatnonzero(s[:, 1] >= tank - WET_MARGIN) if len(s) else np.array([], int)
    t_last = min(t_stop, t[-1], s[near[0], 0] if near.size else math.inf)
    t_cmp = np.arange(t_first, t_last + 1e-9, 0.02)
    dist_ref = c_m * t_cmp
    m = {"c_m": c_m, "h2": h2, "hr": hr, "h0": h0, "ratio_effective": hr / h0,
         "toe_depth": levels[""], "mid_depth": levels["_mid"], "t_min": t_first,
         "t_max": float(t_cmp[-1]) if t_cmp.size else math.nan}
    x_toe = None
    for k, (suffix, _lv) in enumerate(levels.items()):
        xf = np.concatenate([[WET_A], s[:, 1 + k]])
        res.series["x_front" + suffix] = xf
        x_sim = np.interp(t_cmp, t, xf)
        rel = (x_sim - WET_A - dist_ref) / dist_ref
        summ = _summary("front_stoker", rel)
        m.update({key + suffix: v for key, v in summ.items()})
        if t_cmp.size:
            m["front_stoker_rel_end" + suffix] = float(rel[-1])  # at the end of the window
            # lag: how much later than Stoker's bore the simulated one reaches the same place
            m["lag_end_s" + suffix] = float(t_cmp[-1] - (x_sim[-1] - WET_A) / c_m)
        if t_cmp.size >= 3:
            slope = float(np.polyfit(t_cmp, x_sim, 1)[0])
            m["bore_speed" + suffix] = slope
            m["bore_speed_rel" + suffix] = slope / c_m - 1.0
        if not suffix:
            x_toe, rel_toe = x_sim, rel
    if t_cmp.size:
        # how well Stoker (infinite reservoir) describes this finite tank in shallow water
        x_swe = finite_reservoir_front(h0, hr, WET_A, tank, t_cmp)
        m["finite_reservoir_dev_max"] = float(np.max(np.abs((x_swe - WET_A) / dist_ref - 1.0)))
        res.series["t_swe"], res.series["x_swe"] = t_cmp, x_swe
    res.metrics = m
    if x_toe is not None:
        res.table = [{"ref": "Stoker x_f - a", "x": float(tt), "data": float(d),
                      "sim": float(xs - WET_A), "rel": float(r)}
                     for tt, d, xs, r in zip(t_cmp[::4], dist_ref[::4], x_toe[::4], rel_toe[::4])]
    return res


# ---------------------------------------------------------------------- registry
CASES = {
    "dambreak-2d": lambda **kw: dambreak(dim=2, **kw),
    "dambreak-3d": lambda **kw: dambreak(dim=3, **kw),
    "hydrostatic-2d": lambda **kw: hydrostatic(dim=2, **kw),
    "hydrostatic-3d": lambda **kw: hydrostatic(dim=3, **kw),
    "wetbed-2d-0.1": lambda **kw: wetbed(ratio=0.1, dim=2, **kw),
    "wetbed-2d-0.45": lambda **kw: wetbed(ratio=0.45, dim=2, **kw),
    "wetbed-3d-0.1": lambda **kw: wetbed(ratio=0.1, dim=3, **kw),
    "wetbed-3d-0.45": lambda **kw: wetbed(ratio=0.45, dim=3, **kw),
}
