"""Guidance laws from outside the loop (docs/own_law.md): the paper's law written in Python on
the observation flies the built-in run, on both airframe models, with and without the radio;
what the observation holds; the errors of a law that fails, with the run kept."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import uavform
from uavform import GuidanceError, Observation, Scenario
from uavform.laws import consensus_law, formation_errors, saturated_pd_law
from uavform.scenario import Event


def _short(plant: str = "linear", duration: float = 20.0) -> Scenario:
    sc = Scenario.paper()
    sc.plant, sc.duration, sc.record_every = plant, duration, 5
    return sc


def _radio(sc: Scenario) -> Scenario:
    sc.comm.delay, sc.comm.period, sc.comm.loss = 0.1, 0.04, 0.25
    return sc


def _largest_difference(a: uavform.SimulationResult, b: uavform.SimulationResult) -> float:
    assert a.time.shape == b.time.shape and a.status == b.status
    return float(np.nanmax(np.abs(a.position - b.position)))


@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
@pytest.mark.parametrize("radio", [False, True])
def test_the_paper_law_in_python_flies_the_built_in_run(plant: str, radio: bool) -> None:
    sc = _short(plant, 12.0 if plant == "nonlinear" else 40.0)
    sc.sync.mode = "estimator"
    if radio:
        _radio(sc)
    built_in = uavform.simulate(sc, seed=2)
    own = uavform.simulate(sc, seed=2, guidance=consensus_law)
    assert _largest_difference(own, built_in) <= 1e-6
    assert own.steady_state_error == pytest.approx(built_in.steady_state_error, abs=1e-9)


@pytest.mark.parametrize(
    "case", ["events", "velocity_frame", "acceleration_sync", "mission", "placement_all"]
)
def test_the_observation_carries_every_term_of_the_built_in_law(case: str) -> None:
    """The terms a law cannot form from the states alone (slot transitions, lost UAVs, the
    velocity frame's axes, the acceleration sync, a leader with its feed-forward and the
    avoidance, the radio's own-state placement) are in the observation: the Python law still
    flies the built-in run."""
    sc = _short(duration=30.0)
    if case == "events":
        _radio(sc)
        offsets = np.asarray(sc.formation.offsets) * 1.2
        sc.events = [
            Event(time=5.0, kind="set_offsets", offsets=offsets, transition=6.0),
            Event(time=8.0, kind="uav_lost", uav=3),
            Event(time=9.0, kind="link_down", edges=[(0, 1)]),
        ]
    elif case == "velocity_frame":
        sc.formation.frame = "velocity"
    elif case == "acceleration_sync":
        sc.sync.mode = "acceleration"
    elif case == "mission":
        sc = Scenario.mission()
        sc.duration, sc.record_every, sc.events = 40.0, 5, []
        sc.avoidance.radius, sc.avoidance.gain = 30.0, 0.5
    else:
        sc.comm.delay, sc.comm.placement = 0.2, "all"
    built_in = uavform.simulate(sc, seed=4)
    own = uavform.simulate(sc, seed=4, guidance=consensus_law)
    assert _largest_difference(own, built_in) <= 1e-6


def test_the_cpp_consensus_law_flies_the_built_in_run() -> None:
    sc = _radio(_short(duration=30.0))
    built_in = uavform.simulate(sc, seed=1)
    sim = uavform.Simulation(sc, seed=1)
    sim._sim.fly_consensus_law()  # uavform::ConsensusLaw through the C++ interface
    assert _largest_difference(sim.run(), built_in) <= 1e-9


def test_what_the_observation_holds() -> None:
    sc = _radio(_short())
    seen: list[Observation] = []

    def recording(obs: Observation) -> np.ndarray:
        seen.append(obs)
        return consensus_law(obs)

    sim = uavform.Simulation(sc, seed=0, guidance=recording)
    sim.step(60)
    assert [o.step for o in seen] == list(range(60))
    now = sim.observation()
    assert now.step == 60 and now.time == pytest.approx(60 * sc.dt)
    o = seen[-1]
    n, m = o.n, o.indices.shape[0]
    assert o.position.shape == o.velocity.shape == o.offsets.shape == (n, 3)
    assert o.received_position.shape == (m, 3) and o.indptr.shape == (n + 1,)
    np.testing.assert_array_equal(o.offsets, np.asarray(sc.formation.offsets))
    # The topology's links in compressed sparse rows: receiver i hears its in-neighbours.
    edges = sorted((j, i) for i in range(n) for j in o.indices[o.indptr[i] : o.indptr[i + 1]])
    assert edges == sorted((int(j), int(i)) for j, i, _ in sc.topology.edges)
    # Behind a 0.1 s delay and a 0.04 s period nothing used is fresher than the delay; what is
    # not used has no age and no data.
    used = o.active
    assert used.any() and (o.age[used] >= 0.1 - 1e-12).all()
    assert np.isinf(o.age[~used]).all() and (o.received_position[~used] == 0).all()
    # With extrapolation, the data used is the sender's broadcast of `age` ago moved on by
    # its velocity: the consensus errors are what the law sums.
    ep, ev = formation_errors(o)
    assert np.isfinite(ep).all() and np.isfinite(ev).all()
    assert o.alive.all() and o.leader_position is None


def test_a_law_of_another_kind_flies_and_keeps_its_bound() -> None:
    sc = _short(duration=200.0)
    limit = 0.5
    law = saturated_pd_law(kp=1.0, kd=6.0, max_acceleration=limit)
    peak = []

    def watched(obs: Observation) -> np.ndarray:
        a = law(obs)
        peak.append(float(np.linalg.norm(a, axis=1).max()))
        return a

    r = uavform.simulate(sc, seed=0, guidance=watched)
    assert r.status == "ok"
    assert max(peak) <= limit + 1e-12 and max(peak) == pytest.approx(limit)  # it saturates
    assert r.settling_time is not None  # the formation error ends below the threshold
    assert r.formation_error[-1] < 0.02 * r.formation_error[0]
    with pytest.raises(ValueError, match="kd"):
        saturated_pd_law(kp=1.0, kd=0.0, max_acceleration=1.0)


def _stops_at_step_50(output: object) -> object:
    def law(obs: Observation) -> object:
        return output if obs.step == 50 else consensus_law(obs)

    return law


@pytest.mark.parametrize(
    ("output", "message"),
    [
        (np.zeros((4, 3)), r"has shape \(4, 3\), expected \(5, 3\)"),
        (np.full((5, 3), np.nan), r"for UAV 0 is \[nan, nan, nan\], not finite \(5 UAVs\)"),
        ("fast", "not an array of numbers"),
    ],
)
def test_a_bad_output_stops_the_run_with_its_records(output: object, message: str) -> None:
    sc = _short()
    with pytest.raises(GuidanceError, match=message) as err:
        uavform.simulate(sc, seed=3, guidance=_stops_at_step_50(output))
    e = err.value
    assert e.step == 50 and e.time == pytest.approx(50 * sc.dt)
    assert "at step 50 (t = 1 s)" in str(e) and "guidance law law" in str(e)
    kept = e.result
    assert isinstance(kept, uavform.SimulationResult)
    built_in = uavform.simulate(sc, seed=3)
    rows = kept.time.shape[0]
    assert rows == 11 and kept.time[-1] == pytest.approx(50 * sc.dt)  # records 0, 5, ..., 50
    assert np.max(np.abs(kept.position - built_in.position[:rows])) <= 1e-6


def test_an_exception_inside_the_law_is_its_cause() -> None:
    def broken(obs: Observation) -> np.ndarray:
        if obs.step == 30:
            raise KeyError("lost my gains")
        return consensus_law(obs)

    sim = uavform.Simulation(_short(), seed=0, guidance=broken)
    with pytest.raises(GuidanceError, match="broken raised KeyError at step 30") as err:
        sim.run()
    assert isinstance(err.value.__cause__, KeyError)
    assert sim.steps_done == 30 and err.value.result is not None


def test_a_law_that_is_not_callable_is_refused() -> None:
    with pytest.raises(TypeError, match="guidance: expected a callable"):
        uavform.Simulation(Scenario.paper(), guidance=3)  # type: ignore[arg-type]


def test_a_streamed_run_flies_the_law_too(tmp_path: Path) -> None:
    pytest.importorskip("netCDF4")
    sc = _radio(_short())
    law = saturated_pd_law(kp=1.0, kd=6.0, max_acceleration=0.5)
    mem = uavform.simulate(sc, seed=1, guidance=law)
    streamed = uavform.simulate(sc, seed=1, guidance=law, out=tmp_path / "r.nc", chunk_records=7)
    np.testing.assert_array_equal(streamed.load().position, mem.position)
    # And the next run on the thread flies the built-in law again.
    assert _largest_difference(uavform.simulate(sc, seed=1), mem) > 1e-3


def test_a_reused_workspace_observes_its_own_scenario() -> None:
    """simulate reuses the thread's last workspace: a law's observation is set up again for
    each scenario (its links, weights, leader gains and the terms of features that are off)."""
    import uavform.simulation as simulation

    first = _short(duration=10.0)
    first.sync.mode = "acceleration"
    second = Scenario.mission()
    second.duration, second.record_every, second.events = 20.0, 5, []
    simulation._spare.sim = None
    fresh = uavform.simulate(second, seed=4, guidance=consensus_law)
    uavform.simulate(first, seed=4, guidance=consensus_law)
    again = uavform.simulate(second, seed=4, guidance=consensus_law)
    np.testing.assert_array_equal(again.position, fresh.position)
