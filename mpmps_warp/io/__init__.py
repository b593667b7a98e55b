"""Outputs of a run (recorders). The CLI asks this package for its options and observers.

An observer gets ``on_step(sim, info)`` after every step and ``on_finish(sim, error)`` once at the
end, also when the run stops on an error or Ctrl-C; it must leave its file valid then.

    --rrd out.rrd [--log-every K]     Rerun recording (io/rerun_recorder.py, read back: io/rrd.py)
    --h5 out.h5 [--h5-every N]        HDF5 snapshots + XDMF sidecar out.xdmf (io/hdf5.py, io/xdmf.py)
    --checkpoint-every N [--checkpoint ckpt.h5]   restartable checkpoints (io/checkpoint.py)
    --restart ckpt.h5                 continue a run from a checkpoint

Rerun and h5py are imported only when their option is used (a machine may lack one of them).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ScenarioError
from .paths import DiskGuard, OutputError, check_readable, check_writable

RRD_FIELDS = ("pressure", "speed")


def add_arguments(parser) -> None:
    """Register the output options (``--rrd``, ``--h5``, checkpoints) on the CLI's parser."""
    g = parser.add_argument_group("recording and restart")
    g.add_argument("--rrd", metavar="OUT.rrd", default=None,
                   help="record a Rerun stream (particles, fields, time series); open it with "
                        "`rerun OUT.rrd`")
    g.add_argument("--log-every", type=int, default=1, metavar="K",
                   help="record the particles and time series of every K-th step (default 1)")
    g.add_argument("--rrd-fields", default=",".join(RRD_FIELDS), metavar="LIST",
                   help="colour-mapped particle views in the recording: comma list of "
                        f"{', '.join(RRD_FIELDS)}, or none (default: all)")
    g.add_argument("--h5", metavar="OUT.h5", default=None,
                   help="write HDF5 snapshots (all particle fields, units, scene) and an XDMF "
                        "sidecar OUT.xdmf for ParaView")
    g.add_argument("--h5-every", type=int, default=10, metavar="N",
                   help="write a snapshot every N steps (default 10; the first and last state "
                        "always)")
    g.add_argument("--checkpoint", metavar="CKPT.h5", default=None,
                   help="checkpoint file (default checkpoint.h5 with --checkpoint-every); "
                        "written atomically, the final state too")
    g.add_argument("--checkpoint-every", type=int, default=None, metavar="N",
                   help="write a restartable checkpoint every N steps")
    g.add_argument("--restart", metavar="CKPT.h5", default=None,
                   help="continue from a checkpoint written by --checkpoint-every")


def _rrd_fields(text: str) -> tuple:
    if text is None:
        return RRD_FIELDS
    items = [t.strip() for t in str(text).split(",") if t.strip()]
    if items == ["none"]:
        return ()
    bad = [t for t in items if t not in RRD_FIELDS]
    if bad:
        raise ScenarioError(f"unknown field {bad[0]!r}", field="--rrd-fields",
                            fix=f"use a comma list of {', '.join(RRD_FIELDS)}, or none")
    return tuple(dict.fromkeys(items))


def _checkpoint_path(args) -> str | None:
    path = getattr(args, "checkpoint", None)
    if path is None and getattr(args, "checkpoint_every", None) is not None:
        path = "checkpoint.h5"
    return path


def _need_module(name: str, option: str, package: str) -> None:
    import importlib.util

    if importlib.util.find_spec(name) is None:
        raise ScenarioError(f"{option} needs the Python package {package}, which is not installed",
                            field=option, fix=f"pip install {package}, or drop {option}")


def check_outputs(args) -> None:
    """Fail before the run starts (ScenarioError) if an output path cannot be written."""
    for opt, value in (("--log-every", args.log_every), ("--h5-every", args.h5_every),
                       ("--checkpoint-every", args.checkpoint_every)):
        if value is not None and value < 1:
            raise ScenarioError(f"must be a number of steps >= 1, got {value}", field=opt,
                                fix=f"e.g. {opt} 10")
    _rrd_fields(args.rrd_fields)
    ckpt = _checkpoint_path(args)
    outputs = [(o, p) for o, p in (("--rrd", args.rrd), ("--h5", args.h5), ("--checkpoint", ckpt))
               if p is not None]
    if args.rrd is not None:
        _need_module("rerun", "--rrd", "rerun-sdk==0.41.0")
    if args.h5 is not None or ckpt is not None or args.restart is not None:
        _need_module("h5py", "--h5" if args.h5 else ("--restart" if args.restart else "--checkpoint"),
                     "h5py")
    seen = {}
    for opt, path in outputs:
        resolved = Path(path).expanduser().resolve()
        if resolved in seen:
            raise ScenarioError(f"{opt} and {seen[resolved]} both write {path}", field=opt,
                                fix="give each output its own file")
        seen[resolved] = opt
        check_writable(path, opt)
    if args.h5 is not None:
        from .xdmf import sidecar_path

        xdmf = sidecar_path(args.h5)
        if Path(xdmf).resolve() in seen:
            raise ScenarioError(f"the XDMF sidecar {xdmf} of --h5 collides with "
                                f"{seen[Path(xdmf).resolve()]}", field="--h5",
                                fix="give the outputs different names")
        check_writable(xdmf, "--h5 (XDMF sidecar)")
    if args.restart is not None:
        check_readable(args.restart, "--restart")


def restore_from_args(args, sim) -> None:
    """``--restart ckpt.h5``: load the checkpoint into the freshly built simulation (refuses one
    from another scene with a ScenarioError)."""
    if getattr(args, "restart", None) is None:
        return
    from .checkpoint import restore

    info = restore(sim, args.restart)
    print(f"restarted from {args.restart}: step {info['step']}, t = {info['time']:.6g} s",
          file=sys.stderr)


def observers_from_args(args, sim) -> list:
    """The recorders the command line asked for."""
    observers = []
    paths = []
    try:
        if args.rrd is not None:
            from .rerun_recorder import RerunRecorder

            observers.append(RerunRecorder(sim, args.rrd, every=args.log_every,
                                           fields=_rrd_fields(args.rrd_fields)))
            paths.append(args.rrd)
        if args.h5 is not None:
            from .hdf5 import SnapshotWriter

            observers.append(SnapshotWriter(sim, args.h5, every=args.h5_every))
            paths.append(args.h5)
        ckpt = _checkpoint_path(args)
        if ckpt is not None:
            from .checkpoint import CheckpointWriter

            observers.append(CheckpointWriter(sim, ckpt, every=args.checkpoint_every))
            paths.append(ckpt)
    except BaseException as exc:
        for o in observers:  # close what was opened
            o.on_finish(sim, exc)
        if isinstance(exc, OSError):
            raise OutputError(f"cannot start the outputs: {exc}") from exc
        raise
    if paths:
        observers.insert(0, DiskGuard(paths))
    return observers


__all__ = ["OutputError", "add_arguments", "check_outputs", "observers_from_args",
           "restore_from_args"]
