"""When events apply and where the metrics start (docs/network.md, docs/metrics.md): an event
beyond any countable run never applies, a set_offsets after the run's end leaves the metrics
as they are, the window starts after the transition in force at the end (a later set_offsets
restarts the blend), a lost UAV leaves the velocity frame's axes, a message period beyond
any run broadcasts at t = 0 only (the ideal radio it became before), a file's set_offsets is
read in its formation's axes, and a transition's slot rates are fed forward."""

from __future__ import annotations

import importlib.resources
from pathlib import Path

import numpy as np
import pytest
import uavform
from uavform._toml import read_toml
from uavform.scenario import Event


def _paper(duration: float = 120.0) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.noise.position_std = 0.0
    sc.duration = duration
    return sc


def _with_events(sc: uavform.Scenario, events: list[dict]) -> uavform.Scenario:
    return uavform.Scenario.from_dict({**sc.to_dict(), "events": events})


@pytest.mark.parametrize("time", [1e17, 1e18, 1e300])
def test_an_event_beyond_any_run_never_applies(time: float) -> None:
    sc = _with_events(_paper(10.0), [{"kind": "uav_lost", "time": time, "uav": 1}])
    r = uavform.simulate(sc)
    assert r.active.all() and np.isfinite(r.slot_error).all()


def test_a_set_offsets_after_the_end_leaves_the_metrics_as_they_are() -> None:
    sc = _paper()
    plain = uavform.simulate(sc)
    offsets = sc.to_dict()["formation"]["offsets"]
    late = [{"kind": "set_offsets", "time": 500.0, "offsets": offsets, "transition": 10.0}]
    r = uavform.simulate(_with_events(sc, late))
    assert plain.settling_time is not None
    assert r.settling_time == plain.settling_time
    assert r.steady_state_error == plain.steady_state_error


def test_the_window_starts_after_the_transition_in_force_at_the_end() -> None:
    """A 100 s transition from 10 s, cut at 20 s by a jump back to the first shape: the
    blend is over at 20 s, so the settling time and the steady-state window count from
    t0 = 20 s (not 110 s), as computed here from the recorded formation error."""
    sc = _paper()
    d = sc.to_dict()
    first = np.array(d["formation"]["offsets"], dtype=float)
    wider = (first * 1.5).tolist()
    events = [
        {"kind": "set_offsets", "time": 10.0, "offsets": wider, "transition": 100.0},
        {"kind": "set_offsets", "time": 20.0, "offsets": first.tolist(), "transition": 0.0},
    ]
    r = uavform.simulate(_with_events(sc, events))
    t, e = r.time, r.formation_error
    t0, threshold = 20.0, sc.settle_threshold
    above = np.flatnonzero((t >= t0 - 1e-9) & (e >= threshold))
    expected_settle = t[above[-1] + 1] if above.size else t[t >= t0 - 1e-9][0]
    assert expected_settle < 110.0
    assert r.settling_time == pytest.approx(expected_settle, abs=1e-12)
    window = t >= max(0.75 * t[-1], t0) - 1e-9
    assert r.steady_state_error == pytest.approx(np.sqrt(np.mean(e[window] ** 2)), rel=1e-12)


