"""The figures of a run are readable: the 3-D trajectories on equal scales, the formation's
shape as a top view in its own axes (the points are the recorded positions turned into those
axes, the circles the slots in force), the scenario's events marked on every figure against
time and a lost UAV's lines ending at its loss, no text outside its figure, the Monte Carlo
legend clear of the histograms, and ``uavform run --plots`` writing every figure."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from uavform.scenario import Event

plt = pytest.importorskip("matplotlib.pyplot")
from matplotlib.text import Text  # noqa: E402
from uavform.plots import (  # noqa: E402
    SHAPE_FRACTIONS,
    SIMULATION_KINDS,
    monte_carlo_summary,
    plot_simulation,
)

pytestmark = pytest.mark.filterwarnings("ignore::uavform.UavformWarning")  # short runs
TIME_KINDS = [k for k in SIMULATION_KINDS if k not in ("trajectory", "shape")]
LOST = 3  # U4


def _short(duration: float, record_every: int = 10) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.duration = duration
    sc.record_every = record_every
    return sc


def _mirrored(sc: uavform.Scenario) -> np.ndarray:
    new = np.array(sc.formation.offsets, dtype=float)
    new[:, 1] *= -1.0  # the V mirrored east–west
    return new


@pytest.fixture(scope="module")
def plain() -> uavform.SimulationResult:
    return uavform.simulate(_short(12.0))


@pytest.fixture(scope="module")
def events() -> uavform.SimulationResult:
    """Every kind of event; the shape's snapshots (0, 10, 20, 30, 40 s) fall before, after
    the end of the 12–18 s transition, at and after the loss of U4."""
    sc = _short(40.0)
    sc.events = [
        Event(time=8.0, kind="link_down", edges=[(0, 1)]),
        Event(time=12.0, kind="set_offsets", offsets=_mirrored(sc), transition=6.0),
        Event(time=20.0, kind="set_gamma", gamma=4.0),
        Event(time=30.0, kind="uav_lost", uav=LOST),
    ]
    return uavform.simulate(sc)


@pytest.fixture(scope="module")
def velocity_frame() -> uavform.SimulationResult:
    """The paper's slots given in formation axes (forward, left, up)."""
    sc = _short(12.0)
    fla = np.array([[0, 0, 0], [-4, 4, -4], [-4, -4, -4], [-8, 8, -8], [-8, -8, -8]], float)
    sc.formation = uavform.scenario.Formation(fla, "velocity")
    return uavform.simulate(sc)


@pytest.fixture(autouse=True)
def _close_figures() -> Any:
    yield
    plt.close("all")


def _runs(request: pytest.FixtureRequest, name: str) -> uavform.SimulationResult:
    return request.getfixturevalue(name)


# ---------------------------------------------------------------- 3-D trajectories
@pytest.mark.parametrize("name", ["plain", "events"])
def test_trajectories_are_on_equal_scales(request: pytest.FixtureRequest, name: str) -> None:
    r = _runs(request, name)
    ax = plot_simulation(r, "trajectory").axes[0]
    limits = np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()])
    ranges = limits[:, 1] - limits[:, 0]
    aspect = np.asarray(ax.get_box_aspect(), dtype=float)
    np.testing.assert_allclose(aspect / aspect[0], ranges / ranges[0], rtol=1e-9)
    # The horizontal span is kilometres, the climb tens of metres: on equal scales the
    # vertical side is the shortest, and every position lies within the limits.
    assert aspect[2] < min(aspect[0], aspect[1])
    pos = r.position.reshape(-1, 3)
    assert np.all((pos >= limits[:, 0]) & (pos <= limits[:, 1]))


def test_a_lost_uavs_path_ends_at_its_loss(events: uavform.SimulationResult) -> None:
    ax = plot_simulation(events, "trajectory").axes[0]
    (line,) = [ln for ln in ax.lines if ln.get_label() == f"U{LOST + 1}"]
    x = np.asarray(line.get_data_3d()[0], dtype=float)
    assert np.isfinite(x).sum() == events.active[:, LOST].sum() < len(events.time)
    assert not events.active[-1, LOST]


# ---------------------------------------------------------------- the formation's shape
def _independent_frame(r: uavform.SimulationResult, k: int) -> tuple[np.ndarray, float]:
    """Positions relative to the centre of the UAVs in the formation, in axes along their
    mean horizontal ground velocity (x forward, y left: (sin χ, −cos χ) in G), and χ."""
    act = r.active[k]
    vh = r.ground_speed[k] * np.cos(r.flight_path_angle[k])
    v = np.array([(vh * np.cos(r.course[k]))[act].sum(), (vh * np.sin(r.course[k]))[act].sum()])
    chi = math.atan2(v[1], v[0])
    fwd = np.array([math.cos(chi), math.sin(chi), 0.0])
    left = np.array([math.sin(chi), -math.cos(chi), 0.0])
    rel = r.position[k] - r.position[k][act].mean(axis=0)
    return np.stack([rel @ fwd, rel @ left, rel[:, 2]], axis=1), chi


