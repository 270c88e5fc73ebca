"""Reproduce the paper's §4: Figs. 5–7 and a Monte Carlo table of the synchronization study.

Run: `.venv/bin/python examples/reproduce_paper.py [--runs 1000] [--out docs/figures]`.
Writes fig5.png, fig6.png, fig7.png, monte_carlo_summary.png and monte_carlo.md (the table)
into the output directory. About a minute on a 2-core machine with 1,000 runs per variant.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import uavform
from uavform.plots import monte_carlo_summary, paper_figures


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
    print(f"\n{args.runs} runs x {len(variants)} variants; total {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
