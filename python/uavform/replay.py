"""An interactive replay of one run as a single HTML file that opens offline
(docs/replay.md): :func:`write_html` (what :meth:`SimulationResult.to_html` calls) and
:func:`figure`, the plotly figure it writes. Needs the ``[replay]`` extra (plotly).

The page holds five panels driven by one time slider and a play button: a 3-D close-up
that follows the formation (a cube: equal axes, equal ranges) with a trail behind each UAV
and the leader's point; the whole flight in 3-D on one scale, with the leader's path and
the events; the formation seen from above in its own axes, each UAV beside its slot; and
the formation error and the minimum separation over time with a cursor at the slider's
time. Lost UAVs turn grey from the record they are lost at. The 3-D scenes are drawn east,
north, up (:data:`SCENE_AXES`).

The formation panel's axes (docs/metrics.md, "Slot error and formation error"): x forward
along the mean horizontal ground velocity of the UAVs still in the formation, of course χ̄
(x north, y east in G), y to the left of it, z up:

    f = (cos χ̄, sin χ̄, 0),   l = (sin χ̄, −cos χ̄, 0),   u = (0, 0, 1).

A UAV is drawn at (f·r_i, l·r_i, u·r_i), r_i = ρ_i − ρ̄ (ρ̄ the mean position of the UAVs in
the formation), and its slot at the same components of o_i − ō, o_i its slot offset in G
(``frame = "ground"``: the offset; ``"velocity"``: the offset turned by χ̄; ``"leader"``:
turned by the leader's course χ_L), the offsets blended through a ``set_offsets``
transition as the guidance blends them (docs/network.md). The distance between a UAV and
its slot in these axes is then its slot error e_i = |(ρ_i − o_i) − (ρ̄ − ō)|; the top view
shows its horizontal part.

What the browser draws is decimated so that a long run or a large formation stays
responsive: at most ``max_frames`` frames (records evenly spaced in time, the first and the
last among them), trails of at most ``trail_points`` points, the frames' data within
``max_points`` points (the trails are shortened, then frames dropped), the static paths
within :data:`PATH_POINTS` points and each time series within :data:`SERIES_POINTS`
(keeping each bucket's minimum and maximum, so no peak is lost).
"""

from __future__ import annotations

import base64
import html
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ._extras import require
from ._files import write_atomically
from .scenario.events import slot_offsets as _scenario_slot_offsets

if TYPE_CHECKING:
    from .simulation import SimulationResult

FloatArray = NDArray[np.float64]

#: Points of the static 3-D paths, all UAVs together (each UAV gets at least 50).
PATH_POINTS = 20_000
#: Points of each time series (formation error, minimum separation).
SERIES_POINTS = 4_000
#: Formations up to this size get, in the formation panel, a segment from each UAV to its
#: slot and the UAVs' names beside them.
SEGMENTS_UP_TO = 20
#: The id of the plot's ``<div>`` in the page.
DIV_ID = "uavform-replay"
#: Colours of the UAVs: matplotlib's default cycle (that of uavform.plots) up to ten UAVs.
TAB10 = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
         "#7f7f7f", "#bcbd22", "#17becf")  # fmt: skip
LOST = "#9a9a9a"
LEADER = "#222222"


@dataclass(frozen=True)
class Decimation:
    """What :func:`figure` keeps of a run: the records shown as frames (indices into
    ``result.time``), the points of each trail and its length [s]."""

    frames: NDArray[np.int64]
    trail_points: int
    trail: float


def uav_colours(n: int) -> list[str]:
    """One colour per UAV, the same in every panel: matplotlib's default cycle up to ten
    UAVs, else evenly spaced hues."""
    if n <= len(TAB10):
        return list(TAB10[:n])
    return [f"hsl({round(360.0 * i / n)}, 70%, 45%)" for i in range(n)]


