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


__all__ = ["open_loop_response"]
