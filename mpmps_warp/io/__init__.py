"""Outputs of a run (recorders). The CLI asks this package for its options and observers.

An observer gets ``on_step(sim, info)`` after every step and ``on_finish(sim, error)`` once at the
end, also when the run stops on an error or Ctrl-C; it must leave its file valid then.
"""

from __future__ import annotations


def add_arguments(parser) -> None:
    """Register the output options (``--rrd``, ``--h5``, checkpoints) on the CLI's parser."""


def check_outputs(args) -> None:
    """Fail before the run starts (ScenarioError) if an output path cannot be written."""


def observers_from_args(args, sim) -> list:
    """The recorders the command line asked for."""
    return []
