"""Figures of one simulation run and of open-loop flight. Every function takes optional
axes and returns the figure; no computation lives here beyond unit conversion and, for the
shape figure, the change into the formation's axes and the slots in force at a time
(docs/metrics.md, docs/network.md)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..linearization import OpenLoopResult
from ..scenario.events import slot_offsets
from ._pyplot import pyplot as _pyplot

#: Beyond this many UAVs the figures name no UAV (a legend would outgrow them).
_LEGEND_MAX = 12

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


def _event_label(event: Any) -> str:
    """A short name of an event for a marker line: "U4 lost", "U1→U2 down", "shape", "γ = 4"."""
    kind = event.kind
    if kind == "uav_lost":
        return f"U{int(event.uav) + 1} lost"
    if kind in ("link_down", "link_up"):
        edges = list(event.edges or [])
        state = "down" if kind == "link_down" else "up"
        if len(edges) == 1:
            j, i = edges[0]
            return f"U{int(j) + 1}→U{int(i) + 1} {state}"
        return f"{len(edges)} links {state}"
    if kind == "set_offsets":
        return f"shape ({event.transition:g} s)" if event.transition else "shape"
    if kind == "set_gamma":
        return f"γ = {event.gamma:g}"
    return str(kind)


def _mark_events(ax: Any, results: Sequence[Any]) -> None:
    """Thin vertical lines (gid ``"event"``) at the scheduled events' times within the runs,
    each with its short label at the top of the axes; a ``set_offsets`` transition is
    shaded. Events at one time share a line and a label."""
    labels: dict[float, list[str]] = {}
    spans: set[tuple[float, float]] = set()
    for r in results:
        end = float(r.time[-1]) if len(r.time) else 0.0
        for e in getattr(r.scenario, "events", None) or []:
            t = float(e.time)
            if t > end:
                continue
            name = _event_label(e)
            if name not in labels.setdefault(t, []):
                labels[t].append(name)
            if e.kind == "set_offsets" and e.transition:
                spans.add((t, min(t + float(e.transition), end)))
    for t0, t1 in sorted(spans):
        ax.axvspan(t0, t1, color="0.5", alpha=0.12, lw=0, gid="event")
    trans = ax.get_xaxis_transform()
    for t, names in sorted(labels.items()):
        ax.axvline(t, color="0.3", lw=0.7, ls="--", gid="event", zorder=1.5)
        ax.text(t, 0.98, ", ".join(names), transform=trans, rotation=90, ha="right", va="top",
                fontsize="x-small", color="0.2", gid="event",
                bbox={"fc": "white", "ec": "none", "alpha": 0.7, "pad": 1.0})  # fmt: skip


def _while_active(result: Any, y: Any) -> Any:
    """``y`` (N, n, ...) with NaN where the UAV is no longer in the formation (a
    ``uav_lost`` event; docs/metrics.md), so that its line ends at its loss."""
    active = np.asarray(getattr(result, "active", np.ones(y.shape[:2], dtype=bool)), dtype=bool)
    y = np.array(y, dtype=float)
    y[~active] = np.nan
    return y


def trajectory_3d(result: Any, ax: Any = None, title: str | None = None,
                  equal: bool = True) -> Any:  # fmt: skip
    """3-D trajectories of all UAVs (G frame: north, east, altitude) with start/end marks.
    ``equal``: on equal scales, the box's sides in proportion to the axes' ranges, the
    vertical range widened (about the paths) to an eighth of the horizontal one when it is
    smaller, so that the box stays visible (``False``: matplotlib's cube, the height
    stretched). A lost UAV's path ends at its loss (x)."""
    plt = _pyplot()
    if ax is None:
        fig = plt.figure(figsize=(7, 6), layout="constrained")
        ax = fig.add_subplot(projection="3d")
    else:
        fig = ax.figure
    pos = _while_active(result, result.position)
    any_lost = False
    for i in range(pos.shape[1]):
        p = pos[:, i][np.isfinite(pos[:, i, 0])]
        (line,) = ax.plot(pos[:, i, 0], pos[:, i, 1], pos[:, i, 2], lw=1.2, label=f"U{i + 1}")
        if len(p):
            lost = len(p) < pos.shape[0]
            any_lost |= lost
            ax.scatter(*p[0], color=line.get_color(), marker="o", s=12)
            ax.scatter(*p[-1], color=line.get_color(), marker="x" if lost else "^", s=20)
    pads: tuple[float | None, float | None] = (None, None)
    if equal:
        lo, hi = np.nanmin(pos, axis=(0, 1)), np.nanmax(pos, axis=(0, 1))
        span = np.maximum(hi - lo, 1.0)
        span[2] = max(span[2], max(span[0], span[1]) / 8.0)
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.52 * span, mid + 0.52 * span
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(tuple(hi - lo))
        ax.zaxis.set_major_locator(plt.MaxNLocator(3))
        pads = (8, 12)  # the long flat box's tick labels crowd the default places
    ax.set_xlabel("north x [m]", labelpad=pads[0])
    ax.set_ylabel("east y [m]", labelpad=pads[1])
    ax.set_zlabel("altitude z [m]")
    if pos.shape[1] <= _LEGEND_MAX:
        ax.legend(loc="upper left", fontsize="small")
    marks = "o start, ^ end, x lost" if any_lost else "o start, ^ end"
    scales = " on equal scales" if equal else ""
    ax.set_title(title or f"trajectories{scales} ({marks})")
    return fig


