"""Figures. Every function takes optional axes and returns the figure; no computation
lives here beyond unit conversion."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .flight import OpenLoopResult


def _pyplot() -> Any:
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            matplotlib.use("Agg")
        except Exception:  # pragma: no cover - a GUI backend already in use
            pass
    import matplotlib.pyplot as plt

    return plt


_SERIES = {
    "airspeed": ("airspeed", "m/s", 1.0),
    "alpha": ("angle of attack", "deg", 180 / np.pi),
    "pitch": ("pitch θ", "deg", 180 / np.pi),
    "q": ("pitch rate q", "deg/s", 180 / np.pi),
    "beta": ("sideslip β", "deg", 180 / np.pi),
    "roll": ("bank φ", "deg", 180 / np.pi),
    "p": ("roll rate p", "deg/s", 180 / np.pi),
    "r": ("yaw rate r", "deg/s", 180 / np.pi),
    "heading": ("heading ψ", "deg", 180 / np.pi),
    "altitude": ("altitude", "m", 1.0),
}


def open_loop_response(
    results: dict[str, OpenLoopResult],
    series: Sequence[str] = ("airspeed", "alpha", "pitch", "q"),
    axes: Any = None,
    title: str | None = None,
) -> Any:
    """Time histories of several open-loop runs (one line per run) on a grid of axes."""
    plt = _pyplot()
    if axes is None:
        fig, axes = plt.subplots(len(series), 1, sharex=True, figsize=(7, 1.9 * len(series)))
    else:
        fig = np.ravel(axes)[0].figure
    axes = np.ravel(axes)
    for ax, key in zip(axes, series, strict=True):
        label, unit, scale = _SERIES[key]
        for name, res in results.items():
            ax.plot(res.time, getattr(res, key) * scale, label=name)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    axes[0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def trajectory_3d(result: Any, ax: Any = None, title: str | None = None) -> Any:
    """3-D trajectories of all UAVs (G frame: north, east, altitude) with start/end marks."""
    plt = _pyplot()
    if ax is None:
        fig = plt.figure(figsize=(7, 6))
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    pos = result.position
    for i in range(pos.shape[1]):
        (line,) = ax.plot(pos[:, i, 0], pos[:, i, 1], pos[:, i, 2], lw=1.2, label=f"U{i + 1}")
        ax.scatter(*pos[0, i], color=line.get_color(), marker="o", s=12)
        ax.scatter(*pos[-1, i], color=line.get_color(), marker="^", s=20)
    ax.set_xlabel("north x [m]")
    ax.set_ylabel("east y [m]")
    ax.set_zlabel("altitude z [m]")
    ax.legend(loc="upper left", fontsize="small")
    ax.set_title(title or "trajectories (o start, ^ end)")
    return fig


def formation_error(results: Any, ax: Any = None, threshold: float | None = 1.0,
                    log: bool = True) -> Any:  # fmt: skip
    """Formation error (largest pairwise slot distance) over time, one line per result.

    ``results`` is a SimulationResult or a mapping name → SimulationResult."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 3.5))
    else:
        fig = ax.figure
    items = results.items() if isinstance(results, dict) else [("formation error", results)]
    for name, r in items:
        ax.plot(r.time, r.formation_error, label=name)
    if threshold is not None:
        ax.axhline(threshold, color="k", ls=":", lw=0.8, label=f"{threshold:g} m")
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("formation error [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


__all__ = ["formation_error", "open_loop_response", "trajectory_3d"]
