"""Command line: ``uavform <command>`` (airframe, run, stability, covariance, montecarlo,
plot, view). Exit codes: 0 ok, 1 failed run or analysis, 2 bad input.

One module per command; ``common`` holds the scenario loader, the shared scenario options
and the mapping of errors to exit codes. The library modules know nothing of argparse.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from . import airframe, covariance, design, montecarlo, run, stability, view
from .common import run_command

_COMMANDS = (airframe, run, stability, covariance, design, montecarlo, view)


def build_parser() -> argparse.ArgumentParser:
    """The ``uavform`` argument parser with every command."""
    parser = argparse.ArgumentParser(prog="uavform", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for module in _COMMANDS:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``uavform`` script; returns the exit code."""
    args = build_parser().parse_args(argv)
    return run_command(args.command, args.func, args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

__all__ = ["build_parser", "main"]