def _points(ax: Any, gid: str) -> np.ndarray:
    return np.array([np.ravel(ln.get_xydata()) for ln in ax.lines if ln.get_gid() == gid])


@pytest.mark.parametrize("name", ["plain", "events", "velocity_frame"])
def test_shape_points_are_the_positions_in_formation_axes(
    request: pytest.FixtureRequest, name: str
) -> None:
    r = _runs(request, name)
    fig = plot_simulation(r, "shape")
    assert len(fig.axes) == len(SHAPE_FRACTIONS)
    ground = r.scenario.formation.frame == "ground"
    for ax, f in zip(fig.axes, SHAPE_FRACTIONS, strict=True):
        k = round(f * (len(r.time) - 1))
        act = r.active[k]
        rel, chi = _independent_frame(r, k)
        assert f"t = {r.time[k]:g} s" in ax.get_title()
        for i in range(r.n):
            drawn = _points(ax, f"U{i + 1}")
            if not act[i]:
                assert drawn.size == 0  # a lost UAV is not drawn
                continue
            np.testing.assert_allclose(drawn, [rel[i, :2]], atol=1e-9)
        # Slots: the offsets in force (after the transition: the mirrored ones), about
        # their mean over the UAVs in the formation; ground offsets turned like positions.
        offsets = np.array(r.scenario.formation.offsets, dtype=float)
        if r.scenario.events and r.time[k] >= 18.0:
            offsets = np.array(r.scenario.events[1].offsets, dtype=float)
        if ground:
            c, s = math.cos(chi), math.sin(chi)
            north, east = offsets[:, 0], offsets[:, 1]
            offsets = np.stack([north * c + east * s, north * s - east * c, offsets[:, 2]], 1)
        offsets = offsets - offsets[act].mean(axis=0)
        np.testing.assert_allclose(_points(ax, "slot"), offsets[act, :2], atol=1e-9)
        # With the vertical parts the distance of a UAV from its slot is its recorded
        # 3-D slot error (docs/metrics.md) in either frame.
        dist = np.linalg.norm(rel[act] - offsets[act], axis=1)
        np.testing.assert_allclose(dist, r.slot_error[k, act], rtol=1e-7, atol=1e-9)


def test_shape_during_a_transition_uses_the_blended_slots(
    events: uavform.SimulationResult,
) -> None:
    """Halfway through the 12–18 s transition the slots are the quintic blend of the old
    and the new offsets (docs/network.md): a dot's distance from its circle, with the
    heights, is still the recorded slot error."""
    fig, ax = plt.subplots()
    uavform.plots.formation_shape(events, ax=ax, times=[15.0])
    k = int(np.argmin(np.abs(events.time - 15.0)))
    rel, chi = _independent_frame(events, k)
    tau = (events.time[k] - 12.0) / 6.0
    sigma = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    old = np.array(events.scenario.formation.offsets, dtype=float)
    offsets = old + sigma * (np.array(events.scenario.events[1].offsets) - old)
    c, s = math.cos(chi), math.sin(chi)
    north, east = offsets[:, 0], offsets[:, 1]
    offsets = np.stack([north * c + east * s, north * s - east * c, offsets[:, 2]], 1)
    offsets -= offsets.mean(axis=0)
    assert 0.1 < sigma < 0.9
    np.testing.assert_allclose(_points(ax, "slot"), offsets[:, :2], atol=1e-9)
    dist = np.linalg.norm(rel - offsets, axis=1)
    np.testing.assert_allclose(dist, events.slot_error[k], rtol=1e-7, atol=1e-9)


def test_shape_on_given_axes(plain: uavform.SimulationResult) -> None:
    fig, ax = plt.subplots()
    assert plot_simulation(plain, "shape", ax=ax) is fig
    assert f"t = {plain.time[-1]:g} s" in ax.get_title()
    assert ax.get_xlabel() == "forward [m]" and ax.get_ylabel() == "left [m]"
    with pytest.raises(ValueError, match="ax: expected 5 axes"):
        uavform.plots.formation_shape(plain, ax=[ax, ax])


