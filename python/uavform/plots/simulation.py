"""Figures of one simulation run and of open-loop flight. Every function takes optional
axes and returns the figure; no computation lives here beyond unit conversion."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..linearization import OpenLoopResult
from ._pyplot import pyplot as _pyplot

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


_DEG = 180.0 / np.pi


def _uav_lines(ax: Any, t: Any, y: Any, ylabel: str, scale: float = 1.0) -> None:
    for i in range(y.shape[1]):
        ax.plot(t, y[:, i] * scale, lw=1.0, label=f"U{i + 1}")
    ax.set_ylabel(ylabel)
    ax.set_xlabel("time [s]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="x-small", ncol=2)


def paper_figures(result: Any, without_sync: Any = None) -> dict[str, Any]:
    """The paper's §4 figures from a run (and, for Fig. 7, a run without synchronization).

    Returns ``{"fig5": …, "fig6": …, "fig7": …}`` (Fig. 7 only when ``without_sync`` is
    given): Fig. 5 (a) speed, (b) flight-path angle, (c) course, (d) 3-D trajectories,
    (e) the last 0.1 s in 3-D; Fig. 6 consensus errors of speed, flight-path angle, course
    and the 3-D slot error; Fig. 7 U1's errors with and without synchronization.
    """
    plt = _pyplot()
    r = result
    figs: dict[str, Any] = {}

    fig = plt.figure(figsize=(12, 8))
    ax = fig.add_subplot(2, 3, 1)
    _uav_lines(ax, r.time, r.airspeed, "(a) airspeed V [m/s]")
    ax = fig.add_subplot(2, 3, 2)
    _uav_lines(ax, r.time, r.flight_path_angle, "(b) flight-path angle γ [deg]", _DEG)
    ax = fig.add_subplot(2, 3, 3)
    _uav_lines(ax, r.time, r.course, "(c) course χ [deg]", _DEG)
    ax = fig.add_subplot(2, 3, 4, projection="3d")
    trajectory_3d(r, ax=ax, title="(d) 3-D trajectories")
    ax = fig.add_subplot(2, 3, 5, projection="3d")
    dt = float(r.time[1] - r.time[0]) if len(r.time) > 1 else 0.1
    k = max(2, int(round(0.1 / dt)) + 1)
    tail = r.position[-k:]
    for i in range(tail.shape[1]):
        (line,) = ax.plot(
            tail[:, i, 0], tail[:, i, 1], tail[:, i, 2], marker=".", label=f"U{i + 1}"
        )
    last = tail[-1]
    order = list(range(last.shape[0])) + [0]
    ax.plot(last[order, 0], last[order, 1], last[order, 2], "k:", lw=0.8, label="formation")
    ax.set_xlabel("north x [m]")
    ax.set_ylabel("east y [m]")
    ax.set_zlabel("altitude z [m]")
    ax.set_title(f"(e) last {(k - 1) * dt:.2f} s")
    ax.legend(loc="upper left", fontsize="x-small")
    fig.suptitle("Fig. 5 — position and attitude of the formation")
    fig.tight_layout()
    figs["fig5"] = fig

    ce = r.consensus_errors()
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    _uav_lines(axes[0, 0], r.time, ce["airspeed"], "(a) V − mean V [m/s]")
    _uav_lines(axes[0, 1], r.time, ce["flight_path_angle"], "(b) γ − mean γ [deg]", _DEG)
    _uav_lines(axes[1, 0], r.time, ce["course"], "(c) χ − mean χ [deg]", _DEG)
    _uav_lines(axes[1, 1], r.time, r.slot_error, "(d) 3-D slot error [m]")
    axes[1, 1].set_yscale("log")
    fig.suptitle(f"Fig. 6 — consensus errors (sync {r.scenario.sync.mode})")
    fig.tight_layout()
    figs["fig6"] = fig

    if without_sync is not None:
        w = without_sync
        cw = w.consensus_errors()
        fig, axes = plt.subplots(2, 2, figsize=(11, 7))
        pairs = (
            (axes[0, 0], "airspeed", "(a) U1: V − mean V [m/s]", 1.0),
            (axes[0, 1], "flight_path_angle", "(b) U1: γ − mean γ [deg]", _DEG),
            (axes[1, 0], "course", "(c) U1: χ − mean χ [deg]", _DEG),
        )
        for ax, key, label, sc in pairs:
            ax.plot(w.time, cw[key][:, 0] * sc, lw=1.0, label="without sync")
            ax.plot(r.time, ce[key][:, 0] * sc, lw=1.0, label=f"with sync ({r.scenario.sync.mode})")
            ax.set_ylabel(label)
        axes[1, 1].plot(w.time, w.slot_error[:, 0], lw=1.0, label="without sync")
        axes[1, 1].plot(
            r.time, r.slot_error[:, 0], lw=1.0, label=f"with sync ({r.scenario.sync.mode})"
        )
        axes[1, 1].set_ylabel("(d) U1: 3-D slot error [m]")
        axes[1, 1].set_yscale("log")
        for ax in axes.ravel():
            ax.set_xlabel("time [s]")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", fontsize="small")
        fig.suptitle("Fig. 7 — U1's errors with and without synchronization")
        fig.tight_layout()
        figs["fig7"] = fig
    return figs


_KINDS = {
    # kind: (result attribute, axis label, scale, log scale)
    "slot_error": ("slot_error", "slot error |(ρ_i − s_i) − mean| [m]", 1.0, True),
    "airspeed": ("airspeed", "airspeed V [m/s]", 1.0, False),
    "flight_path_angle": ("flight_path_angle", "flight-path angle γ [deg]", _DEG, False),
    "course": ("course", "course χ [deg]", _DEG, False),
    "pitch": ("pitch", "pitch θ [deg]", _DEG, False),
    "bank": ("bank", "bank φ [deg]", _DEG, False),
}

#: The ``kind`` values of :func:`plot_simulation`.
SIMULATION_KINDS = ("formation_error", "trajectory", "altitude", *_KINDS)


def plot_simulation(result: Any, kind: str = "formation_error", ax: Any = None) -> Any:
    """One figure of a :class:`~uavform.SimulationResult`; returns the figure.

    ``kind``: ``"formation_error"`` (largest pairwise slot distance, log scale, with the
    scenario's settling threshold), ``"trajectory"`` (3-D paths; ``ax`` must then be a 3-D
    axes), ``"altitude"``, or one line per UAV of ``"slot_error"``, ``"airspeed"``,
    ``"flight_path_angle"``, ``"course"``, ``"pitch"``, ``"bank"``."""
    if kind not in SIMULATION_KINDS:
        raise ValueError(f"kind: expected one of {', '.join(SIMULATION_KINDS)}, got {kind!r}")
    for attr in ("time", "position", "formation_error", "scenario"):
        if not hasattr(result, attr):
            raise TypeError(
                f"result: expected a uavform.SimulationResult, got {type(result).__name__}"
            )
    if kind == "formation_error":
        return formation_error(result, ax=ax, threshold=result.scenario.settle_threshold)
    if kind == "trajectory":
        return trajectory_3d(result, ax=ax)
    if ax is None:
        fig, ax = _pyplot().subplots(figsize=(7, 3.5))
    else:
        fig = ax.figure
    if kind == "altitude":
        _uav_lines(ax, result.time, result.position[:, :, 2], "altitude z [m]")
    else:
        attr, label, scale, log = _KINDS[kind]
        _uav_lines(ax, result.time, getattr(result, attr), label, scale)
        if log:
            ax.set_yscale("log")
    return fig


def save_simulation_figures(
    result: Any, directory: str | os.PathLike[str], dpi: int = 120
) -> list[Path]:
    """Write every :func:`plot_simulation` kind of ``result`` as a PNG into ``directory``
    (``<kind>.png``; the trajectory as ``trajectory_3d.png``, as ``uavform run --plots``
    names it); returns the paths."""
    plt = _pyplot()
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    for kind in SIMULATION_KINDS:
        fig = plot_simulation(result, kind)
        out.append(d / f"{'trajectory_3d' if kind == 'trajectory' else kind}.png")
        fig.savefig(out[-1], dpi=dpi)
        plt.close(fig)
    return out


__all__ = [
    "SIMULATION_KINDS",
    "formation_error",
    "open_loop_response",
    "paper_figures",
    "plot_simulation",
    "save_simulation_figures",
    "trajectory_3d",
]