#: The fractions of the recorded run at which :func:`formation_shape` draws the shape.
SHAPE_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)


def _to_formation_axes(d: Any, chi: float) -> Any:
    """Vectors in G (…, 3) in the formation's axes: x forward along the course χ, y to its
    left, z up (the forward axis is (cos χ, sin χ, 0) in G, the left one (sin χ, −cos χ, 0))."""
    c, s = math.cos(chi), math.sin(chi)
    d = np.asarray(d, dtype=float)
    return np.stack([d[..., 0] * c + d[..., 1] * s, d[..., 0] * s - d[..., 1] * c, d[..., 2]], -1)


def _formation_frame(result: Any, k: int) -> tuple[Any, Any, Any]:
    """At record ``k``: (positions, slots, active), the UAVs' positions relative to the
    formation's centre (the mean position of the UAVs in the formation) and their slot
    offsets relative to the mean slot, both (n, 3) in the formation's axes (x forward along
    the mean horizontal ground velocity of the UAVs in the formation, y to its left, z up),
    NaN for a lost UAV. In a perfect formation the two coincide; their distance is at least
    the horizontal part of the slot error (docs/metrics.md)."""
    active = np.asarray(result.active[k], dtype=bool)
    v_h = result.ground_speed[k] * np.cos(result.flight_path_angle[k])
    vx = float(np.sum((v_h * np.cos(result.course[k]))[active]))
    vy = float(np.sum((v_h * np.sin(result.course[k]))[active]))
    chi = math.atan2(vy, vx)
    pos = np.asarray(result.position[k], dtype=float)
    rel = _to_formation_axes(pos - pos[active].mean(axis=0), chi)
    slots = slot_offsets(result.scenario, float(result.time[k]))[0]
    frame = result.scenario.formation.frame
    lead = result.scenario.guidance.leader
    if frame == "leader" and lead is not None:
        # In the leader's axes, which turn with its planned course χ_L: in G they are
        # R(χ_L) s (the same map takes G into axes pointing at χ_L and back).
        chi_l = float(lead.path(float(result.time[k]))["course"][0])
        slots = _to_formation_axes(_to_formation_axes(slots, chi_l), chi)
    elif frame == "ground":  # otherwise given in (forward, left, up)
        slots = _to_formation_axes(slots, chi)
    slots = slots - slots[active].mean(axis=0)
    rel[~active] = np.nan
    slots[~active] = np.nan
    return rel, slots, active


