"""Reproduce the paper's §4: Figs. 5–7 and a Monte Carlo table of the synchronization study.

Run: `.venv/bin/python examples/reproduce_paper.py [--runs 1000] [--out docs/figures]`.
Writes fig5.png, fig6.png, fig7.png, monte_carlo_summary.png, monte_carlo.md (the table) and
noise_covariance.md (analytic versus Monte Carlo slot-error variance) into the output
directory. About 20 s on a 2-core machine with 1,000 runs per variant.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import matplotlib
import numpy as np
import uavform
from uavform.plots import monte_carlo_summary, paper_figures

matplotlib.use("Agg")  # this script writes PNG files; the library leaves the backend alone


def in_formation(mode: str) -> uavform.Scenario:
    """The paper scenario started in its steady state (every UAV in its slot, trim speed,
    level, course 55.3°): only the noise moves it."""
    sc = uavform.Scenario.paper()
    sc.sync.mode = mode
    for i, u in enumerate(sc.uavs):
        u.position = np.array([0.0, 0.0, 500.0]) + np.asarray(sc.formation.offsets)[i]
        u.airspeed, u.flight_path_angle, u.course = sc.trim_airspeed, 0.0, math.radians(55.3)
    return sc


def variance_rows(label: str, sc: uavform.Scenario, mc: uavform.MonteCarloResult, v: str) -> str:
    """Mean-square slot error per UAV [1e-4 m²]: analytic trace P_i, the noise-free residual
    over the steady-state window, and the Monte Carlo mean with its 95% CI."""
    trace = np.trace(uavform.noise_covariance(sc), axis1=1, axis2=2)
    quiet = sc.copy()
    quiet.noise.position_std = 0.0
    r = uavform.simulate(quiet)
    window = r.time >= 0.75 * r.time[-1]
    residual = (r.slot_error[window] ** 2).mean(axis=0)
    runs = mc.runs[mc.runs["variant"] == v]
    ms = np.column_stack([runs[f"rms_slot_error_{i}"].to_numpy() ** 2 for i in range(sc.n)])
    half = 1.96 * ms.std(axis=0, ddof=1) / math.sqrt(ms.shape[0])
    rows = []
    for i in range(sc.n):
        m, h = ms[:, i].mean(), half[i]
        inside = "yes" if m - h <= trace[i] + residual[i] <= m + h else "no"
        rows.append(
            f"| {label} | {v} | U{i + 1} | {1e4 * trace[i]:.2f} | {1e4 * residual[i]:.3f} | "
            f"{1e4 * m:.2f} [{1e4 * (m - h):.2f}, {1e4 * (m + h):.2f}] | {inside} |"
        )
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()

    # Figs. 5–7: the paper scenario (sigma = 1 m) with the estimator sync, and without.
    with_sync = uavform.Scenario.paper()
    with_sync.sync.mode = "estimator"
    r_sync = uavform.simulate(with_sync, seed=1)
    r_off = uavform.simulate(uavform.Scenario.paper(), seed=1)
    for name, fig in paper_figures(r_sync, without_sync=r_off).items():
        fig.savefig(out / f"{name}.png", dpi=110)

    # Monte Carlo: the three sync modes on the same noise realizations (same seeds).
    variants = {m: {"sync.mode": m} for m in ("off", "estimator", "acceleration")}
    mc = uavform.monte_carlo(
        uavform.Scenario.paper(), runs=args.runs, seed=args.seed, variants=variants, progress=False
    )
    monte_carlo_summary(mc).savefig(out / "monte_carlo_summary.png", dpi=110)
    rows = ["| sync | metric | mean | 95% CI | std | n |", "|---|---|---|---|---|---|"]
    for v in variants:
        for metric in ("steady_state_error", "settling_time", "peak_formation_error"):
            s = mc.summary.loc[(v, metric)]
            rows.append(
                f"| {v} | {metric} | {s['mean']:.4f} | [{s['ci_low']:.4f}, {s['ci_high']:.4f}] "
                f"| {s['std']:.4f} | {int(s['n'])} |"
            )
    rows += ["", "| difference of means | metric | value | 95% CI |", "|---|---|---|---|"]
    for a, b in (("estimator", "off"), ("acceleration", "off")):
        for metric in ("steady_state_error", "settling_time"):
            c = mc.compare(a, b, metric)
            rows.append(
                f"| {a} − {b} | {metric} | {c.difference:+.4f} | "
                f"[{c.ci_low:+.4f}, {c.ci_high:+.4f}] |"
            )
    text = "\n".join(rows)
    (out / "monte_carlo.md").write_text(text + "\n")
    print(text)

    # Analytic (uavform.noise_covariance) versus Monte Carlo slot-error variance: the paper
    # scenario (its initial transient leaves a small deterministic residual in the window)
    # and the same formation started in its steady state.
    rows = [
        "| start | sync | UAV | analytic tr P [1e-4 m²] | noise-free residual | "
        "Monte Carlo mean [95% CI] | analytic + residual inside |",
        "|---|---|---|---|---|---|---|",
    ]
    two = {m: {"sync.mode": m} for m in ("off", "estimator")}
    steady = uavform.monte_carlo(
        in_formation("off"), runs=args.runs, seed=args.seed, variants=two, progress=False
    )
    for v in two:
        paper = uavform.Scenario.paper()
        paper.sync.mode = v
        rows.append(variance_rows("paper (Table 1)", paper, mc, v))
    for v in two:
        rows.append(variance_rows("in formation", in_formation(v), steady, v))
    text = "\n".join(rows)
    (out / "noise_covariance.md").write_text(text + "\n")
    print("\n" + text)
    print(f"\n{args.runs} runs x {len(variants)} variants; total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
