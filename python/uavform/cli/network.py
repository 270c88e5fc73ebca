"""The radio options of ``run`` and ``montecarlo`` (docs/network.md): ``--delay S``,
``--loss P``, ``--period S``, ``--range M`` override the scenario's ``[comm]`` values."""

from __future__ import annotations

import argparse
import math
from typing import Any

import numpy as np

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


def network_summary(r: Any) -> list[str]:
    """Lines of ``uavform run``'s summary about the radio and the events (none when the
    scenario has neither)."""
    sc = r.scenario
    lines = []
    c = sc.comm
    age = c.effective_max_age(sc.dt)
    forget = (
        "never (max_age inf)"
        if math.isinf(age)
        else f"after {age:g} s" + (" (automatic)" if c.max_age is None else "")
    )
    if not c.is_default():
        period = "every step" if c.period == 0 else f"{c.period:g} s"
        loss = f"{c.loss:g}" if c.loss_model == "bernoulli" else (
            f"gilbert_elliott (p_gb {c.p_good_to_bad:g}, p_bg {c.p_bad_to_good:g}, "
            f"bad {c.loss_bad:g})"
        )  # fmt: skip
        lines.append(
            f"radio               period {period}, delay {c.delay:g} s, jitter {c.jitter:g} s, "
            f"loss {loss}, range {c.range:g} m, on_loss {c.on_loss}; a silent link is "
            f"forgotten {forget}"
        )
        ls = r.link_stats
        sent = int(np.asarray(ls["sent"]).sum())
        if sent:
            got = int(np.asarray(ls["delivered"]).sum())
            ages = np.asarray(ls["max_age"], dtype=float)  # NaN for a link never used
            oldest = f", largest age {np.nanmax(ages):.3f} s" if np.isfinite(ages).any() else ""
            lines.append(
                f"messages            {sent} sent, {got} delivered ({100.0 * got / sent:.1f} %)"
                + oldest
            )
    if sc.events:
        last = sc.events[-1]
        lines.append(
            f"events              {len(sc.events)} (the last, {last.kind}, at {last.time:g} s); "
            f"{int(r.active[-1].sum())} of {r.n} UAVs in the formation at the end"
        )
        if c.is_default():  # else the radio's line says it
            lines.append(f"silent links        forgotten {forget}")
    return lines
