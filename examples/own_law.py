"""Fly your own law: the comparison of docs/own_law.md.

Run: `.venv/bin/python examples/own_law.py [--runs 40] [--workers 2] [--out docs/figures/own_law]`.

1. The paper's law written in Python on the observation (uavform.laws.consensus_law) flies
   the built-in run: the largest position difference over the paper run, ideal network and
   behind a delayed, periodic, lossy radio.
2. What a law costs per step: the built-in loop, a law that returns zeros (the interface), the
   paper's law in Python.
3. Side by side on docs/conditions.md's conditions (linear plant, the paper scenario with the
   library's default references): the built-in paper law and a saturated
   proportional–derivative law (uavform.laws.saturated_pd_law, kp 1, kd 6, at most 0.5 m/s²),
   the same seeds for both (paired runs), with the study tables' metrics (mean steady-state
   formation error and settling time with 95 % t intervals, fractions settled and diverged).
The tables replace the block between the markers in docs/own_law.md; the figure goes to the
output directory. About 4 minutes on 2 cores with the defaults.
"""

from __future__ import annotations

import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import uavform
from conditions import base, conditions
from study_tables import ROOT, arguments, interval, write_block
from uavform.laws import consensus_law, saturated_pd_law
from uavform.montecarlo.overrides import apply_overrides
from uavform.montecarlo.stats import mean_ci

matplotlib.use("Agg")

DOC = ROOT / "docs" / "own_law.md"
SEED = 2026
PD = {"kp": 1.0, "kd": 6.0, "max_acceleration": 0.5}
LAWS = ("paper's law (built-in)", "saturated PD (kp 1, kd 6, 0.5 m/s²)")
PICKS = (
    "still air, white GPS",
    "crosswind 10 m/s",
    "light turbulence, frozen",
    "moderate turbulence, independent",
    "moderate turbulence, common",
    "moderate turbulence, frozen",
    "1 - cos gust 5 m/s",
    "Gauss-Markov GPS 60 s, c = 0.0",
)


def scenario(condition: str) -> uavform.Scenario:
    return apply_overrides(base("linear"), conditions()[condition])


def law(name: str) -> Any:
    return None if name == LAWS[0] else saturated_pd_law(**PD)


def one_run(task: tuple[str, str, int]) -> tuple[str, str, float, float, bool]:
    """(condition, law, run) → its steady-state error, settling time (NaN when none) and
    whether it diverged."""
    condition, name, run = task
    r = uavform.simulate(scenario(condition), seed=SEED + run, guidance=law(name))
    nan = math.nan
    sse = nan if r.steady_state_error is None else r.steady_state_error
    settle = nan if r.settling_time is None else r.settling_time
    return condition, name, sse, settle, r.status == "diverged"


def reproduction() -> str:
    lines = []
    cases = (("ideal network", False), ("radio: delay 0.1 s, period 0.04 s, loss 0.25", True))
    for label, radio in cases:
        sc = uavform.Scenario.paper()
        if radio:
            sc.comm.delay, sc.comm.period, sc.comm.loss = 0.1, 0.04, 0.25
        built_in = uavform.simulate(sc, seed=1)
        own = uavform.simulate(sc, seed=1, guidance=consensus_law)
        gap = float(np.max(np.abs(own.position - built_in.position)))
        lines.append(
            f"| {label} | {gap:.1e} m | {built_in.steady_state_error:.6f} m | "
            f"{own.steady_state_error:.6f} m |"
        )
    head = ("| paper run, seed 1 | largest position difference | steady-state error, built-in "
            "| steady-state error, Python law |\n|---|---|---|---|")  # fmt: skip
    return head + "\n" + "\n".join(lines)


def costs() -> str:
    sc = uavform.Scenario.paper()
    zeros = np.zeros((sc.n, 3))
    rows = []
    for label, guidance in (
        ("built-in law (C++)", None),
        ("a law returning zeros: the interface alone", lambda obs: zeros),
        ("the paper's law in Python (consensus_law)", consensus_law),
        ("saturated PD in Python", saturated_pd_law(**PD)),
    ):
        best = math.inf
        for _ in range(3):
            sim = uavform.Simulation(sc, seed=0, guidance=guidance)
            t0 = time.perf_counter()
            sim.step(5000)
            best = min(best, (time.perf_counter() - t0) / 5000)
        rows.append(f"| {label} | {best * 1e6:.1f} µs |")
    return "| per step of the paper run (5 UAVs) | time |\n|---|---|\n" + "\n".join(rows)


def comparison(runs: int, workers: int) -> tuple[str, dict[str, dict[str, np.ndarray]], float]:
    tasks = [(c, name, k) for c in PICKS for name in LAWS for k in range(runs)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(one_run, tasks, chunksize=4))
    secs = time.perf_counter() - t0
    table: dict[str, dict[str, np.ndarray]] = {}
    for c, name, sse, settle, diverged in results:
        table.setdefault(c, {}).setdefault(name, np.empty((0, 3)))
        table[c][name] = np.vstack([table[c][name], [sse, settle, float(diverged)]])
    rows = [
        "| condition | law | steady-state formation error [m] | settling time [s] | settled "
        "| diverged |",
        "|---|---|---|---|---|---|",
    ]
    for c in PICKS:
        for name in LAWS:
            x = table[c][name]
            ok = x[:, 2] == 0
            e, t = mean_ci(x[ok, 0]), mean_ci(x[ok, 1])
            settled = float(np.mean(np.isfinite(x[:, 1])))
            rows.append(
                f"| {c} | {name} | {interval(e[0], e[2], e[3], 3)} | "
                f"{interval(t[0], t[2], t[3], 1)} | {settled:.0%} | {np.mean(~ok):.0%} |"
            )
    return "\n".join(rows), table, secs


def figure(path: Path) -> None:
    """The formation error of one run (seed 2026) per law in three conditions."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    shown = (
        "still air, white GPS",
        "moderate turbulence, independent",
        "moderate turbulence, frozen",
    )
    for ax, c in zip(axes, shown, strict=True):
        for name in LAWS:
            r = uavform.simulate(scenario(c), seed=SEED, guidance=law(name))
            ax.semilogy(r.time, np.maximum(r.formation_error, 1e-3), lw=1, label=name)
        ax.set_title(c, fontsize=10)
        ax.set_xlabel("time [s]")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("formation error [m]")
    axes[0].legend(fontsize=8)
    fig.suptitle("The paper's law and a saturated PD law, one run each (linear plant)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    args = arguments("own_law", runs=40)
    parts = [
        "**The paper's law in Python flies the built-in run**:\n\n" + reproduction() + "\n",
        "**What a law costs** (best of 3, 5,000 steps):\n\n" + costs() + "\n",
    ]
    print(*parts, sep="\n")
    table, _, secs = comparison(args.runs, args.workers)
    parts.append(
        f"**Side by side** ({args.runs} runs per condition and law, seeds {SEED}–"
        f"{SEED + args.runs - 1} for both, linear plant, {secs:.0f} s on {args.workers} "
        f"processes):\n\n{table}\n"
    )
    print(parts[-1])
    figure(args.out / "laws.png")
    if args.no_doc:
        return
    write_block(DOC, "own_law", "\n".join(parts))
    print(f"wrote the tables into {DOC} and the figure into {args.out}")


if __name__ == "__main__":
    main()
