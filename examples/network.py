"""The paper formation over an imperfect radio, and with lost UAVs: the study of
docs/network.md.

Run: `.venv/bin/python examples/network.py [--runs 200] [--out docs/figures/network]`.
Each case below is a Monte Carlo variant of the paper scenario (linear plant, σ = 1 m
position noise; 200 runs, 95 % intervals of settling time and steady-state formation error):
delay, message period, Bernoulli loss, bursty (Gilbert–Elliott) loss of the same mean, range
limits, and the loss of each UAV in turn. The tables replace the block between the markers in
docs/network.md; the figures go to the output directory. A few minutes on 2 cores.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import uavform
from study_tables import ROOT, arguments, metrics_table, runs_figure, write_block

matplotlib.use("Agg")  # this script writes PNG files; the library leaves the backend alone

DOC = ROOT / "docs" / "network.md"

DELAYS = (0.1, 0.3, 0.5, 1.0, 2.0, 3.0)
PERIODS = (0.1, 0.2, 0.5, 1.0)
LOSSES = (0.1, 0.3, 0.5, 0.7, 0.9)
RANGES = (10.0, 20.0, 50.0)
#: Gilbert–Elliott bursts: bad → good with this probability per message (mean burst of
#: 1 / P_BAD_TO_GOOD = 10 messages, 0.2 s), everything lost in the bad state.
P_BAD_TO_GOOD = 0.1


def groups() -> dict[str, dict[str, dict[str, Any]]]:
    """Group → case name → Monte Carlo overrides (dotted paths) of the paper scenario."""
    g: dict[str, dict[str, dict[str, Any]]] = {}
    g["delay (extrapolated)"] = {"ideal radio": {}} | {
        f"delay {d:g} s": {"comm.delay": d} for d in DELAYS
    }
    g["delay, not extrapolated"] = {
        f"delay {d:g} s, no extrapolation": {"comm.delay": d, "comm.extrapolate": False}
        for d in (0.1, 0.3, 1.0)
    }
    g["message period"] = {f"period {p:g} s": {"comm.period": p} for p in PERIODS}
    g["Bernoulli loss (hold)"] = {f"loss {p:g}": {"comm.loss": p} for p in LOSSES}
    g["bursty loss, same mean"] = {
        f"Gilbert-Elliott, mean loss {p:g}": {
            "comm.loss_model": "gilbert_elliott",
            "comm.p_good_to_bad": p * P_BAD_TO_GOOD / (1.0 - p),
            "comm.p_bad_to_good": P_BAD_TO_GOOD,
            "comm.loss_bad": 1.0,
        }
        for p in LOSSES
    }
    g["range"] = {f"range {r:g} m": {"comm.range": r} for r in RANGES}
    g["UAV lost at 100 s"] = {
        f"U{i + 1} lost": {
            "comm.max_age": 1.0,
            "events": [{"time": 100.0, "kind": "uav_lost", "uav": i}],
        }
        for i in range(5)
    }
    return g


def sweep_figure(mc: uavform.MonteCarloResult, path: Path) -> None:
    s = mc.summary

    def curve(names: list[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m = np.array([s.loc[(v, "steady_state_error")]["mean"] for v in names])
        lo = np.array([s.loc[(v, "steady_state_error")]["ci_low"] for v in names])
        hi = np.array([s.loc[(v, "steady_state_error")]["ci_high"] for v in names])
        return m, m - lo, hi - m

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    base = curve(["ideal radio"])
    for ax, (xs, names, label, xlabel) in zip(
        axes,
        [
            (DELAYS, [f"delay {d:g} s" for d in DELAYS], "extrapolated", "delay [s]"),
            (PERIODS, [f"period {p:g} s" for p in PERIODS], "hold", "message period [s]"),
            (LOSSES, [f"loss {p:g}" for p in LOSSES], "Bernoulli", "mean loss probability"),
        ],
        strict=True,
    ):
        m, el, eh = curve(names)
        ax.errorbar(xs, m, yerr=[el, eh], marker="o", capsize=3, label=label)
        if xlabel.startswith("mean loss"):
            m2, el2, eh2 = curve([f"Gilbert-Elliott, mean loss {p:g}" for p in LOSSES])
            ax.errorbar(xs, m2, yerr=[el2, eh2], marker="s", capsize=3, label="bursty (G-E)")
        ax.axhline(base[0][0], color="grey", ls="--", lw=1, label="ideal radio")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("steady-state formation error [m]")
    fig.suptitle("Paper formation over an imperfect radio (Monte Carlo, 95 % CI)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def series_figure(cases: dict[str, dict[str, Any]], path: Path) -> None:
    picks = ["ideal radio", "delay 1 s", "delay 0.3 s, no extrapolation", "period 1 s",
             "loss 0.9", "Gilbert-Elliott, mean loss 0.9", "U2 lost"]  # fmt: skip
    runs_figure(uavform.Scenario.paper(), cases, picks, "One run per case (seed 0)", path)


def main() -> None:
    args = arguments("network")
    g = groups()
    cases = {name: ov for group in g.values() for name, ov in group.items()}
    t0 = time.perf_counter()
    mc = uavform.monte_carlo(
        uavform.Scenario.paper(), runs=args.runs, seed=2026, variants=cases,
        workers=args.workers, progress=False,
    )  # fmt: skip
    secs = time.perf_counter() - t0
    parts = [
        f"{args.runs} runs per case, seed 2026, {len(cases)} cases in {secs:.0f} s on "
        f"{args.workers} workers.\n"
    ]
    for title, group in g.items():
        parts.append(f"**{title}**\n\n{metrics_table(mc, list(group), 'case')}\n")
    block = "\n".join(parts)
    print(block)
    sweep_figure(mc, args.out / "sweeps.png")
    series_figure(cases, args.out / "series.png")
    if args.no_doc:
        return
    write_block(DOC, "network", block)
    print(f"wrote the tables into {DOC} and the figures into {args.out}")


if __name__ == "__main__":
    main()
