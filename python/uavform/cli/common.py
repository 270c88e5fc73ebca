"""What every command shares: the scenario and airframe loaders, the scenario options
(``--sync``, ``--noise``, ``--plant``; the radio's in ``network``), the exit codes and the
mapping of errors to them."""

from __future__ import annotations

import argparse
import contextlib
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from .._extras import require
from ..airframe import Airframe
from ..covariance import NotStableError
from ..findings import Finding, UavformWarning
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


def print_findings(findings: Iterable[Finding]) -> None:
    """The warning-level findings on stderr, one line each: ``warning [code] path: message``."""
    for f in findings:
        if f.severity == "warning":
            print(str(f), file=sys.stderr)


@contextlib.contextmanager
def findings_on_stderr() -> Iterator[None]:
    """While a command runs, each :class:`~uavform.UavformWarning` the library issues is
    printed to stderr as the line of :func:`print_findings`, when it is issued (before a
    long study starts, not after); other warnings are shown as Python shows them."""
    with warnings.catch_warnings():
        warnings.simplefilter("always", UavformWarning)  # the library issues each once
        shown = warnings.showwarning

        def show(message: Any, category: Any, filename: str, lineno: int, file: Any = None,
                 line: str | None = None) -> None:  # fmt: skip
            if isinstance(message, UavformWarning):
                print(str(message.finding), file=sys.stderr)
            else:
                shown(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        yield


def use_file_backend() -> None:
    """The CLI writes figures to files: select matplotlib's Agg backend for this process
    (the library itself never changes the backend)."""
    require("matplotlib", "plot", "writing figures needs matplotlib").use("Agg")


def run_command(name: str, func: Callable[[argparse.Namespace], int], args: Any) -> int:
    """Run a command and map its errors to exit codes: no steady state or another failed
    analysis → 1; bad input (ConfigError, TrimError, any ValueError or TypeError, an
    unreadable file, a missing extra) → 2. The message goes to stderr, and so do the
    scenario's findings (:func:`findings_on_stderr`)."""
    try:
        with findings_on_stderr():
            return int(func(args))
    except NotStableError as exc:  # a ValueError, but a failed analysis, not bad input
        print(f"uavform {name}: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except (ValueError, TypeError, OSError, ImportError) as exc:
        print(f"uavform {name}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
