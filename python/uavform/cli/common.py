"""What every command shares: the scenario and airframe loaders, the scenario options
(``--sync``, ``--noise``, ``--plant``; the radio's in ``network``), the exit codes and the
mapping of errors to them."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from typing import Any

from .._extras import require
from ..airframe import Airframe
from ..covariance import NotStableError
from ..scenario import Scenario
from ..scenario.root import BUILTIN_SCENARIOS
from .air import apply_air_options
from .network import apply_network

#: Exit codes of every command.
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2

SYNC_MODES = ("off", "estimator", "acceleration")
PLANTS = ("linear", "nonlinear", "point_mass")


def load_scenario(spec: str) -> Scenario:
    """A built-in scenario's name (``paper``, ``paper_crosswind``, ``paper_turbulence``) or
    the path of a scenario TOML file."""
    if spec in BUILTIN_SCENARIOS:
        return Scenario.builtin(spec)
    return Scenario.from_toml(spec)


def load_airframe(spec: str) -> Airframe:
    """``"paper_uav"`` (the built-in airframe) or the path of an airframe TOML file."""
    return Airframe.paper_uav() if spec == "paper_uav" else Airframe.from_toml(spec)


def add_scenario(
    p: argparse.ArgumentParser,
    *,
    sync: Sequence[str] | None = SYNC_MODES,
    noise: bool = True,
    plant: Sequence[str] | None = PLANTS,
) -> None:
    """The scenario argument and the options that change it (only those a command takes)."""
    p.add_argument(
        "scenario",
        nargs="?",
        default="paper",
        help="a built-in scenario (paper, paper_crosswind, paper_turbulence) or a TOML file",
    )
    if sync:
        p.add_argument("--sync", choices=list(sync), help="override sync.mode")
    if noise:
        p.add_argument("--noise", type=float, metavar="SIGMA", help="position noise sigma [m]")
    if plant:
        p.add_argument("--plant", choices=list(plant), help="override the plant model")


def scenario_from(args: argparse.Namespace) -> Scenario:
    """The scenario named on the command line with the options of :func:`add_scenario`."""
    sc = load_scenario(args.scenario)
    if getattr(args, "sync", None) is not None:
        sc.sync.mode = args.sync
    if getattr(args, "noise", None) is not None:
        sc.noise.position_std = args.noise
    if getattr(args, "plant", None) is not None:
        sc.plant = args.plant
    apply_network(sc, args)  # --delay, --loss, --period, --range (run, montecarlo)
    apply_air_options(args, sc)
    return sc


def use_file_backend() -> None:
    """The CLI writes figures to files: select matplotlib's Agg backend for this process
    (the library itself never changes the backend)."""
    require("matplotlib", "plot", "writing figures needs matplotlib").use("Agg")


def run_command(name: str, func: Callable[[argparse.Namespace], int], args: Any) -> int:
    """Run a command and map its errors to exit codes: no steady state or another failed
    analysis → 1; bad input (ConfigError, TrimError, any ValueError or TypeError, an
    unreadable file, a missing extra) → 2. The message goes to stderr."""
    try:
        return int(func(args))
    except NotStableError as exc:  # a ValueError, but a failed analysis, not bad input
        print(f"uavform {name}: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except (ValueError, TypeError, OSError, ImportError) as exc:
        print(f"uavform {name}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
