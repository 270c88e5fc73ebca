"""The interactive replay (docs/replay.md): what the page holds, its geometry against the
recorded metrics, its bounds for long runs and large formations, the commands, and the
mission's page in a real headless browser."""

from __future__ import annotations

import base64
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from replay_browser import check_page, find_browser
from uavform import replay
from uavform.cli import main

pytest.importorskip("plotly")


@pytest.fixture(scope="module")
def mission() -> uavform.SimulationResult:
    return uavform.simulate(uavform.Scenario.mission())


def _decode(spec: Any) -> np.ndarray:
    """A plotly.js binary array (or a plain list) as numpy."""
    if isinstance(spec, dict):
        a = np.frombuffer(base64.b64decode(spec["bdata"]), dtype="<" + spec["dtype"])
        if "shape" in spec:
            a = a.reshape([int(d) for d in spec["shape"].split(",")])
        return a
    return np.asarray(spec, dtype=float)


def _trace(fig: dict[str, Any], name: str) -> int:
    return next(i for i, d in enumerate(fig["data"]) if d.get("name") == name)


def test_formation_panel_shows_the_slot_errors(mission: uavform.SimulationResult) -> None:
    """In the formation panel's axes the distance from each UAV to its slot is its recorded
    slot error, in every frame of the leader-frame mission (through the shape change and
    after the loss) and of a velocity-frame and a ground-frame formation."""
    velocity = uavform.Scenario.build("v", 5, frame="velocity", duration=40.0, perturb=3.0)
    ground = uavform.Scenario.paper()
    ground.duration = 40.0
    for r, tol in ((mission, 0.02), (uavform.simulate(velocity), 1e-6),
                   (uavform.simulate(ground), 1e-6)):  # fmt: skip
        b = replay._Builder(r, replay.decimation(r))
        k = np.arange(r.time.size)
        uav, slot, act = b.in_formation_axes(k)
        gap = np.linalg.norm(uav - slot, axis=2)
        assert np.array_equal(act, r.active)
        assert np.nanmax(np.abs(gap - r.slot_error)[act]) < tol
        # Forward is along the mean ground velocity: the UAVs' mean velocity has no left part.
        f, left = b.formation_axes(k)
        assert np.allclose(np.einsum("kd,kd->k", f, left), 0.0)
        assert np.allclose(left[:, 2], 0.0) and np.allclose(np.linalg.norm(left, axis=1), 1.0)


@pytest.mark.filterwarnings("ignore::uavform.UavformWarning")  # a 1 s run
def test_left_of_the_course() -> None:
    """Flying north (χ = 0) left is west (−y in G); flying east, left is north."""
    sc = uavform.Scenario.build("line_abreast", 3, course=0.0, duration=1.0)
    r = uavform.simulate(sc)
    f, left = replay._Builder(r, replay.decimation(r)).formation_axes(np.array([0]))
    assert np.allclose(f[0], [1, 0, 0], atol=1e-9) and np.allclose(left[0], [0, -1, 0], atol=1e-9)
    sc = uavform.Scenario.build("line_abreast", 3, course=np.pi / 2, duration=1.0)
    r = uavform.simulate(sc)
    f, left = replay._Builder(r, replay.decimation(r)).formation_axes(np.array([0]))
    assert np.allclose(left[0], [1, 0, 0], atol=1e-9)


def test_slot_offsets_blend_through_the_transition(mission: uavform.SimulationResult) -> None:
    """The mission's shape change at 150 s over 20 s: the old offsets before, halfway at
    160 s (the quintic blend is 1/2 at τ = 1/2), the new ones from 170 s on."""
    sc = mission.scenario
    old, new = sc.formation.offsets, sc.events[0].offsets
    s = replay.slot_offsets(mission, np.array([0.0, 149.98, 160.0, 170.0, 300.0]))
    assert np.allclose(s[0], old) and np.allclose(s[1], old)
    assert np.allclose(s[2], 0.5 * (old + new))
    assert np.allclose(s[3], new) and np.allclose(s[4], new)