def formation_shape(result: Any, ax: Any = None, times: Sequence[float] | None = None) -> Any:
    """Top view of the formation in its own axes (:func:`formation_frame`: x forward along
    the mean ground velocity, y to its left) at a few recorded times: each UAV (filled,
    labelled) joined to its slot (open circle) in force then. ``times`` [s] default to
    :data:`SHAPE_FRACTIONS` of the run (the nearest records). One panel per time, on common
    equal scales; ``ax``: one axes per time (a single axes: one time, by default the end)."""
    plt = _pyplot()
    t = np.asarray(result.time, dtype=float)
    if ax is not None and not isinstance(ax, (list, tuple, np.ndarray)):
        ax = [ax]
        times = [float(t[-1])] if times is None else times
    if times is None:
        ks = [int(round(f * (len(t) - 1))) for f in SHAPE_FRACTIONS]
    else:
        ks = [int(np.argmin(np.abs(t - float(x)))) for x in times]
    if ax is None:
        fig, axes = plt.subplots(1, len(ks), figsize=(2.6 * len(ks) + 0.6, 3.3),
                                 layout="constrained", squeeze=False)  # fmt: skip
        axes = list(axes.ravel())
    else:
        axes = list(np.ravel(np.asarray(ax, dtype=object)))
        if len(axes) != len(ks):
            raise ValueError(f"ax: expected {len(ks)} axes (one per time), got {len(axes)}")
        fig = axes[0].figure
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    frames = [_formation_frame(result, k) for k in ks]
    every = np.concatenate([np.concatenate([p[:, :2], s[:, :2]]) for p, s, _ in frames])
    every = every[np.isfinite(every[:, 0])]
    lo, hi = every.min(axis=0), every.max(axis=0)
    half = 0.5 * max(float(np.max(hi - lo)), 1.0) * 1.15
    mid = 0.5 * (lo + hi)
    for a, k, (rel, slots, active) in zip(axes, ks, frames, strict=True):
        for i in np.flatnonzero(active):
            colour = colours[i % len(colours)]
            a.plot([slots[i, 0], rel[i, 0]], [slots[i, 1], rel[i, 1]], color=colour, lw=0.8,
                   alpha=0.6, gid="error")  # fmt: skip
            a.plot(slots[i, 0], slots[i, 1], "o", mfc="none", mec=colour, ms=8, gid="slot")
            a.plot(rel[i, 0], rel[i, 1], "o", color=colour, ms=5, gid=f"U{i + 1}")
            if len(active) <= _LEGEND_MAX:
                a.annotate(
                    f"U{i + 1}",
                    (rel[i, 0], rel[i, 1]),
                    xytext=(4, 3),
                    textcoords="offset points",
                    fontsize="x-small",
                    color=colour,
                )
        lost = ", ".join(f"U{i + 1}" for i in np.flatnonzero(~active))
        a.set_title(f"t = {t[k]:g} s" + (f" ({lost} lost)" if lost else ""), fontsize="small")
        a.set_xlim(mid[0] - half, mid[0] + half)
        a.set_ylim(mid[1] - half, mid[1] + half)
        a.set_aspect("equal", adjustable="box")
        a.set_xlabel("forward [m]")
        a.grid(True, alpha=0.3)
    axes[0].set_ylabel("left [m]")
    if len(axes) > 1:
        fig.suptitle(
            "formation shape, top view in its axes (x along the mean ground velocity, y left); "
            "dot: UAV, circle: its slot",
            fontsize="medium",
        )
    return fig


