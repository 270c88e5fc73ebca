"""The paper formation in real air and with real GPS: the study of docs/conditions.md.

Run: `.venv/bin/python examples/conditions.py [--runs 200] [--out docs/figures/conditions]`.
For the linear and the nonlinear plant, each condition below is a Monte Carlo variant of the
paper scenario (200 runs, 95 % intervals of settling time and steady-state formation
error); the tables replace the block between the markers in docs/conditions.md, and the
figures go to the output directory. About 3 minutes on a 2-core machine.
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

DOC = ROOT / "docs" / "conditions.md"


def across_course(speed: float) -> list[float]:
    """A horizontal wind of `speed` blowing across the paper formation's course, to its right
    (the built-in paper_crosswind scenario's direction)."""
    w = np.asarray(uavform.Scenario.builtin("paper_crosswind").wind.steady, dtype=float)
    return list(speed * w / np.linalg.norm(w))


# The paper's law as written: without the reference anti-windup (docs/guidance.md), which the
# study's scenario turns on, as the library does by default (V_ref and γ_ref held while the
# throttle or the elevator is clipped the way they ask for, χ_ref while the aileron or the
# rudder is, and V_ref drawn toward the airspeed the idle (or full) throttle cannot correct).
PAPER_LAW = {"guidance.reference_anti_windup": False}


def conditions() -> dict[str, dict[str, Any]]:
    """Condition name → Monte Carlo overrides of the paper scenario (dotted paths)."""
    out: dict[str, dict[str, Any]] = {"still air, white GPS": {}}
    out["crosswind 10 m/s"] = {"wind.steady": across_course(10.0)}
    for intensity in ("light", "moderate"):
        for corr in ("independent", "common", "frozen"):
            out[f"{intensity} turbulence, {corr}"] = {
                "turbulence.model": "dryden",
                "turbulence.intensity": intensity,
                "turbulence.correlation": corr,
            }
    # The case the paper's law loses, without the anti-windup.
    out["moderate turbulence, independent, paper's law"] = {
        **out["moderate turbulence, independent"],
        **PAPER_LAW,
    }
    # A 5 m/s gust across the course inside the steady-state window (150-200 s).
    gust = {"start": 160.0, "length": 100.0, "amplitude": across_course(5.0)}
    out["1 - cos gust 5 m/s"] = {"wind.gusts": [gust]}
    for c in (0.5, 0.9):
        out[f"white GPS, c = {c}"] = {"noise.common_fraction": c}
    for c in (0.0, 0.5, 0.9):
        out[f"Gauss-Markov GPS 60 s, c = {c}"] = {
            "noise.model": "gauss_markov",
            "noise.correlation_time": 60.0,
            "noise.common_fraction": c,
        }
    return out


def base(plant: str) -> uavform.Scenario:
    """The paper scenario on `plant` with the library's default references (the anti-windup
    on; the paper scenario's file turns it off)."""
    sc = uavform.Scenario.paper()
    sc.plant = plant
    sc.guidance.reference_anti_windup = True
    return sc


def study(plant: str, runs: int, workers: int) -> tuple[uavform.MonteCarloResult, float]:
    sc = base(plant)
    t0 = time.perf_counter()
    mc = uavform.monte_carlo(
        sc, runs=runs, seed=2026, variants=conditions(), workers=workers, progress=False
    )
    return mc, time.perf_counter() - t0


def bar_figure(results: dict[str, uavform.MonteCarloResult], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(9, 6.5))
    names = next(iter(results.values())).variant_names
    y = np.arange(len(names))
    for k, (plant, mc) in enumerate(results.items()):
        s = mc.summary
        mean = np.array([s.loc[(v, "steady_state_error")]["mean"] for v in names])
        lo = np.array([s.loc[(v, "steady_state_error")]["ci_low"] for v in names])
        hi = np.array([s.loc[(v, "steady_state_error")]["ci_high"] for v in names])
        ax.barh(
            y + 0.4 * k - 0.2, mean, height=0.4, xerr=[mean - lo, hi - mean], label=plant, capsize=2
        )
    ax.set_xscale("log")  # from centimetres (still air) to hundreds of metres (diverging)
    ax.set_yticks(y, names)
    ax.invert_yaxis()
    ax.set_xlabel("steady-state formation error, RMS over 150-200 s [m] (95 % CI)")
    ax.set_title("Paper formation under real-world conditions (Monte Carlo)")
    ax.legend()
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def series_figure(plant: str, path: Path) -> None:
    """Formation error over time of one run (seed 0) per selected condition."""
    picks = [
        "still air, white GPS",
        "crosswind 10 m/s",
        "moderate turbulence, independent",
        "moderate turbulence, independent, paper's law",
        "moderate turbulence, frozen",
        "1 - cos gust 5 m/s",
        "Gauss-Markov GPS 60 s, c = 0.0",
        "Gauss-Markov GPS 60 s, c = 0.9",
    ]
    sc = base(plant)
    runs_figure(sc, conditions(), picks, f"One run per condition, {plant} plant (seed 0)", path)


def main() -> None:
    args = arguments("conditions")
    results: dict[str, uavform.MonteCarloResult] = {}
    parts = []
    for plant in ("linear", "nonlinear"):
        mc, secs = study(plant, args.runs, args.workers)
        results[plant] = mc
        parts.append(
            f"**{plant} plant** ({args.runs} runs per condition, seed 2026, {secs:.0f} s on "
            f"{args.workers} worker{'s' if args.workers != 1 else ''}):\n\n"
            f"{metrics_table(mc, mc.variant_names, 'condition')}\n"
        )
        print(parts[-1])
        series_figure(plant, args.out / f"series_{plant}.png")
    bar_figure(results, args.out / "steady_state_error.png")
    block = "\n".join(parts)
    if args.no_doc:
        return
    write_block(DOC, "conditions", block)
    print(f"wrote the tables into {DOC} and the figures into {args.out}")


if __name__ == "__main__":
    main()
