"""Read a recording back through Rerun's own API (rerun-sdk 0.41: ``rerun.chunk.RrdReader``).

    info = summary("out.rrd")                    entities, components, step and time ranges
    data = read_step("out.rrd", 120)             {entity: {component: array}} at step 120
    x = fluid_positions("out.rrd", 120)          (n_fluid, 3) float32 in the engine's order
    steps, times, values = series("out.rrd", "kinetic_energy")

A file whose run was killed has no footer; it is read all the same (Rerun falls back to a scan).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

_INDEX_COLUMNS = ("step", "sim_time", "log_time", "log_tick")


def _strip(path: str) -> str:
    return path.lstrip("/")


def load(path):
    """``(ChunkStore, has_footer)`` of the first recording in the file."""
    from rerun.chunk import RrdReader

    if not Path(path).exists():
        raise FileNotFoundError(f"no such recording: {path}")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        reader = RrdReader(str(path))
        store = reader.stream().collect()
    footer = not any("no footer" in str(w.message) for w in caught)
    return store, footer


def _chunks(store):
    for chunk in store.stream():
        yield chunk, chunk.to_record_batch()


def _value(scalar) -> np.ndarray | list:
    """One cell (one row of one component) as a numpy array."""
    import pyarrow as pa

    arr = scalar.values if hasattr(scalar, "values") else scalar
    if arr is None:
        return None
    if isinstance(arr.type, pa.FixedSizeListType):
        width = arr.type.list_size
        return arr.flatten().to_numpy(zero_copy_only=False).reshape(-1, width)
    if pa.types.is_struct(arr.type) or pa.types.is_string(arr.type) or \
            pa.types.is_large_string(arr.type) or pa.types.is_list(arr.type):
        return arr.to_pylist()
    return arr.to_numpy(zero_copy_only=False)


def _components(batch):
    return [n for n in batch.schema.names
            if n not in _INDEX_COLUMNS and not n.startswith("rerun.controls")]


def summary(path) -> dict:
    """What a recording holds: per entity its components, rows and step range; overall the logged
    steps and the ``sim_time`` range (s)."""
    store, footer = load(path)
    entities: dict = {}
    all_steps, all_times = set(), []
    for chunk, batch in _chunks(store):
        name = chunk.entity_path
        e = entities.setdefault(name, {"components": set(), "rows": 0, "static": False,
                                       "steps": set()})
        e["components"].update(_components(batch))
        e["rows"] += chunk.num_rows
        if chunk.is_static:
            e["static"] = True
            continue
        if "step" in batch.schema.names:
            steps = batch.column("step").to_numpy()
            e["steps"].update(int(s) for s in steps)
            all_steps.update(int(s) for s in steps)
        if "sim_time" in batch.schema.names:
            ns = batch.column("sim_time").cast("int64").to_numpy()
            all_times.extend(ns.tolist())
    out = {"path": str(path), "bytes": Path(path).stat().st_size, "footer": footer,
           "chunks": len(store), "entities": {}}
    for name in sorted(entities):
        e = entities[name]
        steps = sorted(e["steps"])
        out["entities"][name] = {"components": sorted(e["components"]), "rows": e["rows"],
                                 "static": e["static"] and not steps,
                                 "steps": (steps[0], steps[-1], len(steps)) if steps else None}
    steps = sorted(all_steps)
    out["steps"] = steps
    out["step_range"] = (steps[0], steps[-1]) if steps else None
    out["time_range"] = ((min(all_times) * 1e-9, max(all_times) * 1e-9) if all_times else None)
    return out


def read_step(path, step: int, entities=None, store=None) -> dict:
    """``{entity: {component: array}}`` of everything logged at ``step`` and of all static data
    (which holds at every step), plus ``{"sim_time": seconds}`` under the key ``"_time"``.
    ``entities``: restrict to these paths (with or without the leading slash)."""
    if store is None:
        store, _ = load(path)
    want = None if entities is None else {"/" + _strip(e) for e in entities}
    out: dict = {}
    static: dict = {}
    time = None
    found = False
    for chunk, batch in _chunks(store):
        name = chunk.entity_path
        if want is not None and name not in want:
            continue
        comps = _components(batch)
        if chunk.is_static:
            row = batch.num_rows - 1  # the latest static value wins
            for c in comps:
                if batch.column(c)[row].is_valid:
                    static.setdefault(name, {})[c] = _value(batch.column(c)[row])
            continue
        if "step" not in batch.schema.names:
            continue
        rows = np.flatnonzero(batch.column("step").to_numpy() == int(step))
        for row in rows:
            found = True
            if "sim_time" in batch.schema.names and time is None:
                time = batch.column("sim_time").cast("int64")[int(row)].as_py() * 1e-9
            for c in comps:
                cell = batch.column(c)[int(row)]
                if cell.is_valid:
                    out.setdefault(name, {})[c] = _value(cell)
    if not found:
        info = summary(path)
        raise KeyError(f"step {step} is not in {path} (steps {info['step_range']}, "
                       f"{len(info['steps'])} logged)")
    for name, comps in static.items():  # static data holds at every step
        for c, v in comps.items():
            out.setdefault(name, {}).setdefault(c, v)
    out["_time"] = time
    return out


def fluid_positions(path, step: int, store=None) -> np.ndarray:
    """Fluid particle positions (float32, m) at ``step`` in the engine's particle order,
    reassembled from the per-phase entities through their ``particle_index``."""
    data = read_step(path, step, store=store)
    parts = [(v["particle_index"], v["Points3D:positions"]) for k, v in data.items()
             if k.startswith("/world/") and k != "/world/solid" and isinstance(v, dict)
             and "Points3D:positions" in v and "particle_index" in v]
    if not parts:
        raise KeyError(f"no fluid particles at step {step} in {path}")
    n = sum(len(i) for i, _ in parts)
    x = np.full((n, 3), np.nan, dtype=np.float32)
    for idx, pos in parts:
        x[np.asarray(idx, dtype=np.int64)] = pos
    return x


def fluid_field(path, step: int, name: str, store=None) -> np.ndarray:
    """A per-particle fluid field (``pressure``, ``speed``) at ``step`` in the engine's order."""
    data = read_step(path, step, store=store)
    parts = [(v["particle_index"], v[name]) for k, v in data.items()
             if k.startswith("/world/") and isinstance(v, dict) and name in v
             and "particle_index" in v]
    n = sum(len(i) for i, _ in parts)
    out = np.full(n, np.nan)
    for idx, val in parts:
        out[np.asarray(idx, dtype=np.int64)] = val
    return out


def series(path, name: str, store=None):
    """``(steps, sim_times [s], values)`` of the scalar series ``/series/<name>``."""
    if store is None:
        store, _ = load(path)
    entity = f"/series/{name}"
    rows = []
    for chunk, batch in _chunks(store):
        if chunk.entity_path != entity or chunk.is_static:
            continue
        steps = batch.column("step").to_numpy()
        times = batch.column("sim_time").cast("int64").to_numpy() * 1e-9
        vals = batch.column("Scalars:scalars")
        for s, t, v in zip(steps, times, vals):
            if v.is_valid:
                rows.append((int(s), float(t), float(_value(v)[0])))
    rows.sort()
    if not rows:
        raise KeyError(f"no series {name!r} in {path}")
    s, t, v = zip(*rows)
    return np.array(s), np.array(t), np.array(v)
