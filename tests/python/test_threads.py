"""Threads for one run (docs/architecture.md, "Threads"): the same arrays bit for bit for any
number of threads, with every feature on; the argument checked."""

from __future__ import annotations

import numpy as np
import pytest
import uavform
from uavform import Scenario, _core
from uavform.scenario import Event
from uavform.spec import build_spec

SERIES = ("position", "slot_error", "formation_error", "min_separation", "closest_pair",
          "airspeed", "flight_path_angle", "course", "cross_coupled_error")  # fmt: skip


def _everything(n: int, plant: str) -> Scenario:
    """n UAVs on a ring with chords, the estimator, Gauss–Markov GPS error with a common part,
    turbulence, a delayed, periodic, lossy radio, a lost UAV, a lost link and a change of
    shape during the run."""
    sc = Scenario.build("ring", n, topology=("ring", 2), plant=plant, duration=1.0)
    sc.record_every = 5
    sc.sync.mode = "estimator"
    sc.noise.model, sc.noise.correlation_time, sc.noise.common_fraction = "gauss_markov", 30.0, 0.3
    # Turbulence independent per UAV: a frozen field over a 25 km ring would be too large.
    sc.turbulence.model, sc.turbulence.intensity = "dryden", "light"
    sc.turbulence.correlation = "independent"
    sc.turbulence.read_tables("light")
    sc.comm.delay, sc.comm.period, sc.comm.loss = 0.1, 0.04, 0.2
    offsets = np.asarray(sc.formation.offsets) * 1.1
    sc.events = [
        Event(time=0.3, kind="uav_lost", uav=7),
        Event(time=0.4, kind="link_down", edges=[(1, 2)]),
        Event(time=0.5, kind="set_offsets", offsets=offsets, transition=0.3),
    ]
    return sc


@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
def test_any_number_of_threads_gives_the_same_run(plant: str) -> None:
    n = 2000 if plant == "linear" else 300
    spec = build_spec(_everything(n, plant))
    runs = [_core.simulate(spec, 11, 0, None, k) for k in (1, 2, 4)]
    for k, out in zip((2, 4), runs[1:], strict=True):
        for name in SERIES:
            a, b = np.asarray(runs[0][name]), np.asarray(out[name])
            assert np.array_equal(a, b, equal_nan=True), (plant, name, k)
        for key in ("diverged", "diverged_uav", "reason", "settling_time", "steady_state_error"):
            assert out[key] == runs[0][key] or (
                out[key] != out[key] and runs[0][key] != runs[0][key]
            )


def test_the_public_api_takes_threads() -> None:
    sc = Scenario.paper()
    one = uavform.simulate(sc, seed=2)
    two = uavform.simulate(sc, seed=2, threads=3)
    assert np.array_equal(one.position, two.position)
    assert one.steady_state_error == two.steady_state_error
    sim = uavform.Simulation(sc, seed=2, threads=2)
    sim.step(100)
    assert sim._sim.threads == 2
    assert np.array_equal(sim.result().position, one.position[: sim.result().position.shape[0]])


def test_a_divergence_is_reported_for_the_first_uav_whatever_the_split() -> None:
    sc = Scenario.build("ring", 300, topology=("ring", 2), plant="linear", duration=30.0)
    sc.guidance.gamma = 60.0  # far beyond the inner loop: the formation diverges
    sc.topology = sc.topology.scaled(20.0)
    spec = build_spec(sc)
    outs = [_core.simulate(spec, 0, 0, None, k) for k in (1, 2, 3)]
    assert outs[0]["diverged"]
    keys = ("diverged_uav", "reason", "diverged_at")
    for o in outs[1:]:
        assert [o[k] for k in keys] == [outs[0][k] for k in keys]


@pytest.mark.parametrize("bad", [0, -1, 2000, 1.5, True, "2"])
def test_bad_thread_counts_are_refused(bad: object) -> None:
    with pytest.raises((TypeError, ValueError), match="threads"):
        uavform.simulate(Scenario.paper(), threads=bad)  # type: ignore[arg-type]
