"""What the study scripts (examples/conditions.py, examples/network.py) share: their command
line, the table of Monte Carlo metrics with 95 % intervals, the figure of one run per case,
and the writing of a generated block between two markers of a docs page.
"""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import uavform
from uavform.montecarlo.overrides import apply_overrides

ROOT = Path(__file__).resolve().parents[1]


def arguments(figures: str, runs: int = 200) -> argparse.Namespace:
    """--runs (default `runs`), --workers, --out (default docs/figures/<figures>) and --no-doc."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=runs)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "figures" / figures)
    ap.add_argument("--no-doc", action="store_true", help="print the tables, leave the doc")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    return args


def interval(mean: float, lo: float, hi: float, digits: int) -> str:
    """'mean [lo, hi]', a dash when the mean is not finite (no run settled), or the mean
    alone when the interval is not (a single finite value)."""
    if not math.isfinite(mean):
        return "—"
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return f"{mean:.{digits}f} (one run)"
    return f"{mean:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def metrics_table(mc: uavform.MonteCarloResult, names: list[str], label: str) -> str:
    """One row per variant: steady-state formation error and settling time (means with their
    95 % intervals), the fractions of runs settled and diverged."""
    s = mc.summary
    rows = [
        f"| {label} | steady-state formation error [m] | settling time [s] | settled | diverged |",
        "|---|---|---|---|---|",
    ]
    for v in names:
        e, t = s.loc[(v, "steady_state_error")], s.loc[(v, "settling_time")]
        rows.append(
            f"| {v} | {interval(e['mean'], e['ci_low'], e['ci_high'], 3)} | "
            f"{interval(t['mean'], t['ci_low'], t['ci_high'], 1)} | "
            f"{s.loc[(v, 'settled')]['mean']:.0%} | {s.loc[(v, 'diverged')]['mean']:.0%} |"
        )
    return "\n".join(rows)


def runs_figure(
    base: uavform.Scenario, cases: dict[str, dict], picks: list[str], title: str, path: Path
) -> None:
    """The formation error over time of one run (seed 0) of `base` with each picked case's
    overrides, on a log axis."""
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for name in picks:
        r = uavform.simulate(apply_overrides(base, cases[name]), seed=0)
        ax.semilogy(r.time, np.maximum(r.formation_error, 1e-3), lw=1, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("formation error [m]")
    ax.set_title(title)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_block(doc: Path, name: str, block: str) -> None:
    """Replace what lies between <!-- name:begin --> and <!-- name:end --> in `doc`."""
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    text = doc.read_text()
    pattern = re.compile(re.escape(begin) + ".*?" + re.escape(end), re.S)
    if not pattern.search(text):
        raise SystemExit(f"{doc}: markers {begin} ... {end} not found")
    doc.write_text(pattern.sub(lambda _: f"{begin}\n{block}\n{end}", text))
