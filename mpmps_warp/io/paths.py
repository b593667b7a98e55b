"""Output paths: checks before the run, atomic replacement, a free-space guard during the run."""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from ..errors import MPSError, ScenarioError

MIN_FREE_BYTES = 16 * 1024 * 1024  # below this on an output's volume the run stops cleanly


class OutputError(MPSError):
    """An output file could not be written mid-run. The run stopped cleanly; everything written
    before (recording, snapshots, last checkpoint) is still valid."""

    exit_code = 1


def _mib(n: float) -> str:
    return f"{n / 2**20:.1f} MiB"


def check_writable(path, option: str) -> None:
    """Raise a one-line ScenarioError naming the problem and the fix if ``path`` cannot be
    created or overwritten: missing or non-folder parent, a folder at the path, no permission,
    read-only file system, (almost) full disk."""
    text = str(path)
    if not text.strip():
        raise ScenarioError("empty output path", field=option, fix=f"e.g. {option} out.h5")
    p = Path(text).expanduser()
    parent = p.parent
    if p.is_dir():
        raise ScenarioError(f"{text!r} is a folder, not a file", field=option,
                            fix=f"give a file name, e.g. {option} {p / ('out' + (p.suffix or '.h5'))}")
    if not parent.exists():
        raise ScenarioError(f"folder {str(parent)!r} for {text!r} does not exist", field=option,
                            fix=f"create it first (mkdir -p {parent}) or choose another path")
    if not parent.is_dir():
        raise ScenarioError(f"{str(parent)!r} (in {text!r}) is a file, not a folder", field=option,
                            fix="choose a path inside an existing folder")
    if p.exists() and not os.access(p, os.W_OK):
        raise ScenarioError(f"no permission to overwrite {text!r}", field=option,
                            fix="choose another file name or fix the file's permissions")
    try:
        with tempfile.NamedTemporaryFile(dir=parent, prefix=f".{p.name}.probe-") as f:
            f.write(b"x")
            f.flush()
    except OSError as exc:
        raise ScenarioError(f"cannot write in folder {str(parent)!r}: {exc.strerror or exc}",
                            field=option,
                            fix="choose a writable folder or fix its permissions") from exc
    free = shutil.disk_usage(parent).free
    if free < MIN_FREE_BYTES:
        raise ScenarioError(f"only {_mib(free)} free on the disk of {str(parent)!r}", field=option,
                            fix="free some disk space or write to another disk")


def check_readable(path, option: str) -> None:
    p = Path(str(path)).expanduser()
    if not p.exists():
        raise ScenarioError(f"file {str(path)!r} does not exist", field=option,
                            fix="give the path of a checkpoint written with --checkpoint-every")
    if p.is_dir():
        raise ScenarioError(f"{str(path)!r} is a folder", field=option,
                            fix="give the checkpoint file, e.g. checkpoint.h5")
    if not os.access(p, os.R_OK):
        raise ScenarioError(f"no permission to read {str(path)!r}", field=option,
                            fix="fix the file's permissions")


def temp_path_for(path) -> Path:
    """A temporary name in the same folder (so the final rename is atomic)."""
    p = Path(path)
    return p.with_name(f".{p.name}.tmp-{os.getpid()}")


def replace_atomically(tmp, path) -> None:
    """fsync ``tmp``, rename it over ``path`` and fsync the folder: after a crash either the old
    or the new file is there, complete."""
    fd = os.open(tmp, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)
    os.replace(tmp, path)
    try:
        dfd = os.open(Path(path).parent, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(dfd)
    except OSError:
        pass
    finally:
        os.close(dfd)


class DiskGuard:
    """Observer that stops the run cleanly (OutputError) before an output's disk runs full, so the
    files written so far stay valid (Rerun's file sink cannot report a full disk itself)."""

    def __init__(self, paths, min_free: int = MIN_FREE_BYTES, every: int = 10):
        self.folders = sorted({str(Path(p).expanduser().resolve().parent) for p in paths})
        self.min_free = min_free
        self.every = every

    def on_step(self, sim, info) -> None:
        if info.step % self.every:
            return
        for folder in self.folders:
            free = shutil.disk_usage(folder).free
            if free < self.min_free:
                raise OutputError(f"step {info.step}: only {_mib(free)} left on the disk of "
                                  f"{folder}; stopped before the outputs fill it (what was "
                                  "written so far is valid; fix: free disk space and restart "
                                  "from the last checkpoint)")

    def on_finish(self, sim, error) -> None:
        pass