# ---------------------------------------------------------------- events on time figures
@pytest.mark.parametrize("kind", TIME_KINDS)
def test_events_are_marked_on_every_time_figure(
    events: uavform.SimulationResult, plain: uavform.SimulationResult, kind: str
) -> None:
    ax = plot_simulation(events, kind).axes[0]
    marks = [ln for ln in ax.lines if ln.get_gid() == "event"]
    assert sorted(float(ln.get_xdata()[0]) for ln in marks) == [8.0, 12.0, 20.0, 30.0]
    assert all(ln.get_xdata()[0] == ln.get_xdata()[1] for ln in marks)  # vertical
    labels = {t.get_text() for t in ax.texts if t.get_gid() == "event"}
    assert labels == {"U1→U2 down", "shape (6 s)", "γ = 4", "U4 lost"}
    if kind != "formation_error":
        (u4,) = [ln for ln in ax.lines if ln.get_label() == f"U{LOST + 1}"]
        y = np.asarray(u4.get_ydata(), dtype=float)
        assert np.array_equal(np.isfinite(y), events.active[:, LOST])
    ax = plot_simulation(plain, kind).axes[0]
    assert not [ln for ln in ax.lines if ln.get_gid() == "event"]


# ---------------------------------------------------------------- layout
def _drawn_texts(fig: Any) -> list[Any]:
    """Every visible, non-empty text of the figure that is drawn: tick labels only of the
    ticks within their axis's view (matplotlib keeps labels of the others, undrawn)."""
    ticks: dict[int, bool] = {}
    for ax in fig.axes:
        for axis in ax._axis_map.values():
            lo, hi = sorted(axis.get_view_interval())
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                inside = lo - 1e-9 * (hi - lo) <= tick.get_loc() <= hi + 1e-9 * (hi - lo)
                for label in (tick.label1, tick.label2):
                    ticks[id(label)] = inside
    return [t for t in fig.findobj(Text)
            if t.get_visible() and t.get_text().strip() and ticks.get(id(t), True)]  # fmt: skip


def _text_outside(fig: Any) -> list[str]:
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    out = []
    for t in _drawn_texts(fig):
        e = t.get_window_extent(renderer)
        if e.x0 < box.x0 - 0.5 or e.y0 < box.y0 - 0.5 or e.x1 > box.x1 + 0.5 or e.y1 > box.y1 + 0.5:
            out.append(f"{t.get_text()!r} at {e.bounds}")
    return out


@pytest.mark.parametrize("kind", SIMULATION_KINDS)
def test_no_text_outside_the_figure(events: uavform.SimulationResult, kind: str) -> None:
    fig = plot_simulation(events, kind)
    assert _text_outside(fig) == []


@pytest.fixture(scope="module")
def study() -> Any:
    """Long enough to settle (about 81 s): both panels have values and legends."""
    variants = {"paper": {}, "estimator": {"sync.mode": "estimator"}}
    return uavform.monte_carlo(_short(100.0), 4, seed=3, variants=variants, workers=1,
                               progress=False)  # fmt: skip


def test_monte_carlo_legend_is_clear_of_the_histograms(study: Any) -> None:
    fig = monte_carlo_summary(study)
    assert _text_outside(fig) == []
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        assert legend is not None
        lb = legend.get_window_extent(renderer)
        bars = [p.get_window_extent(renderer) for p in ax.patches]
        assert bars  # the histograms' steps and the CI bands
        assert not [b.bounds for b in bars if b.overlaps(lb)], lb.bounds


# ---------------------------------------------------------------- uavform run --plots
def _file(kind: str) -> str:
    return f"{'trajectory_3d' if kind == 'trajectory' else kind}.png"


def test_run_plots_writes_every_kind(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from uavform.cli import main

    assert main(["run", "paper", "--plots", str(tmp_path / "fig")]) == 0
    names = {_file(k) for k in SIMULATION_KINDS}
    assert "shape.png" in names
    assert {p.name for p in (tmp_path / "fig").iterdir()} == names
    for name in names:
        assert (tmp_path / "fig" / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    out = capsys.readouterr().out
    assert all(name in out for name in names), out


def test_shape_in_the_leaders_axes_is_the_slot_error() -> None:
    """formation.frame = "leader": the slots turn with the leader's planned course, so in
    the figure's axes (along the UAVs' mean velocity) a UAV's distance from its slot is its
    recorded slot error, in the turn too."""
    sc = uavform.Scenario.mission()
    sc.noise, sc.comm = uavform.scenario.Noise(), uavform.scenario.Comm()
    sc.turbulence, sc.events, sc.duration = uavform.scenario.Turbulence(), [], 120.0
    r = uavform.simulate(sc)
    fig = plot_simulation(r, "shape")
    for ax, f in zip(fig.axes, SHAPE_FRACTIONS, strict=True):
        k = round(f * (len(r.time) - 1))
        rel, _ = _independent_frame(r, k)
        slots = _points(ax, "slot")
        assert np.allclose(_points(ax, "U1"), [rel[0, :2]], atol=1e-9)
        horizontal = np.linalg.norm(rel[:, :2] - slots, axis=1)
        assert np.all(horizontal <= r.slot_error[k] + 1e-7)
