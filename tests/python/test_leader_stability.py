"""The virtual leader in the stability analysis (docs/stability.md, "A virtual leader"):
decomposed against dense, the critical pinning gain against the simulator, the point mass
never limited."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from uavform import Scenario
from uavform.scenario import Leader


def _led(weights: list[float], plant: str = "linear", sync: str = "off") -> Scenario:
    sc = Scenario.paper()
    sc.plant, sc.sync.mode = plant, sync
    sc.noise.position_std = 0.0
    chi = math.radians(55.3)
    sc.guidance.leader = Leader([20.0, 0.0, 500.0], [38 * math.cos(chi), 38 * math.sin(chi), 0.0],
                                weights)  # fmt: skip
    return sc


@pytest.mark.parametrize("sync", ["off", "estimator"])
def test_decomposed_equals_the_dense_matrix(sync: str) -> None:
    sc = _led([0.1, 0.0, 0.05, 0.0, 0.2], sync=sync)
    dec = uavform.analyze_stability(sc, "decomposed")
    den = uavform.analyze_stability(sc, "direct")
    assert dec.rigid_motion_eigenvalues.size == 0  # the leader pins the rigid motion
    a = np.sort_complex(dec.eigenvalues)
    b = np.sort_complex(den.eigenvalues)
    assert np.allclose(a, b, atol=1e-8)
    assert dec.stable == den.stable and dec.max_real_part == pytest.approx(den.max_real_part)


def test_a_uav_the_leader_does_not_reach_is_not_stable() -> None:
    rep = uavform.analyze_stability(_led([0.0, 0.0, 0.0, 0.1, 0.0]))
    assert not rep.stable and "hear neither the virtual leader" in rep.reason


def _decay_rate(r: uavform.SimulationResult) -> float:
    half = r.time >= r.time[-1] / 2
    t, e = r.time[half], r.slot_error[half].max(axis=1)
    windows = np.array_split(np.arange(t.size), 10)
    peaks = np.array([e[w].max() for w in windows])
    times = np.array([t[w[np.argmax(e[w])]] for w in windows])
    return float(np.polyfit(times, np.log(peaks), 1)[0])


def test_critical_leader_gain_against_the_simulator() -> None:
    sc = _led([0.1, 0.0, 0.0, 0.0, 0.0])
    cont = uavform.critical_leader_gain(sc)
    b = uavform.critical_leader_gain(sc, sampled=True)  # the loop the simulator flies
    assert cont is not None and 0.2 < cont < 0.25
    assert b is not None and 0.13 < b < 0.16
    for factor, settles in [(0.8, True), (1.25, False)]:
        s = sc.copy()
        assert s.guidance.leader is not None
        s.guidance.leader.weights = np.array([factor * b, 0, 0, 0, 0])
        s.duration, s.record_every = 600.0, 10
        r = uavform.simulate(s)
        rate = -math.inf if r.status == "diverged" else _decay_rate(r)
        if settles:
            assert r.status == "ok" and rate < 0.0, (factor, rate)
        else:
            assert r.status == "diverged" or rate > 0.0, (factor, rate)


def test_the_point_mass_is_never_limited() -> None:
    assert uavform.critical_leader_gain(_led([0.1] * 5, plant="point_mass"), high=50.0) is None


def test_critical_leader_gain_needs_a_leader() -> None:
    with pytest.raises(ValueError, match="leader"):
        uavform.critical_leader_gain(Scenario.paper())


def test_the_command_line_reports_the_critical_leader_gain(tmp_path, capsys) -> None:
    from uavform.cli import main

    sc = _led([0.1, 0.0, 0.0, 0.0, 0.0])
    sc.to_toml(tmp_path / "led.toml")
    assert main(["stability", str(tmp_path / "led.toml")]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.startswith("critical leader gain"))
    assert float(line.split()[3]) == pytest.approx(uavform.critical_leader_gain(sc), rel=1e-5)
    assert "rigid-motion eigenvalues: none" in out