def decimation(
    result: SimulationResult,
    *,
    max_frames: int = 300,
    trail: float = 10.0,
    trail_points: int = 40,
    max_points: int = 200_000,
) -> Decimation:
    """The frames and trails :func:`figure` draws (module docstring): ``max_frames`` records
    at most, evenly spaced in time; each trail ``trail`` seconds long in ``trail_points``
    points at most, fewer (down to 2) when the frames would hold more than ``max_points``
    points in all, and fewer frames when even that is too many."""
    max_frames = _count(max_frames, "max_frames", 2)
    trail_points = _count(trail_points, "trail_points", 2)
    max_points = _count(max_points, "max_points", 1)
    trail = float(trail)
    if not (math.isfinite(trail) and trail > 0.0):
        raise ValueError(f"trail = {trail!r} must be finite and > 0 [s]")
    t, n = result.time, result.n
    if t.size == 0:
        raise ValueError("result: no records to replay")
    frames = min(max_frames, t.size)
    # Points per frame (a hover row counts as one): each UAV's trail (with its break) and
    # marker with its hover row, the grey twins of the UAVs lost by the end, the formation
    # panel's UAV and slot with theirs and, up to SEGMENTS_UP_TO UAVs, the segment between
    # them (three points with its break), the UAV in the whole flight; the leader and the
    # cursors.
    lost = int((~result.active.all(axis=0)).sum())
    panel = 7 if n <= SEGMENTS_UP_TO else 4

    def per_frame(k: int) -> int:
        return (n + lost) * (k + 1) + 2 * (n + (n if lost else 0)) + (panel + 1) * n + 8

    k = trail_points
    while k > 2 and frames * per_frame(k) > max_points:
        k -= 1
    frames = max(2, min(frames, max_points // per_frame(k))) if t.size > 1 else 1
    idx = np.unique(np.searchsorted(t, np.linspace(t[0], t[-1], frames), side="left"))
    idx = np.clip(idx, 0, t.size - 1)
    idx[-1] = t.size - 1
    return Decimation(np.unique(idx).astype(np.int64), k, trail)


def figure(
    result: SimulationResult,
    *,
    max_frames: int = 300,
    trail: float = 10.0,
    trail_points: int = 40,
    max_points: int = 200_000,
    title: str | None = None,
) -> Any:
    """The replay as plotly's figure JSON, a dict of ``data``, ``layout`` and ``frames``
    with the slider and the play button (what :func:`write_html` writes; the options are
    :func:`decimation`'s; ``title`` replaces the first part of the heading). The arrays are
    plotly.js's binary arrays (``{"dtype", "bdata"}``); ``plotly.io.show(fig,
    validate=False)`` shows it in a notebook."""
    if result.time.size == 0:
        raise ValueError("result: no records to replay")
    dec = decimation(result, max_frames=max_frames, trail=trail, trail_points=trail_points,
                     max_points=max_points)  # fmt: skip
    return _Builder(result, dec).figure(title)


def write_html(
    result: SimulationResult,
    path: str | os.PathLike[str],
    *,
    max_frames: int = 300,
    trail: float = 10.0,
    trail_points: int = 40,
    max_points: int = 200_000,
    title: str | None = None,
) -> None:
    """Write the replay of ``result`` to ``path`` as one HTML file with plotly.js inside
    (it opens without a network), atomically like :meth:`SimulationResult.to_netcdf`: a
    temporary file renamed over ``path``. Options as :func:`figure`."""
    pio = require("plotly.io", "replay", "the replay needs plotly")
    fig = figure(result, max_frames=max_frames, trail=trail, trail_points=trail_points,
                 max_points=max_points, title=title)  # fmt: skip
    page = _page(pio, fig, _heading(result, title))

    def write(tmp: Path) -> None:
        tmp.write_text(page, encoding="utf-8")

    write_atomically(path, write)


# ---------------------------------------------------------------------------------------
def _count(value: Any, name: str, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name}: expected an integer, got {type(value).__name__}")
    if value < least:
        raise ValueError(f"{name} = {value} must be >= {least}")
    return int(value)


def _heading(result: SimulationResult, title: str | None) -> str:
    sc = result.scenario
    uavs = "1 UAV" if result.n == 1 else f"{result.n} UAVs"
    text = title or f"uavform replay: {uavs}, {result.time[-1]:g} s"
    status = "ok" if result.status == "ok" else f"diverged at {result.diverged_at:g} s"
    return f"{text} ({sc.plant} plant, seed {result.seed}, {status})"


def _page(pio: Any, fig: dict[str, Any], heading: str) -> str:
    """The whole page: plotly's ``<div>`` and scripts (plotly.js inline) in a document of
    our own that fills the window."""
    body = pio.to_html(
        fig,
        validate=False,
        include_plotlyjs=True,
        full_html=False,
        div_id=DIV_ID,
        default_width="100%",
        default_height="100%",
        config={"responsive": True, "displaylogo": False},
        auto_play=False,
    )
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(heading)}</title>\n"
        "<style>html, body {margin: 0; height: 100%; font-family: sans-serif;}\n"
        "#page {height: 100vh; min-height: 640px;}</style>\n</head>\n<body>\n"
        f'<div id="page">\n{body}\n</div>\n</body>\n</html>\n'
    )


def _nearest(t: FloatArray, query: FloatArray) -> NDArray[np.int64]:
    """Index of the record at or just before each query time (clipped to the run)."""
    i = np.searchsorted(t, query, side="right") - 1
    return np.clip(i, 0, t.size - 1).astype(np.int64)


