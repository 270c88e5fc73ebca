"""The step API: ``uavform.Simulation`` stepped k at a time gives ``simulate``'s arrays bit
for bit, its ``state`` is what is recorded at record steps, stepping past the end is a
no-op, and a run whose output would not fit is refused at once."""

from __future__ import annotations

import time

import numpy as np
import pytest
import uavform
from uavform.simulation import SimulationState

ARRAYS = ("time", "position", "airspeed", "flight_path_angle", "course", "pitch", "heading",
          "bank", "slot_error", "formation_error", "cross_coupled_error")  # fmt: skip


def short_paper(plant: str = "linear", mode: str = "estimator") -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.plant = plant
    sc.sync.mode = mode
    sc.duration = 20.0
    sc.record_every = 4
    return sc


def assert_same(a: uavform.SimulationResult, b: uavform.SimulationResult) -> None:
    for name in ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name
    assert (a.status, a.settling_time, a.steady_state_error) == (
        b.status,
        b.settling_time,
        b.steady_state_error,
    )


@pytest.mark.parametrize(
    ("plant", "mode"),
    [("linear", "estimator"), ("nonlinear", "acceleration"), ("point_mass", "off")],
)
@pytest.mark.parametrize("ks", [[1], [7], [1000], [1, 7, 0, 333, 2]])
def test_stepping_is_simulate_bit_for_bit(plant: str, mode: str, ks: list[int]) -> None:
    sc = short_paper(plant, mode)
    whole = uavform.simulate(sc, seed=3)
    sim = uavform.Simulation(sc, seed=3)
    q = 0
    while sim.step(ks[q % len(ks)]):
        q += 1
    assert sim.finished and sim.steps_done == sim.total_steps == 1000
    assert sim.time == pytest.approx(20.0)
    assert_same(sim.result(), whole)
    assert sim.result() is sim.result()  # the finished result is kept, not copied again


def test_state_matches_the_recorded_series() -> None:
    sc = short_paper()
    whole = uavform.simulate(sc, seed=1)
    sim = uavform.Simulation(sc, seed=1)
    seen = 0
    while True:
        if sim.steps_done % sc.record_every == 0:
            r = sim.steps_done // sc.record_every
            st = sim.state
            assert isinstance(st, SimulationState)
            assert st.time == whole.time[r]
            assert st.position.shape == (5, 3) and st.velocity.shape == (5, 3)
            np.testing.assert_array_equal(st.position, whole.position[r])
            for name in ("airspeed", "flight_path_angle", "course", "pitch", "heading", "bank"):
                np.testing.assert_array_equal(getattr(st, name), getattr(whole, name)[r])
            # Linear plant: |v| is the airspeed (still air, no sideslip in the kinematics).
            np.testing.assert_allclose(np.linalg.norm(st.velocity, axis=1), st.airspeed, rtol=1e-12)
            part = sim.result()
            assert part.time.shape == (r + 1,)
            np.testing.assert_array_equal(part.position, whole.position[: r + 1])
            seen += 1
        if sim.finished:
            break
        sim.step()
    assert seen == len(whole.time)


def test_state_is_a_copy() -> None:
    sim = uavform.Simulation(short_paper())
    st = sim.state
    st.position[:] = 0.0
    assert not np.all(sim.state.position == 0.0)


def test_stepping_after_the_end_is_a_no_op() -> None:
    sim = uavform.Simulation(short_paper())
    res = sim.run()
    t = sim.time
    assert sim.step() is False and sim.step(50) is False
    assert sim.time == t and sim.steps_done == sim.total_steps
    assert sim.result() is res
    np.testing.assert_array_equal(sim.state.position, res.position[-1])


@pytest.mark.parametrize("k", [-1, 1.5, True, "2"])
def test_bad_step_count(k: object) -> None:
    sim = uavform.Simulation(short_paper())
    with pytest.raises(ValueError, match="^k = "):
        sim.step(k)  # type: ignore[arg-type]


def test_output_beyond_the_limit_is_refused_at_once() -> None:
    sc = uavform.Scenario.paper()
    sc.duration = 2e6
    sc.record_every = 1
    t0 = time.perf_counter()
    with pytest.raises(uavform.ConfigError, match="^record_every: ") as info:
        uavform.simulate(sc, max_output_bytes=2**30)
    assert time.perf_counter() - t0 < 10.0  # nothing was run
    assert info.value.path == "record_every"
    msg = str(info.value)
    need = (100_000_000 + 1) * 8 * (5 + 13 * 5)  # time, errors, separation and pair; 13 per UAV
    assert str(need) in msg and str(2**30) in msg
    fit = int(msg.split("record_every = ")[1].split()[0])
    sc.record_every = fit
    assert uavform._core.output_bytes(uavform.spec.build_spec(sc)) <= 2**30
    sc.record_every = fit - 1
    assert uavform._core.output_bytes(uavform.spec.build_spec(sc)) > 2**30
    # The default limit is the available memory: 24 GB of records do not fit here either.
    sc.record_every = 1
    sc.duration = 4e7  # 2e9 steps: countable, but a terabyte of records
    with pytest.raises(uavform.ConfigError, match="^record_every: "):
        uavform.Simulation(sc)
    # A batch checks every worker's buffers the same way before it starts.
    with pytest.raises(uavform.ConfigError, match="^record_every: "):
        uavform.monte_carlo(sc, runs=2, workers=1, progress=False)


@pytest.mark.parametrize("limit", [-1, 1.5, True, 2**64])
def test_bad_output_limit(limit: object) -> None:
    with pytest.raises(ValueError, match="^max_output_bytes = "):
        uavform.Simulation(short_paper(), max_output_bytes=limit)  # type: ignore[arg-type]


def test_plot_calls_the_plotting_package(monkeypatch: pytest.MonkeyPatch) -> None:
    import importlib

    seen = {}

    class FakePlots:
        @staticmethod
        def plot_simulation(result, kind, ax):  # noqa: ANN001, ANN205
            seen.update(result=result, kind=kind, ax=ax)
            return "axes"

    real = importlib.import_module

    def fake_import(name: str, *args: object) -> object:
        return FakePlots if name == "uavform.plots" else real(name, *args)

    monkeypatch.setattr(importlib, "import_module", fake_import)
    res = uavform.simulate(short_paper())
    assert res.plot(kind="slot_error", ax="ax") == "axes"
    assert seen["result"] is res and (seen["kind"], seen["ax"]) == ("slot_error", "ax")