def test_mission_page_holds_the_panels(
    mission: uavform.SimulationResult, tmp_path: Path
) -> None:  # fmt: skip
    fig = replay.figure(mission)
    names = [d.get("name") for d in fig["data"]]
    for want in ("paths", "after the loss", "leader's path", "trails (10 s)", "UAVs",
                 "lost UAVs", "leader", "events", "slots", "UAVs in the formation",
                 "formation error", "minimum separation", "cursor"):  # fmt: skip
        assert want in names, want
    assert len(fig["frames"]) == 300
    assert fig["frames"][-1]["data"][0]["type"] == "scatter3d"
    lay = fig["layout"]
    assert lay["scene"]["aspectmode"] == "cube"  # the close-up: equal axes, equal ranges
    box = fig["frames"][0]["layout"]["scene"]
    spans = [np.ptp(box[a]["range"]) for a in ("xaxis", "yaxis", "zaxis")]
    assert np.allclose(spans, spans[0])
    over = lay["scene2"]  # the whole flight: ranges in the ratio of the aspect
    ratio = [np.ptp(over[a]["range"]) for a in ("xaxis", "yaxis", "zaxis")]
    aspect = [over["aspectratio"][a] for a in "xyz"]
    assert np.allclose(np.array(ratio) / max(ratio), aspect)
    assert lay["yaxis2"]["scaleanchor"] == "x2"  # the formation from above: equal scale
    assert len(lay["sliders"][0]["steps"]) == 300 and lay["updatemenus"][0]["buttons"]
    # Every UAV in its panel colour in every panel; the loss of U4 at 250 s.
    colours = replay.uav_colours(5)
    assert fig["data"][_trace(fig, "UAVs")]["marker"]["color"] == colours
    assert fig["data"][_trace(fig, "slots")]["marker"]["line"]["color"] == colours
    j = int(np.searchsorted(mission.time[replay.decimation(mission).frames], 260.0))
    frame = dict(zip(fig["frames"][j]["traces"], fig["frames"][j]["data"], strict=True))
    x = _decode(frame[_trace(fig, "UAVs")]["x"])
    lost = _decode(frame[_trace(fig, "lost UAVs")]["x"])
    assert np.isnan(x[3]) and np.isfinite(x[[0, 1, 2, 4]]).all()
    assert np.isfinite(lost[3]) and np.isnan(lost[[0, 1, 2, 4]]).all()
    # Hovering a UAV shows the frame's time, its slot error and its airspeed.
    uavs = fig["data"][_trace(fig, "UAVs")]
    assert all(w in uavs["hovertemplate"] for w in ("t = ", "slot error", "airspeed"))
    k = replay.decimation(mission).frames[j]
    hover = _decode(frame[_trace(fig, "UAVs")]["customdata"])
    assert np.allclose(hover[:, 0], mission.time[k])
    assert np.allclose(hover[:, 1], mission.slot_error[k], rtol=1e-6, equal_nan=True)
    assert np.allclose(hover[:, 2], mission.airspeed[k], rtol=1e-6)
    labels = fig["data"][_trace(fig, "events")]["text"]
    assert labels == ["new shape over 20 s at 150 s", "U4 lost at 250 s"]
    # The cursor follows the frames.
    cur = _trace(fig, "cursor")
    frame = dict(zip(fig["frames"][j]["traces"], fig["frames"][j]["data"], strict=True))
    assert frame[cur]["x"][0] == pytest.approx(mission.time[replay.decimation(mission).frames[j]])
    # The file: plotly.js inside, nothing loaded from elsewhere.
    page = tmp_path / "mission.html"
    mission.to_html(page)
    text = page.read_text()
    assert not re.search(r"<script[^>]+src=", text)
    assert "Plotly.newPlot" in text and len(text) > 4_000_000
    assert [p.name for p in tmp_path.iterdir()] == ["mission.html"]  # no temporary left


@pytest.mark.parametrize("case", ["long", "large"])
def test_decimation_keeps_the_page_small(case: str, tmp_path: Path) -> None:
    """5 UAVs over 10,001 records and 200 UAVs: a few hundred frames at most, the first and
    the last record among them, the frames' points within the budget, a file under 10 MB."""
    if case == "long":
        sc = uavform.Scenario.mission()
        sc.record_every, sc.duration = 1, 200.0
        sc.events = sc.events[:1]
    else:
        sc = uavform.Scenario.build("grid", 200, duration=30.0, perturb=2.0)
    r = uavform.simulate(sc)
    dec = replay.decimation(r)
    assert 90 <= dec.frames.size <= 300
    assert dec.frames[0] == 0 and dec.frames[-1] == r.time.size - 1
    assert np.all(np.diff(dec.frames) > 0)
    fig = replay.figure(r)
    points = 0
    for frame in fig["frames"]:
        for d in frame["data"]:
            points += max(_decode(d[a]).shape[0] for a in ("x", "customdata") if a in d)
    assert points <= 200_000
    page = tmp_path / f"{case}.html"
    replay.write_html(r, page)
    assert page.stat().st_size < 10_000_000


