"""The radio options of ``run`` and ``montecarlo`` (docs/network.md): ``--delay S``,
``--loss P``, ``--period S``, ``--range M`` override the scenario's ``[comm]`` values."""

from __future__ import annotations

import argparse
from typing import Any

from ..scenario import Scenario

#: option → (comm field, metavar, help).
OPTIONS: dict[str, tuple[str, str, str]] = {
    "--delay": ("delay", "S", "override comm.delay: message delay [s]"),
    "--loss": ("loss", "P", "override comm.loss: loss probability per message (0-1)"),
    "--period": ("period", "S", "override comm.period: message period [s] (0: every step)"),
    "--range": ("range", "M", "override comm.range: radio range [m] (inf: unlimited)"),
}


def add_network(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("radio (docs/network.md)")
    for flag, (name, metavar, text) in OPTIONS.items():
        g.add_argument(flag, dest=f"comm_{name}", type=float, metavar=metavar, help=text)


def apply_network(sc: Scenario, args: Any) -> Scenario:
    """Set the ``[comm]`` fields given on the command line (checked with the scenario)."""
    for name, _, _ in OPTIONS.values():
        value = getattr(args, f"comm_{name}", None)
        if value is not None:
            setattr(sc.comm, name, value)
    return sc
