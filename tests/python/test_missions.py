"""Missions (docs/missions.md): the leader's planned path, the formation in the leader's
axes with and without feed-forward, the autopilot's limits, separation and avoidance."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from uavform import ConfigError, Scenario
from uavform.scenario import Avoidance, Event, Leader, Segment

DEG = math.pi / 180.0


def _turning(plant: str = "point_mass", feedforward: str = "full", turn: float = 3.0) -> Scenario:
    """The mission's formation without air, GPS error, radio or events, flying straight for
    10 s and then turning right at ``turn`` deg/s for good, started on its slots."""
    sc = Scenario.mission()
    sc.events = []
    sc.noise = uavform.scenario.Noise()
    sc.comm = uavform.scenario.Comm()
    sc.turbulence = uavform.scenario.Turbulence()
    sc.plant = plant
    lead = sc.guidance.leader
    assert lead is not None
    lead.feedforward = feedforward
    lead.trajectory = [Segment("straight", duration=10.0), Segment("turn", rate=turn * DEG,
                                                                   duration=1e4)]  # fmt: skip
    _start_on_slots(sc)
    return sc


def _start_on_slots(sc: Scenario) -> None:
    lead = sc.guidance.leader
    assert lead is not None
    v = np.asarray(lead.velocity)
    chi = math.atan2(v[1], v[0])
    c, s = math.cos(chi), math.sin(chi)
    for u, o in zip(sc.uavs, sc.formation.offsets, strict=True):
        u.position = np.asarray(lead.position) + [o[0] * c + o[1] * s, o[0] * s - o[1] * c, o[2]]
        u.airspeed, u.flight_path_angle, u.course = float(np.linalg.norm(v)), 0.0, chi


# ---------------------------------------------------------------- the leader's path
def test_leader_path_matches_its_integrals_at_random_times() -> None:
    lead = Leader([0.0, 0.0, 500.0], [21.6, 31.2, 0.0], [1.0], [
        Segment("straight", duration=12.0), Segment("climb", rate=1.5, duration=20.0),
        Segment("turn", rate=-4 * DEG, duration=45.0), Segment("speed", target=30.0, accel=0.4),
    ])  # fmt: skip
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0.0, 120.0, 40))
    grid = np.linspace(0.0, 120.0, 240001)
    dense = lead.path(grid)
    from scipy.integrate import cumulative_trapezoid

    pos = dense["position"][0] + cumulative_trapezoid(dense["velocity"], grid, axis=0, initial=0)
    vel = dense["velocity"][0] + cumulative_trapezoid(dense["acceleration"], grid, axis=0,
                                                      initial=0)  # fmt: skip
    at = lead.path(t)
    for k, tk in enumerate(t):
        q = int(round(tk / 120.0 * 240000))
        near = lead.path(grid[q])
        assert np.allclose(near["position"][0], pos[q], atol=1e-4)
        # The acceleration jumps where a turn or a speed change starts: the trapezoid's
        # error there is about h × jump / 2.
        assert np.allclose(near["velocity"][0], vel[q], atol=2e-3)
        assert np.all(np.isfinite(at["position"][k]))
    # A turn is a circle of radius V / rate about the point V / rate to its inside.
    turn = lead.path(np.linspace(32.0, 77.0, 50))
    v = float(np.linalg.norm(turn["velocity"][0, :2]))
    chi = turn["course"]
    right = np.stack([-np.sin(chi), np.cos(chi)], 1)  # of the course (G: x north, y east)
    centre = turn["position"][:, :2] + v / (-4 * DEG) * right
    assert np.ptp(centre, axis=0).max() < 1e-6


def test_bad_segments_name_their_key() -> None:
    sc = Scenario.mission()
    assert sc.guidance.leader is not None
    sc.guidance.leader.trajectory[1].duration = 0.0
    with pytest.raises(ConfigError, match=r"guidance\.leader\.trajectory\[1\]\.duration"):
        sc.validate()
    with pytest.raises(ConfigError, match=r"trajectory\[0\]\.rate"):
        Scenario.from_dict({**Scenario.mission().to_dict(), "guidance": {"leader": {
            **Scenario.mission().to_dict()["guidance"]["leader"],
            "trajectory": [{"kind": "straight", "duration": 1.0, "rate": 2.0}]}}})  # fmt: skip
    sc = Scenario.mission()
    sc.guidance.leader = None
    with pytest.raises(ConfigError, match=r"formation\.frame.*virtual leader"):
        sc.validate()


# ---------------------------------------------------------------- tracking a turn
def test_full_feedforward_tracks_a_turn_exactly_on_the_point_mass() -> None:
    sc = _turning("point_mass", "full")
    sc.duration = 120.0
    r = uavform.simulate(sc)
    assert r.status == "ok"
    # Where the turn starts, the slots' velocity R_L' s jumps by ω|s| (the leader's axes
    # start turning at once), which no aircraft follows at once; once that has settled
    # (its time constant is a few seconds), the slots are tracked up to the zero-order hold.
    turning = r.time > 60.0
    assert np.nanmax(r.slot_error[turning]) < 1e-3
    assert r.leader_position is not None
    # The slot of the leader frame: UAV 1 20 m behind the leader along its course.
    lead = sc.guidance.leader
    assert lead is not None
    path = lead.path(r.time)
    chi = path["course"]
    slot0 = path["position"] - 20.0 * np.stack([np.cos(chi), np.sin(chi), 0 * chi], 1)
    assert np.allclose(r.leader_position, path["position"], atol=1e-9)
    # Absolutely, UAV 1 lags its slot by the hold's residual over the leader gain: 1 cm.
    assert np.max(np.linalg.norm(r.position[:, 0] - slot0, axis=1)[turning]) < 2e-2


def _predicted_turn_errors(sc: Scenario, turn: float) -> np.ndarray:
    """The steady slot errors of the point mass without feed-forward in a steady turn at
    rate ω (docs/missions.md): with M = L + diag(b), (M (1 + iωγ) − ω²) E = F, F_i =
    −(iVω − ω²(s_x − i s_y)) in the turning complex plane; slot error |E_i − mean E|."""
    lead = sc.guidance.leader
    assert lead is not None
    w, V, gamma = turn * DEG, float(np.linalg.norm(lead.velocity[:2])), sc.guidance.gamma
    M = sc.topology.laplacian + np.diag(lead.weights)
    s = np.asarray(sc.formation.offsets)
    F = -(1j * V * w - w * w * (s[:, 0] - 1j * s[:, 1]))
    E = np.linalg.solve(M * (1 + 1j * w * gamma) - w * w * np.eye(sc.n), F)
    return np.abs(E - E.mean())


def test_without_feedforward_a_turn_leaves_the_predicted_steady_error() -> None:
    sc = _turning("point_mass", "none", turn=3.0)
    sc.duration = 900.0  # the slowest mode decays with a time constant of about 100 s
    r = uavform.simulate(sc)
    assert r.status == "ok"
    steady = r.time > 700.0
    measured = r.slot_error[steady].mean(axis=0)
    predicted = _predicted_turn_errors(sc, 3.0)
    assert np.allclose(measured, predicted, rtol=0.10), (measured, predicted)
    assert np.ptp(r.slot_error[steady], axis=0).max() < 0.02 * predicted.max()  # steady


# ---------------------------------------------------------------- the mission
@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
def test_the_mission_flies_with_the_defaults(plant: str) -> None:
    sc = Scenario.mission()
    sc.plant = plant
    r = uavform.simulate(sc)
    assert r.status == "ok", r.reason
    assert r.active[-1].tolist() == [True, True, True, False, True]
    lead = sc.guidance.leader
    assert lead is not None
    start = math.degrees(math.atan2(lead.velocity[1], lead.velocity[0]))
    course = np.degrees(np.unwrap(r.course[:, 0]))
    assert course[r.time > 280].mean() - start == pytest.approx(180.0, abs=5.0)  # turned
    assert r.position[-1, 0, 2] - r.position[0, 0, 2] == pytest.approx(50.0, abs=10.0)
    assert np.nanmax(r.slot_error[r.time > 60.0]) < 15.0
    assert r.safety(2.0).time_below == 0.0


# ---------------------------------------------------------------- separation and avoidance
def _swap(avoid: bool) -> Scenario:
    """The mission's shape in still air, its UAVs 2 and 3 (5 m either side, 10 m below
    U1) swapping slots at 20 s over 20 s: their paths cross."""
    sc = _turning("linear", "full")
    lead = sc.guidance.leader
    assert lead is not None
    lead.trajectory = []
    sc.duration = 300.0
    to = np.array(sc.formation.offsets, dtype=float)
    to[[1, 2]] = to[[2, 1]]
    sc.events = [Event(time=20.0, kind="set_offsets", offsets=to, transition=20.0)]
    if avoid:
        sc.avoidance = Avoidance(radius=5.0, gain=5.0)
    return sc


def test_swapped_slots_collide_without_avoidance_and_not_with_it() -> None:
    bare = uavform.simulate(_swap(False))
    assert bare.min_separation.min() < 1.0
    assert bare.safety(1.0).closest_pair == (1, 2)
    kept = uavform.simulate(_swap(True))
    assert kept.status == "ok"
    assert kept.min_separation.min() > 2.5

    # ... and the formation still reaches its new shape: the detour's error decays (with the
    # formation's slowest mode, a time constant of about 70 s here) towards zero.
    def worst(t0: float, t1: float) -> float:
        return float(np.nanmax(kept.slot_error[(kept.time >= t0) & (kept.time < t1)]))

    assert worst(250.0, 300.0) < 0.4 * worst(100.0, 150.0)
    assert worst(290.0, 300.0) < 0.2


def test_safety_against_brute_force() -> None:
    sc = Scenario.mission()
    sc.duration = 60.0
    r = uavform.simulate(sc)
    d = np.linalg.norm(r.position[:, :, None, :] - r.position[:, None, :, :], axis=-1)
    n = r.n
    iu = np.triu_indices(n, 1)
    pairs = d[:, iu[0], iu[1]]
    live = r.active[:, iu[0]] & r.active[:, iu[1]]
    pairs = np.where(live, pairs, np.inf)
    assert np.array_equal(r.min_separation, pairs.min(axis=1))
    k = pairs.argmin(axis=1)
    assert np.array_equal(r.closest_pair, np.stack([iu[0][k], iu[1][k]], 1))
    radius = float(np.quantile(r.min_separation, 0.3))
    rep = r.safety(radius)
    below = r.min_separation < radius
    dt = float(np.diff(r.time)[0])
    assert rep.time_below == pytest.approx(below.sum() * dt)
    assert rep.entries == int(below[0]) + int(np.sum(below[1:] & ~below[:-1]))
    q = int(np.argmin(r.min_separation))
    assert rep.closest_distance == r.min_separation[q] and rep.closest_time == r.time[q]
    assert rep.closest_pair == tuple(r.closest_pair[q])
    with pytest.raises(ValueError, match="radius"):
        r.safety(-1.0)


def test_a_mission_result_file_keeps_the_leader_and_the_separation(tmp_path) -> None:
    sc = Scenario.mission()
    sc.duration = 20.0
    r = uavform.simulate(sc)
    r.to_netcdf(tmp_path / "mission.nc")
    back = uavform.SimulationResult.from_netcdf(tmp_path / "mission.nc")
    assert back.leader_position is not None and r.leader_position is not None
    assert back.leader_position.tobytes() == r.leader_position.tobytes()
    assert back.min_separation.tobytes() == r.min_separation.tobytes()
    assert np.array_equal(back.closest_pair, r.closest_pair)
    assert back.scenario == sc


def test_a_monte_carlo_study_of_the_mission() -> None:
    sc = Scenario.mission()
    sc.duration = 30.0
    mc = uavform.monte_carlo(sc, 4, seed=1, workers=1, progress=False)
    assert mc.finished == 4 and np.all(np.isfinite(mc.metric("final_formation_error")))