def formation_error(results: Any, ax: Any = None, threshold: float | None = 1.0,
                    log: bool = True) -> Any:  # fmt: skip
    """Formation error (largest pairwise slot distance) over time, one line per result,
    with the scenarios' events marked.

    ``results`` is a SimulationResult or a mapping name → SimulationResult."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
    else:
        fig = ax.figure
    items = results.items() if isinstance(results, dict) else [("formation error", results)]
    for name, r in items:
        ax.plot(r.time, r.formation_error, label=name)
    if threshold is not None:
        ax.axhline(threshold, color="k", ls=":", lw=0.8, label=f"{threshold:g} m")
    if log:
        ax.set_yscale("log")
    _mark_events(ax, [r for _, r in items])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("formation error [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


_DEG = 180.0 / np.pi


def _uav_lines(ax: Any, r: Any, y: Any, ylabel: str, scale: float = 1.0,
               outside: bool = False) -> None:  # fmt: skip
    """One line per UAV of ``y`` (N, n) against ``r.time``, each while its UAV is in the
    formation, with the events marked; the legend right of the axes when ``outside``."""
    y = _while_active(r, y) * scale
    for i in range(y.shape[1]):
        ax.plot(r.time, y[:, i], lw=1.0, label=f"U{i + 1}")
    _mark_events(ax, [r])
    ax.set_ylabel(ylabel)
    ax.set_xlabel("time [s]")
    ax.grid(True, alpha=0.3)
    if y.shape[1] > _LEGEND_MAX:
        ax.set_title(f"one line per UAV ({y.shape[1]} UAVs)", fontsize="small")
    elif outside:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small", borderaxespad=0)
    else:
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
    _uav_lines(ax, r, r.airspeed, "(a) airspeed V [m/s]")
    ax = fig.add_subplot(2, 3, 2)
    _uav_lines(ax, r, r.flight_path_angle, "(b) flight-path angle γ [deg]", _DEG)
    ax = fig.add_subplot(2, 3, 3)
    _uav_lines(ax, r, r.course, "(c) course χ [deg]", _DEG)
    ax = fig.add_subplot(2, 3, 4, projection="3d")
    # The panel's small cube keeps the formation's layers apart (the run's own figures,
    # "trajectory" on equal scales and "shape", show the true proportions).
    trajectory_3d(r, ax=ax, title="(d) 3-D trajectories", equal=False)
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
    _uav_lines(axes[0, 0], r, ce["airspeed"], "(a) V − mean V [m/s]")
    _uav_lines(axes[0, 1], r, ce["flight_path_angle"], "(b) γ − mean γ [deg]", _DEG)
    _uav_lines(axes[1, 0], r, ce["course"], "(c) χ − mean χ [deg]", _DEG)
    _uav_lines(axes[1, 1], r, r.slot_error, "(d) 3-D slot error [m]")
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
            _mark_events(ax, [r, w])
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
SIMULATION_KINDS = ("formation_error", "trajectory", "shape", "altitude", *_KINDS)


def plot_simulation(result: Any, kind: str = "formation_error", ax: Any = None) -> Any:
    """One figure of a :class:`~uavform.SimulationResult`; returns the figure.

    ``kind``: ``"formation_error"`` (largest pairwise slot distance, log scale, with the
    scenario's settling threshold), ``"trajectory"`` (3-D paths on equal scales; ``ax``
    must then be a 3-D axes), ``"shape"`` (:func:`formation_shape`: top views in the
    formation's axes at five times; ``ax``, if given, one axes per time or a single one for
    the end), ``"altitude"``, or one line per UAV of ``"slot_error"``, ``"airspeed"``,
    ``"flight_path_angle"``, ``"course"``, ``"pitch"``, ``"bank"``. The figures against
    time mark the scenario's events (a dashed line and a short label: "U4 lost",
    "U1→U2 down", "shape", "γ = 4"); a lost UAV's line ends at its loss."""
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
    if kind == "shape":
        return formation_shape(result, ax=ax)
    if ax is None:
        fig, ax = _pyplot().subplots(figsize=(7, 3.5), layout="constrained")
    else:
        fig = ax.figure
    if kind == "altitude":
        _uav_lines(ax, result, result.position[:, :, 2], "altitude z [m]", outside=True)
    else:
        attr, label, scale, log = _KINDS[kind]
        _uav_lines(ax, result, getattr(result, attr), label, scale, outside=True)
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
    "SHAPE_FRACTIONS",
    "SIMULATION_KINDS",
    "formation_error",
    "formation_shape",
    "open_loop_response",
    "paper_figures",
    "plot_simulation",
    "save_simulation_figures",
    "trajectory_3d",
]
