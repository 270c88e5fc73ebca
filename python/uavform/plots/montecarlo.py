"""Figures of Monte Carlo studies (:class:`uavform.montecarlo.MonteCarloResult`).

Each function takes optional axes and returns the figure; the statistics come from the
result (``summary``, ``series_quantiles``), never from here.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._pyplot import pyplot as _pyplot

if TYPE_CHECKING:
    from ..montecarlo import MonteCarloResult

_LABELS = {
    "steady_state_error": ("steady-state error (RMS formation error, last quarter)", "m"),
    "settling_time": ("settling time", "s"),
    "peak_formation_error": ("peak formation error", "m"),
    "final_formation_error": ("final formation error", "m"),
}


def _axes(ax: Any, count: int, figsize: tuple[float, float]) -> tuple[Any, list[Any]]:
    plt = _pyplot()
    if ax is None:
        fig, axes = plt.subplots(1, count, figsize=figsize, squeeze=False, layout="constrained")
        return fig, list(axes.ravel())
    axes = list(np.ravel(np.asarray(ax, dtype=object)))
    if len(axes) != count:
        raise ValueError(f"ax: expected {count} axes, got {len(axes)}")
    return axes[0].figure, axes


def monte_carlo_summary(
    mc: MonteCarloResult,
    ax: Any = None,
    metrics: Sequence[str] = ("steady_state_error", "settling_time"),
    bins: int = 40,
) -> Any:
    """Distribution of each metric per variant (histograms of the finished runs) with the
    mean and its 95 % confidence interval; one panel per metric, its legend above it."""
    fig, axes = _axes(ax, len(metrics), (5.5 * len(metrics), 4.0))
    summary = mc.summary
    colours = _pyplot().rcParams["axes.prop_cycle"].by_key()["color"]
    for a, metric in zip(axes, metrics, strict=True):
        label, unit = _LABELS.get(metric, (metric.replace("_", " "), "m"))
        every = mc.runs[metric].to_numpy(dtype=float)
        every = every[np.isfinite(every)]
        edges = np.histogram_bin_edges(every, bins=bins) if every.size else bins
        for k, v in enumerate(mc.variant_names):
            colour = colours[k % len(colours)]
            values = mc.runs.loc[mc.runs["variant"] == v, metric].to_numpy(dtype=float)
            finite = values[np.isfinite(values)]
            row = summary.loc[(v, metric)]
            missing = values.size - finite.size
            note = f", {missing} without a value" if missing else ""
            if finite.size:
                a.hist(finite, bins=edges, histtype="step", density=True, color=colour, lw=1.4)
            if row["n"]:
                ci = ""
                if np.isfinite(row["ci_low"]):
                    ci = f" ± {0.5 * (row['ci_high'] - row['ci_low']):.3g}"
                    a.axvspan(row["ci_low"], row["ci_high"], color=colour, alpha=0.2, lw=0)
                a.axvline(
                    row["mean"], color=colour, ls="--", lw=1.2,
                    label=f"{v}: mean {row['mean']:.3g}{ci} {unit} (n = {int(row['n'])}{note})",
                )  # fmt: skip
        a.set_xlabel(f"{label} [{unit}]")
        a.set_ylabel(f"probability density [1/{unit}]")
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            # Above the panel, clear of the histograms (the figure's layout makes room).
            a.legend(
                fontsize="small", title="variant: mean ± 95 % CI", title_fontsize="small",
                loc="lower center", bbox_to_anchor=(0.5, 1.02), borderaxespad=0,
            )  # fmt: skip
        else:
            a.text(0.5, 0.5, f"no run has a {label}", ha="center", va="center",
                   transform=a.transAxes)  # fmt: skip
    fig.suptitle(
        f"Monte Carlo: {mc.finished} runs, seed {mc.seed}, "
        f"σ = {mc.scenario.noise.position_std:g} m position noise"
    )
    return fig


def monte_carlo_series(
    mc: MonteCarloResult, ax: Any = None, quantiles: tuple[float, float] = (0.05, 0.95)
) -> Any:
    """Formation error over time per variant: the median and a quantile band over runs
    (needs a study run with ``keep_series``)."""
    fig, (a,) = _axes(ax, 1, (7.0, 4.0))
    colours = _pyplot().rcParams["axes.prop_cycle"].by_key()["color"]
    lo_q, hi_q = quantiles
    q = mc.series_quantiles((lo_q, 0.5, hi_q))
    t = mc.series_time
    for k, v in enumerate(mc.variant_names):
        colour = colours[k % len(colours)]
        a.plot(t, q[k, 1], color=colour, label=f"{v}: median")
        a.fill_between(
            t, q[k, 0], q[k, 2], color=colour, alpha=0.2,
            label=f"{v}: {100 * lo_q:g}–{100 * hi_q:g} % of runs",
        )  # fmt: skip
    a.set_yscale("log")
    a.set_xlabel("time [s]")
    a.set_ylabel("formation error [m]")
    a.grid(True, which="both", alpha=0.3)
    a.legend(fontsize="small")
    a.set_title(f"Formation error over {mc.finished} runs")
    return fig


def save_monte_carlo_figures(
    mc: MonteCarloResult, directory: str | os.PathLike[str], dpi: int = 120
) -> list[Path]:
    """Write the summary figure (and the series figure when kept) as PNG into
    ``directory``; returns the paths."""
    plt = _pyplot()
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    fig = monte_carlo_summary(mc)
    out.append(d / "monte_carlo_summary.png")
    fig.savefig(out[-1], dpi=dpi)
    plt.close(fig)
    if mc.series_time is not None:
        fig = monte_carlo_series(mc)
        out.append(d / "monte_carlo_formation_error.png")
        fig.savefig(out[-1], dpi=dpi)
        plt.close(fig)
    return out


def plot_monte_carlo(mc: MonteCarloResult, kind: str = "summary", ax: Any = None,
                     **kwargs: Any) -> Any:  # fmt: skip
    """``kind="summary"``: :func:`monte_carlo_summary`; ``"series"``:
    :func:`monte_carlo_series` (needs ``keep_series``). Returns the figure."""
    if kind == "summary":
        return monte_carlo_summary(mc, ax=ax, **kwargs)
    if kind == "series":
        return monte_carlo_series(mc, ax=ax, **kwargs)
    raise ValueError(f"kind: expected 'summary' or 'series', got {kind!r}")


__all__ = [
    "monte_carlo_series",
    "monte_carlo_summary",
    "plot_monte_carlo",
    "save_monte_carlo_figures",
]