def test_a_lost_uav_leaves_the_velocity_frames_axes() -> None:
    """Frame `velocity`: the metrics' axes are those of the mean horizontal velocity of the
    UAVs still in the formation; the slot errors recomputed from the recorded states with
    the four that remain match, and with all five they do not."""
    sc = _paper(60.0)
    sc.formation.frame = "velocity"
    sc = _with_events(sc, [{"kind": "uav_lost", "time": 0.1, "uav": 2}])
    r = uavform.simulate(sc)
    k = -1
    offsets = np.asarray(sc.formation.offsets, dtype=float)  # (n, 3) in (fwd, left, up)
    chi, V, gam = r.course[k], r.airspeed[k], r.flight_path_angle[k]
    vel = np.stack([V * np.cos(gam) * np.cos(chi), V * np.cos(gam) * np.sin(chi)], axis=1)

    def slot_errors(keep: np.ndarray) -> np.ndarray:
        mv = vel[keep].sum(axis=0)
        c, s = mv / np.linalg.norm(mv)
        # (fwd, left, up) to G (north, east, up) at course (c, s): left is to port.
        g = np.stack([c * offsets[:, 0] + s * offsets[:, 1],
                      s * offsets[:, 0] - c * offsets[:, 1], offsets[:, 2]], axis=1)  # fmt: skip
        slot = r.position[k] - g
        rel = slot - slot[r.active[k]].mean(axis=0)
        return np.linalg.norm(rel - rel[r.active[k]].mean(axis=0), axis=1)

    got = r.slot_error[k]
    assert np.isnan(got[2])
    np.testing.assert_allclose(got[r.active[k]], slot_errors(r.active[k])[r.active[k]], rtol=1e-9)
    every = slot_errors(np.ones(sc.n, dtype=bool))
    assert np.abs(got[r.active[k]] - every[r.active[k]]).max() > 1e-3


def test_a_period_beyond_any_run_broadcasts_at_the_start_only() -> None:
    sc = _paper(4.0)
    sc.comm.period = 1e19
    r = uavform.simulate(sc)
    stats = r.link_stats
    assert len(stats) == 9 and (stats["sent"] == 1).all()


def test_a_files_set_offsets_is_read_in_the_formations_axes(tmp_path: Path) -> None:
    """The paper file gives its offsets in formation axes (`axes_heading_deg = 55.3`); a
    `set_offsets` in the same file is read in the same axes, so copying the formation's rows
    into it changes nothing (the run is the plain one bit for bit), and the scenario's
    dictionary (offsets in G) reads back to the same event."""
    text = importlib.resources.files("uavform").joinpath("data/paper.toml").read_text()
    (tmp_path / "paper.toml").write_text(text)
    d = read_toml(tmp_path / "paper.toml")
    assert "axes_heading_deg" in d["formation"]
    rows = d["formation"]["offsets"]
    d["events"] = [{"kind": "set_offsets", "time": 50.0, "offsets": rows, "transition": 5.0}]
    sc = uavform.Scenario.from_dict(d)
    np.testing.assert_array_equal(sc.events[0].offsets, sc.formation.offsets)
    plain = uavform.Scenario.builtin("paper")
    a, b = uavform.simulate(plain, seed=1), uavform.simulate(sc, seed=1)
    np.testing.assert_array_equal(a.formation_error, b.formation_error)
    again = uavform.Scenario.from_dict(sc.to_dict())
    np.testing.assert_array_equal(again.events[0].offsets, sc.events[0].offsets)


def test_a_transitions_slot_rates_are_fed_forward() -> None:
    """A 20 s set_offsets (the slots widened threefold, halved in length) against the same
    quintic path of offsets taken as 100 jumps of 0.2 s, which feed no slot velocity or
    acceleration forward: the fed-forward transition peaks at under a third of the
    staircase's slot error (measured 1.05 m against 5.54 m, noise-free)."""
    sc = _paper(160.0)
    s0 = np.asarray(sc.formation.offsets, dtype=float)
    s1 = s0 * np.array([0.5, 3.0, 1.0])
    t0, T = 100.0, 20.0
    smooth = sc.copy()
    smooth.events = [Event(time=t0, kind="set_offsets", offsets=s1, transition=T)]
    stair = sc.copy()
    taus = np.arange(1, 101) / 100.0
    blend = taus**3 * (10.0 - 15.0 * taus + 6.0 * taus**2)
    stair.events = [
        Event(time=t0 + T * tau, kind="set_offsets", offsets=s0 + b * (s1 - s0), transition=0.0)
        for tau, b in zip(taus, blend, strict=True)
    ]

    def peak(s: uavform.Scenario) -> float:
        r = uavform.simulate(s)
        assert r.status == "ok"
        return float(np.nanmax(r.slot_error[(r.time >= t0) & (r.time <= t0 + 40.0)]))

    fed, jumps = peak(smooth), peak(stair)
    assert jumps > 3.0
    assert fed < jumps / 3.0