def test_options_are_checked(mission: uavform.SimulationResult, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="max_frames"):
        mission.to_html(tmp_path / "x.html", max_frames=1)
    with pytest.raises(TypeError, match="trail_points"):
        mission.to_html(tmp_path / "x.html", trail_points=2.5)
    with pytest.raises(ValueError, match="trail"):
        mission.to_html(tmp_path / "x.html", trail=0.0)
    with pytest.raises(TypeError):
        mission.to_html(tmp_path / "x.html", frames=10)
    assert not list(tmp_path.iterdir())
    fig = replay.figure(mission, max_frames=20, trail=5.0, trail_points=6)
    assert len(fig["frames"]) == 20 and fig["data"][_trace(fig, "trails (5 s)")]


@pytest.mark.filterwarnings("ignore::uavform.UavformWarning")  # a 20 s study
def test_commands(mission: uavform.SimulationResult, tmp_path: Path,
                  capsys: pytest.CaptureFixture[str]) -> None:  # fmt: skip
    nc = tmp_path / "run.nc"
    sc = uavform.Scenario.paper()
    sc.duration = 20.0
    assert main(["run", "paper", "--out", str(nc),
                 "--html", str(tmp_path / "run.html")]) == 0  # fmt: skip
    assert "replay written to" in capsys.readouterr().out
    assert main(["view", str(nc), "--html", str(tmp_path / "view.html"),
                 "--max-frames", "50"]) == 0  # fmt: skip
    assert (tmp_path / "view.html").read_text().count('"method":"animate"') == 50 + 2
    assert main(["view", str(tmp_path / "missing.nc"), "--html", str(tmp_path / "m.html")]) == 2
    assert "no such file" in capsys.readouterr().err
    mc = uavform.monte_carlo(sc, runs=2, workers=1)
    mc.to_netcdf(tmp_path / "mc.nc")
    assert main(["view", str(tmp_path / "mc.nc"), "--html", str(tmp_path / "m.html")]) == 2
    assert "Monte Carlo study, not a single run" in capsys.readouterr().err
    assert not (tmp_path / "m.html").exists()


def test_mission_in_headless_chromium(mission: uavform.SimulationResult, tmp_path: Path) -> None:
    """The page in a real browser: every trace and frame built, no JavaScript error, the
    slider follows Plotly.animate to a later frame and the 3-D markers move, and the
    screenshot is a picture (not blank)."""
    browser = find_browser()
    if browser is None:
        pytest.skip("no headless Chromium (apt-get install chromium-headless-shell)")
    mpimg = pytest.importorskip("matplotlib.image")
    page = tmp_path / "mission.html"
    mission.to_html(page)
    fig = replay.figure(mission)
    png = tmp_path / "mission.png"
    got = check_page(browser, page, png)  # the screenshot after the check's animation
    assert "error" not in got, got
    assert got["errors"] == []
    # 3-D: the paths, the flight after the loss, the leader's path in both scenes, the
    # trails (and the lost UAV's), the markers in both scenes, the leader, the lost UAV,
    # the events in both; the formation: segments, slots, UAVs; two series, two cursors.
    assert got["traces"] == len(fig["data"]) == 19
    assert got["frames"] == len(fig["frames"]) == 300 == got["slider_steps"]
    assert set(got["frame_traces"]) == {len(fig["frames"][0]["traces"])}
    assert got["slider_active"] == got["target"] == 200
    # The scenes' x is east (G's y): plotly's 3-D axes are right-handed, north-east-up is not.
    assert np.allclose(got["before"], mission.position[0, :, 1], atol=1e-3)
    k = replay.decimation(mission).frames[200]
    after = np.array([np.nan if v is None else v for v in got["after"]], dtype=float)
    want = np.where(mission.active[k], mission.position[k, :, 1], np.nan)
    assert np.allclose(after, want, atol=1e-2, equal_nan=True)
    assert got["range_after"] != got["range_before"]  # the close-up followed the formation
    img = mpimg.imread(png)[..., :3]
    assert img.shape[:2] == (900, 1400)
    assert img.std() > 0.05 and (img.mean(axis=2) < 0.9).mean() > 0.02
