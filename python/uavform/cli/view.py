"""``uavform view``: the interactive replay of a saved run (a netCDF file of ``uavform run
--out``) as one HTML file (docs/replay.md); ``add_replay_options`` and ``write_replay`` are
shared with ``uavform run --html``."""

from __future__ import annotations

import argparse
from typing import Any

from .._files import load_result
from ..montecarlo import MonteCarloResult
from ..simulation import SimulationResult
from .common import EXIT_OK


def add_replay_options(p: argparse.ArgumentParser, *, required: bool = False) -> None:
    """``--html FILE`` and the replay's decimation (:func:`uavform.replay.write_html`)."""
    p.add_argument(
        "--html",
        metavar="FILE.html",
        required=required,
        help="write an interactive 3-D replay of the run (one self-contained file)",
    )
    p.add_argument(
        "--max-frames",
        type=int,
        default=300,
        metavar="N",
        help="frames of the replay at most (default 300)",
    )
    p.add_argument("--trail", type=float, default=10.0, metavar="SECONDS",
                   help="length of the trail behind each UAV [s] (default 10)")  # fmt: skip


def write_replay(result: SimulationResult, args: argparse.Namespace) -> None:
    """The replay of ``result`` written to ``args.html`` with the options of
    :func:`add_replay_options`."""
    result.to_html(args.html, max_frames=args.max_frames, trail=args.trail)
    print(f"replay written to {args.html}")


def cmd_view(args: argparse.Namespace) -> int:
    result = load_result(args.file)  # missing: OSError; not a uavform file: ValueError
    if isinstance(result, MonteCarloResult):
        raise ValueError(
            f"{args.file}: holds a Monte Carlo study, not a single run: uavform view replays "
            "a run saved by uavform run --out (or SimulationResult.to_netcdf)"
        )
    write_replay(result, args)
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("view", help="interactive 3-D replay of a saved run as one HTML file")
    p.add_argument("file", metavar="RESULT.nc", help="a run written by uavform run --out")
    add_replay_options(p, required=True)
    p.set_defaults(func=cmd_view)