def _envelope(t: FloatArray, y: FloatArray, points: int) -> tuple[FloatArray, FloatArray]:
    """At most ``points`` samples of y(t): all of them when they fit, else each bucket's
    minimum and maximum in time order (NaN counts as missing)."""
    if t.size <= points:
        return t, y
    buckets = np.array_split(np.arange(t.size), points // 2)
    keep: list[int] = []
    for b in buckets:
        seg = y[b]
        if np.all(np.isnan(seg)):
            keep.append(int(b[0]))
            continue
        lo, hi = int(b[np.nanargmin(seg)]), int(b[np.nanargmax(seg)])
        keep.extend(sorted({lo, hi}))
    k = np.asarray(keep)
    return t[k], y[k]


def _with_breaks(x: FloatArray) -> FloatArray:
    """(n, k, d) polylines → (n (k + 1), d) with a NaN row after each (plotly's breaks)."""
    n, k, d = x.shape
    out = np.full((n, k + 1, d), np.nan)
    out[:, :k] = x
    return out.reshape(n * (k + 1), d)


def _array(x: Any, dtype: Any = np.float32) -> dict[str, str]:
    """An array as plotly.js's binary array: little-endian, base64 (float32 by default:
    4 bytes a value, plenty for display; NaN is a gap)."""
    a = np.ascontiguousarray(x, dtype=np.dtype(dtype).newbyteorder("<"))
    spec = {
        "dtype": {4: "f4", 8: "f8"}[a.itemsize],
        "bdata": base64.b64encode(a.tobytes()).decode(),
    }
    if a.ndim > 1:
        spec["shape"] = ", ".join(str(d) for d in a.shape)
    return spec


#: The 3-D scenes' axes: x east, y north, z up (G's y, x, z). plotly's scenes are
#: right-handed, and G (north, east, up) is not: drawn as x north, y east the world would
#: be mirrored, a right turn looking like a left one.
SCENE_AXES = (1, 0, 2)


def _xyz(p: Any) -> dict[str, Any]:
    """The x, y, z of a 3-D trace from (k, 3) points in G: east, north, up."""
    p = np.asarray(p, dtype=float)
    e, nth, u = SCENE_AXES
    return {"x": _array(p[:, e]), "y": _array(p[:, nth]), "z": _array(p[:, u])}


def _formation_range(uav: FloatArray, slot: FloatArray, act: NDArray[np.bool_]) -> float:
    """Half the side of the formation panel [m]: every UAV in the formation and every slot
    of every frame inside, with a margin."""
    xy = np.concatenate([uav[..., :2][act], slot[..., :2][act]])
    xy = xy[np.isfinite(xy).all(axis=1)]
    extent = float(np.abs(xy).max()) if xy.size else 1.0
    return max(1.12 * extent, 5.0)


def slot_offsets(result: SimulationResult, times: FloatArray) -> FloatArray:
    """The slot offsets in force at ``times`` (k, n, 3), in the frame of
    ``formation.frame`` (:func:`uavform.scenario.events.slot_offsets`)."""
    return _scenario_slot_offsets(result.scenario, times)


class _Builder:
    """The figure of one run as plotly's JSON (dicts; plotly's own objects would validate
    every frame, which takes a minute): static traces, animated traces and their frames."""

    def __init__(self, result: SimulationResult, dec: Decimation):
        self.r, self.dec = result, dec
        self.n = result.n
        self.colours = uav_colours(self.n)
        self.names = [f"U{i + 1}" for i in range(self.n)]
        self.any_lost = not bool(result.active.all())
        self.lost_at = [
            float(result.time[np.argmin(result.active[:, i])])
            if not result.active[:, i].all() else None
            for i in range(self.n)
        ]  # fmt: skip
        self.data: list[dict[str, Any]] = []
        self.animated: list[int] = []  # indices of the traces the frames change
        self.frames: list[list[dict[str, Any]]] = [[] for _ in dec.frames]

    # ---- helpers
    def add(self, trace: dict[str, Any]) -> int:
        self.data.append(trace)
        return len(self.data) - 1

    def animate(self, base: dict[str, Any], update: Callable[[int, int], dict[str, Any]]) -> None:
        """A trace drawn per frame: ``base`` its fixed attributes, ``update(j, k)`` those of
        frame j (record k), which the frame carries alone; the figure starts at frame 0."""
        per_frame = [update(j, int(k)) for j, k in enumerate(self.dec.frames)]
        self.animated.append(self.add({**base, **per_frame[0]}))
        for j, tr in enumerate(per_frame):
            self.frames[j].append({"type": base["type"], **tr})

    # ---- geometry
    def formation_axes(self, k: NDArray[np.int64]) -> tuple[FloatArray, FloatArray]:
        """Per record k: forward f (k, 3) and left l (k, 3) of the mean horizontal ground
        velocity of the UAVs in the formation (module docstring)."""
        r = self.r
        act = r.active[k]
        h = r.ground_speed[k] * np.cos(r.flight_path_angle[k])
        vx = np.where(act, h * np.cos(r.course[k]), 0.0).sum(axis=1)
        vy = np.where(act, h * np.sin(r.course[k]), 0.0).sum(axis=1)
        chi = np.arctan2(vy, vx)
        zero = np.zeros_like(chi)
        f = np.stack([np.cos(chi), np.sin(chi), zero], axis=1)
        left = np.stack([np.sin(chi), -np.cos(chi), zero], axis=1)
        return f, left

    def leader_course(self, k: NDArray[np.int64]) -> FloatArray:
        """The leader's planned course at records k (docs/missions.md)."""
        lead = self.r.scenario.guidance.leader
        if lead is None:
            raise ValueError("result: formation.frame = 'leader' without a leader")
        return np.asarray(lead.path(self.r.time[k])["course"])

    def in_formation_axes(
        self, k: NDArray[np.int64]
    ) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        """UAVs and slots relative to their centres in formation axes (k, n, 3), and who is
        in the formation (module docstring)."""
        r = self.r
        act = r.active[k]
        f, left = self.formation_axes(k)
        w = act / np.maximum(act.sum(axis=1, keepdims=True), 1)
        pos = r.position[k]
        rel = pos - np.einsum("kn,knd->kd", w, pos)[:, None, :]
        s = slot_offsets(r, r.time[k])
        frame = r.scenario.formation.frame
        if frame == "ground":
            og = s
        else:  # offsets in axes along a course, turned into G
            chi = (np.arctan2(f[:, 1], f[:, 0]) if frame == "velocity"
                   else self.leader_course(k))  # fmt: skip
            c, sn = np.cos(chi)[:, None], np.sin(chi)[:, None]
            og = np.stack(
                [s[..., 0] * c + s[..., 1] * sn, s[..., 0] * sn - s[..., 1] * c, s[..., 2]],
                axis=-1,
            )
        orel = og - np.einsum("kn,knd->kd", w, og)[:, None, :]

        def project(v: FloatArray) -> FloatArray:
            return np.stack(
                [np.einsum("knd,kd->kn", v, f), np.einsum("knd,kd->kn", v, left), v[..., 2]],
                axis=-1,
            )

        return project(rel), project(orel), act

    # ---- the figure
    def figure(self, title: str | None) -> dict[str, Any]:
        self.paths_3d()
        self.trails_3d()
        self.markers_3d()
        self.events_3d()
        self.formation_panel()
        self.series_panels()
        boxes = self.follow_boxes()
        frames = [{"name": str(j), "data": d, "traces": list(self.animated), "layout": box}
                  for j, (d, box) in enumerate(zip(self.frames, boxes, strict=True))]  # fmt: skip
        layout = self.layout(_heading(self.r, title), boxes[0]["scene"])
        return {"data": self.data, "layout": layout, "frames": frames}

    def follow_boxes(self) -> list[dict[str, Any]]:
        """The close-up scene's axes per frame: a cube centred on the formation's centre
        (the mean position of the UAVs in it), of one size for the whole run, holding every
        UAV in the formation and the leader's point of every frame with a margin; equal
        ranges on equal axes."""
        r = self.r
        k = self.dec.frames
        act = r.active[k]
        w = act / np.maximum(act.sum(axis=1, keepdims=True), 1)
        pos = r.position[k]
        centre = np.einsum("kn,knd->kd", w, pos)
        dist = np.where(act, np.linalg.norm(pos - centre[:, None, :], axis=2), 0.0)
        far = float(dist.max()) if dist.size else 0.0
        if r.leader_position is not None:  # the leader's point in view too
            far = max(far, float(np.linalg.norm(r.leader_position[k] - centre, axis=1).max()))
        half = max(1.25 * far, 15.0)
        self.follow_half = half
        return [
            {"scene": {a: {"range": [float(c[i]) - half, float(c[i]) + half]}
                       for i, a in zip(SCENE_AXES, ("xaxis", "yaxis", "zaxis"), strict=True)}}
            for c in centre
        ]  # fmt: skip

    def colour_line(self, per_uav: int) -> dict[str, Any]:
        """A line's colours for ``per_uav`` vertices of each UAV in turn: the UAV's index per
        vertex on a colour scale of the UAVs' colours (exact at each index), far smaller
        than a colour string per vertex."""
        n = self.n
        scale = ([[0.0, self.colours[0]], [1.0, self.colours[0]]] if n == 1 else
                 [[i / (n - 1), c] for i, c in enumerate(self.colours)])  # fmt: skip
        idx = np.repeat(np.arange(n, dtype=np.float32), per_uav)
        return {"color": _array(idx), "colorscale": scale, "cmin": 0, "cmax": max(n - 1, 1)}

    def lost_paths(self, k: NDArray[np.int64]) -> FloatArray:
        """The flights of the UAVs lost by the last record from their last record in the
        formation on, at records k, as one polyline with breaks."""
        r = self.r
        lost = [i for i in range(self.n) if self.lost_at[i] is not None]
        act = r.active[k][:, lost].T  # (m, k)
        nxt = np.concatenate([act[:, 1:], act[:, -1:]], axis=1)
        pos = np.transpose(r.position[k][:, lost], (1, 0, 2))
        return _with_breaks(np.where((~act | ~nxt)[..., None], pos, np.nan))

    def paths_3d(self) -> None:
        """The whole flight of each UAV, faint; a lost UAV's flight after its loss grey."""
        r = self.r
        per_uav = min(max(50, PATH_POINTS // self.n), 2000)
        step = max(1, math.ceil(r.time.size / per_uav))
        k = np.unique(np.append(np.arange(0, r.time.size, step), r.time.size - 1))
        pos = np.transpose(r.position[k], (1, 0, 2))  # (n, k, 3)
        act = r.active[k].T[..., None]
        self.add({
            "type": "scatter3d", **_xyz(_with_breaks(np.where(act, pos, np.nan))),
            "mode": "lines", "name": "paths", "hoverinfo": "skip", "opacity": 0.6,
            "scene": "scene2",
            "line": {**self.colour_line(k.size + 1), "width": 2},
        })  # fmt: skip
        if self.any_lost:
            self.add({
                "type": "scatter3d", **_xyz(self.lost_paths(k)), "mode": "lines",
                "name": "after the loss", "line": {"color": LOST, "width": 2, "dash": "dot"},
                "opacity": 0.7, "hoverinfo": "skip", "scene": "scene2",
            })  # fmt: skip
        if r.leader_position is not None:
            for scene in ("scene", "scene2"):
                self.add({
                    "type": "scatter3d", **_xyz(r.leader_position[k]), "mode": "lines",
                    "name": "leader's path", "legendgroup": "leader", "scene": scene,
                    "showlegend": scene == "scene", "hoverinfo": "skip", "opacity": 0.6,
                    "line": {"color": LEADER, "width": 2, "dash": "dash"},
                })  # fmt: skip

    def trails_3d(self) -> None:
        """The last ``trail`` seconds of each UAV behind its marker (grey once lost)."""
        r, dec = self.r, self.dec
        kp = dec.trail_points

        def points(k: int, lost: bool) -> dict[str, Any]:
            idx = _nearest(r.time, np.linspace(r.time[k] - dec.trail, r.time[k], kp))
            idx[-1] = k
            if lost:
                return _xyz(self.lost_paths(idx))
            pos = np.transpose(r.position[idx], (1, 0, 2))  # (n, kp, 3)
            act = r.active[idx].T[..., None]
            return _xyz(_with_breaks(np.where(act, pos, np.nan)))

        self.animate(
            {"type": "scatter3d", "mode": "lines", "name": f"trails ({dec.trail:g} s)",
             "line": {**self.colour_line(kp + 1), "width": 5},
             "hoverinfo": "skip"},
            lambda j, k: points(k, False),
        )  # fmt: skip
        if self.any_lost:
            self.animate(
                {"type": "scatter3d", "mode": "lines", "name": "lost UAVs' trails",
                 "line": {"color": LOST, "width": 4}, "hoverinfo": "skip",
                 "showlegend": False},
                lambda j, k: points(k, True),
            )  # fmt: skip

    def markers_3d(self) -> None:
        """A marker per UAV at the frame's time, with its time, slot error and airspeed on
        hover; a lost UAV's marker grey; the leader's reference point."""
        r = self.r
        if r.leader_position is not None:
            lp = r.leader_position
            self.animate(
                {"type": "scatter3d", "mode": "markers", "name": "leader",
                 "legendgroup": "leader",
                 "marker": {"color": LEADER, "size": 5, "symbol": "diamond"},
                 "hovertemplate": "leader<br>t = %{customdata[0]:.1f} s<extra></extra>"},
                lambda j, k: {**_xyz(lp[k : k + 1]), "customdata": _array([[r.time[k]]])},
            )  # fmt: skip

        def uavs(k: int, lost: bool) -> dict[str, Any]:
            act = r.active[k]
            show = ~act if lost else act
            pos = np.where(show[:, None], r.position[k], np.nan)
            cd = np.stack([np.full(self.n, r.time[k]), r.slot_error[k], r.airspeed[k]], axis=1)
            return {**_xyz(pos), "customdata": _array(cd)}

        hover = ("%{text}<br>t = %{customdata[0]:.1f} s<br>slot error %{customdata[1]:.2f} m"
                 "<br>airspeed %{customdata[2]:.2f} m/s<extra></extra>")  # fmt: skip
        self.animate(
            {
                "type": "scatter3d",
                "mode": "markers",
                "name": "UAVs (whole flight)",
                "scene": "scene2",
                "showlegend": False,
                "hoverinfo": "skip",
                "marker": {"color": self.colours, "size": 3},
            },
            lambda j, k: _xyz(r.position[k]),
        )
        self.animate(
            {"type": "scatter3d", "mode": "markers", "name": "UAVs", "text": self.names,
             "marker": {"color": self.colours, "size": 4 if self.n > 20 else 6,
                        "line": {"color": "white", "width": 1}},
             "hovertemplate": hover},
            lambda j, k: uavs(k, False),
        )  # fmt: skip
        if self.any_lost:
            self.animate(
                {"type": "scatter3d", "mode": "markers", "name": "lost UAVs",
                 "marker": {"color": LOST, "size": 5, "symbol": "x"},
                 "text": [f"{nm} (lost at {t:g} s)" if t is not None else nm
                          for nm, t in zip(self.names, self.lost_at, strict=True)],
                 "hovertemplate": "%{text}<br>t = %{customdata[0]:.1f} s<br>"
                                  "airspeed %{customdata[2]:.2f} m/s<extra></extra>"},
                lambda j, k: uavs(k, True),
            )  # fmt: skip

    def event_points(self) -> list[tuple[float, str, FloatArray]]:
        """(time, label, where in G) of each event the run reached: a lost UAV where it was
        lost, any other event at the formation's centre."""
        r = self.r
        out = []
        for e in r.scenario.events:
            t = float(e.time)
            if t > r.time[-1]:
                continue
            k = min(int(np.searchsorted(r.time, t - 1e-9)), r.time.size - 1)
            act = r.active[max(k - 1, 0)]
            centre = r.position[k][act].mean(axis=0) if act.any() else r.position[k].mean(0)
            if e.kind == "uav_lost" and e.uav is not None:
                out.append((t, f"U{e.uav + 1} lost", r.position[k, e.uav]))
            elif e.kind == "set_offsets":
                tr = float(e.transition or 0.0)
                out.append((t, f"new shape over {tr:g} s" if tr else "new shape", centre))
            elif e.kind == "set_gamma":
                out.append((t, f"γ = {e.gamma:g}", centre))
            else:
                edges = ", ".join(f"U{j + 1}→U{i + 1}" for j, i in e.edges or [])
                out.append((t, f"{e.kind.replace('_', ' ')} {edges}".strip(), centre))
        return out

    def events_3d(self) -> None:
        ev = self.event_points()
        if not ev:
            return
        for scene in ("scene", "scene2"):
            self.add({
                "type": "scatter3d", **_xyz(np.array([p for _, _, p in ev])),
                "mode": "markers+text", "name": "events", "scene": scene,
                "legendgroup": "events", "showlegend": scene == "scene",
                "marker": {"color": "black", "size": 5, "symbol": "circle-open"},
                "text": [f"{label} at {t:g} s" for t, label, _ in ev],
                "textposition": "top center", "textfont": {"size": 10}, "hoverinfo": "text",
            })  # fmt: skip

    def formation_panel(self) -> None:
        """The formation from above in its own axes: each UAV (filled), its slot (open)
        and the segment between them; horizontal axis y (left on the left), vertical x
        forward."""
        r, dec = self.r, self.dec
        uav, slot, act = self.in_formation_axes(dec.frames)
        self.form_range = _formation_range(uav, slot, act)
        small = self.n <= SEGMENTS_UP_TO

        def segments(j: int, k: int) -> dict[str, Any]:
            seg = np.where(act[j][:, None, None], np.stack([uav[j], slot[j]], axis=1), np.nan)
            xy = _with_breaks(seg)
            return {"x": _array(xy[:, 1]), "y": _array(xy[:, 0])}

        def points(j: int, v: FloatArray, *extra: FloatArray) -> dict[str, Any]:
            p = np.where(act[j][:, None], v[j], np.nan)
            return {"x": _array(p[:, 1]), "y": _array(p[:, 0]),
                    "customdata": _array(np.stack([p[:, 2], *extra], axis=1))}  # fmt: skip

        xy = {"type": "scatter", "xaxis": "x2", "yaxis": "y2"}
        if small:
            self.animate({**xy, "mode": "lines", "line": {"color": "#999999", "width": 1},
                          "name": "slot errors", "hoverinfo": "skip", "showlegend": False},
                         segments)  # fmt: skip
        self.animate(
            {**xy, "mode": "markers", "name": "slots", "text": self.names,
             "marker": {"color": "rgba(0,0,0,0)", "size": 10 if small else 5,
                        "line": {"color": self.colours, "width": 2}},
             "hovertemplate": "slot of %{text}<br>forward %{y:.2f} m<br>left %{x:.2f} m<br>"
                              "up %{customdata[0]:.2f} m<extra></extra>"},
            lambda j, k: points(j, slot),
        )  # fmt: skip
        self.animate(
            {**xy, "mode": "markers+text" if small else "markers", "text": self.names,
             "textposition": "middle right", "textfont": {"size": 10},
             "marker": {"color": self.colours, "size": 8 if small else 4},
             "name": "UAVs in the formation", "showlegend": False,
             "hovertemplate": "%{text}<br>forward %{y:.2f} m<br>left %{x:.2f} m<br>"
                              "up %{customdata[0]:.2f} m<br>slot error %{customdata[1]:.2f} m"
                              "<extra></extra>"},
            lambda j, k: points(j, uav, r.slot_error[k]),
        )  # fmt: skip

    def series_panels(self) -> None:
        """The formation error and the minimum separation over time, the events as dotted
        lines (layout shapes) and a cursor at the frame's time."""
        r = self.r
        sep = np.where(np.isfinite(r.min_separation), r.min_separation, np.nan)
        for axis, y, name, colour, unit in (
            ("3", r.formation_error, "formation error", "#1f3b73", ".3f"),
            ("4", sep, "minimum separation", "#7a2a2a", ".2f"),
        ):
            t, v = _envelope(r.time, y, SERIES_POINTS)
            self.add({
                "type": "scatter", "x": _array(t, np.float64), "y": _array(v),
                "mode": "lines", "xaxis": f"x{axis}", "yaxis": f"y{axis}", "name": name,
                "line": {"color": colour, "width": 1.5}, "showlegend": False,
                "hovertemplate": f"t = %{{x:.1f}} s<br>{name} %{{y:{unit}}} m<extra></extra>",
            })  # fmt: skip
        self.fe_range = _series_range(r.formation_error)
        self.ms_range = _series_range(sep)

        def cursor(lo_hi: tuple[float, float], y: FloatArray) -> Callable[[int, int], Any]:
            def make(j: int, k: int) -> dict[str, Any]:
                t = float(r.time[k])
                yk = float(y[k]) if np.isfinite(y[k]) else None
                return {"x": [t, t, t], "y": [lo_hi[0], lo_hi[1], yk]}

            return make

        for axis, rng, y in (("3", self.fe_range, r.formation_error), ("4", self.ms_range, sep)):
            self.animate(
                {"type": "scatter", "mode": "lines+markers", "xaxis": f"x{axis}",
                 "yaxis": f"y{axis}", "showlegend": False, "hoverinfo": "skip",
                 "name": "cursor", "line": {"color": "#d62728", "width": 1},
                 "marker": {"size": [0, 0, 7], "color": "#d62728"}},
                cursor(rng, y),
            )  # fmt: skip

    def layout(self, heading: str, follow: dict[str, Any]) -> dict[str, Any]:
        r, dec = self.r, self.dec
        lo, hi = _equal_box(r)
        span = hi - lo
        ratio = span / span.max()
        t0, t1 = float(r.time[0]), float(r.time[-1])
        shapes, notes = [], []
        for t, label, _ in self.event_points():
            for ax in ("3", "4"):
                dotted = {"color": "#555555", "width": 1, "dash": "dot"}
                shapes.append({"type": "line", "xref": f"x{ax}", "yref": f"y{ax} domain",
                               "x0": t, "x1": t, "y0": 0, "y1": 1, "line": dotted})  # fmt: skip
            notes.append({"x": t, "y": 1, "xref": "x3", "yref": "y3 domain", "text": label,
                          "showarrow": False, "yanchor": "bottom",
                          "font": {"size": 10}})  # fmt: skip
        thr = float(r.scenario.settle_threshold)
        shapes.append({"type": "line", "xref": "x3", "yref": "y3", "x0": t0, "x1": t1,
                       "y0": thr, "y1": thr,
                       "line": {"color": "#2ca02c", "width": 1, "dash": "dash"}})  # fmt: skip
        if not np.isfinite(r.min_separation).any():
            notes.append({"x": 0.5, "y": 0.5, "xref": "x4 domain", "yref": "y4 domain",
                          "text": "fewer than two UAVs", "showarrow": False})  # fmt: skip
        half = self.form_range
        steps = [
            {
                "method": "animate",
                "label": f"{r.time[k]:.1f}",
                "args": [[str(j)], {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
                                    "transition": {"duration": 0}}],
            }
            for j, k in enumerate(dec.frames)
        ]  # fmt: skip
        # Frame duration: the run in about 30 s of playing, 40 ms a frame at least.
        duration = max(40, round(30_000 / max(len(steps), 1)))
        grid: dict[str, Any] = {"showgrid": True, "zeroline": False, "gridcolor": "#e6e6e6"}
        return {
            "title": {"text": heading, "x": 0.01, "y": 0.99, "yanchor": "top",
                      "font": {"size": 15}},
            "margin": {"l": 10, "r": 20, "t": 70, "b": 110},
            "paper_bgcolor": "white",
            "legend": {"orientation": "h", "x": 0.0, "y": 1.0, "yanchor": "bottom",
                       "bgcolor": "rgba(255,255,255,0.7)", "font": {"size": 11}},
            "scene": {  # the close-up: its ranges come with each frame (follow_boxes)
                "domain": {"x": [0.0, 0.5], "y": [0.0, 1.0]},
                "aspectmode": "cube",
                "xaxis": {"title": {"text": "east [m]"}, "range": follow["xaxis"]["range"]},
                "yaxis": {"title": {"text": "north [m]"}, "range": follow["yaxis"]["range"]},
                "zaxis": {"title": {"text": "up [m]"}, "range": follow["zaxis"]["range"]},
                "camera": {"eye": {"x": -1.5, "y": -1.5, "z": 0.9},
                           "center": {"x": 0, "y": 0, "z": -0.12}},
            },
            "scene2": {  # the whole flight
                "domain": {"x": [0.5, 0.78], "y": [0.42, 1.0]},
                "aspectmode": "manual",
                "aspectratio": {"x": ratio[1], "y": ratio[0], "z": ratio[2]},
                "xaxis": {"title": {"text": "east"}, "range": [lo[1], hi[1]], "nticks": 4},
                "yaxis": {"title": {"text": "north"}, "range": [lo[0], hi[0]], "nticks": 4},
                # A flat box has no room for height labels (they would overlap).
                "zaxis": {"title": {"text": "up"}, "range": [lo[2], hi[2]], "nticks": 3,
                          "showticklabels": bool(ratio[2] > 0.15)},
                "camera": {"eye": {"x": -1.1, "y": -1.1, "z": 0.9}},
            },
            "xaxis2": {**grid, "domain": [0.8, 1.0], "anchor": "y2",
                       "range": [half, -half], "title": {"text": "left [m]"}},
            "yaxis2": {**grid, "domain": [0.42, 1.0], "anchor": "x2", "range": [-half, half],
                       "scaleanchor": "x2", "scaleratio": 1,
                       "title": {"text": "forward [m]"}},
            "xaxis3": {**grid, "domain": [0.56, 1.0], "anchor": "y3", "range": [t0, t1],
                       "matches": "x4", "showticklabels": False},
            "yaxis3": {**grid, "domain": [0.19, 0.31], "anchor": "x3", "range": self.fe_range,
                       "title": {"text": "formation<br>error [m]", "font": {"size": 11}}},
            "xaxis4": {**grid, "domain": [0.56, 1.0], "anchor": "y4", "range": [t0, t1],
                       "title": {"text": "t [s]"}},
            "yaxis4": {**grid, "domain": [0.0, 0.12], "anchor": "x4", "range": self.ms_range,
                       "title": {"text": "min<br>separation [m]", "font": {"size": 11}}},
            "shapes": shapes,
            "annotations": [
                *notes,
                {"x": 0.9, "y": 1.0, "xref": "paper", "yref": "paper", "yanchor": "bottom",
                 "showarrow": False, "font": {"size": 12},
                 "text": "formation from above<br>(x forward, y left; slots open)"},
                {"x": 0.64, "y": 1.0, "xref": "paper", "yref": "paper", "yanchor": "bottom",
                 "showarrow": False, "font": {"size": 12}, "text": "the whole flight"},
                {"x": 0.25, "y": 1.0, "xref": "paper", "yref": "paper", "yanchor": "bottom",
                 "showarrow": False, "font": {"size": 12},
                 "text": f"following the formation (a {2 * self.follow_half:.0f} m cube)"},
            ],
            "sliders": [{
                "active": 0, "steps": steps, "x": 0.14, "len": 0.86, "y": 0, "yanchor": "top",
                "pad": {"t": 50, "b": 10},
                "currentvalue": {"prefix": "t = ", "suffix": " s",
                                 "font": {"size": 13, "color": "#222222"}},
                "font": {"color": "rgba(0,0,0,0)"}, "ticklen": 0, "minorticklen": 0,
            }],
            "updatemenus": [{
                "type": "buttons", "direction": "left", "x": 0.0, "y": 0, "xanchor": "left",
                "yanchor": "top", "pad": {"t": 60, "r": 10}, "showactive": False,
                "buttons": [
                    {"label": "▶ play", "method": "animate",
                     "args": [None, {"fromcurrent": True, "mode": "immediate",
                                     "frame": {"duration": duration, "redraw": True},
                                     "transition": {"duration": 0}}]},
                    {"label": "❚❚ pause", "method": "animate",
                     "args": [[None], {"mode": "immediate", "frame": {"duration": 0},
                                       "transition": {"duration": 0}}]},
                ],
            }],
        }  # fmt: skip


def _series_range(y: FloatArray) -> tuple[float, float]:
    """The y range of a time series panel: zero (or its minimum) to its maximum, padded."""
    finite = y[np.isfinite(y)]
    if finite.size == 0:
        return (0.0, 1.0)
    lo, hi = min(0.0, float(finite.min())), float(finite.max())
    if hi <= lo:
        hi = lo + 1.0
    return (lo, hi + 0.05 * (hi - lo))


def _equal_box(result: SimulationResult) -> tuple[FloatArray, FloatArray]:
    """The 3-D scene's lower and upper corners: every UAV and the leader inside, with a
    margin, the axes drawn to one scale (the aspect ratio follows the spans), so the
    formation is not squashed; no span below 1 % of the largest."""
    pts = result.position.reshape(-1, 3)
    if result.leader_position is not None:
        pts = np.concatenate([pts, result.leader_position])
    pts = pts[np.isfinite(pts).all(axis=1)]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = hi - lo
    pad = 0.04 * max(float(span.max()), 10.0)
    lo, hi = lo - pad, hi + pad
    least = 0.01 * float((hi - lo).max())
    mid = 0.5 * (lo + hi)
    half = np.maximum(0.5 * (hi - lo), 0.5 * least)
    return mid - half, mid + half


__all__ = ["DIV_ID", "Decimation", "decimation", "figure", "slot_offsets", "uav_colours",
           "write_html"]  # fmt: skip
