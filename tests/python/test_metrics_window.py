"""The steady-state window after a reconfiguration (docs/metrics.md): it starts at
max(0.75 t_last, t₀), t₀ the end of the last `set_offsets` transition, for the steady-state
error and, in Monte Carlo, for each UAV's RMS slot error alike; a run whose window holds no
sample has no steady-state error. The references are the recorded series of `simulate`."""

from __future__ import annotations

import math

import numpy as np
import uavform
from uavform import _core
from uavform.scenario import Event


def _reconfigured(duration: float, at: float, transition: float) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.plant = "point_mass"
    sc.duration = duration
    offsets = 1.5 * np.asarray(sc.formation.offsets)
    sc.events = [Event(time=at, kind="set_offsets", offsets=offsets, transition=transition)]
    return sc


def test_a_transition_that_ends_after_the_run_leaves_no_steady_state() -> None:
    sc = _reconfigured(20.0, 15.0, 10.0)  # the slots still move when the run ends
    r = uavform.simulate(sc, seed=1)
    assert r.status == "ok"
    assert r.steady_state_error is None and r.settling_time is None
    batch = _core.run_batch([sc.to_spec()], 1, 0, 1, workers=1)
    assert math.isnan(float(np.asarray(batch["steady_state_error"]).reshape(-1)[0]))
    assert np.isnan(np.asarray(batch["rms_slot_error"])).all()


def test_monte_carlo_slot_errors_share_the_steady_state_window() -> None:
    sc = _reconfigured(40.0, 32.0, 0.0)  # t₀ = 32 s after the last quarter's 30 s
    r = uavform.simulate(sc, seed=3)
    assert r.status == "ok"
    window = r.time >= 32.0 - 1e-9
    assert window.sum() < (r.time >= 30.0 - 1e-9).sum()
    batch = _core.run_batch([sc.to_spec()], 3, 0, 1, workers=1)  # run 0 is simulate's run
    rms = np.sqrt(np.mean(r.slot_error[window] ** 2, axis=0))
    np.testing.assert_allclose(np.asarray(batch["rms_slot_error"]).reshape(-1), rms, rtol=1e-12)
    sse = math.sqrt(np.mean(r.formation_error[window] ** 2))
    assert r.steady_state_error is not None
    np.testing.assert_allclose(r.steady_state_error, sse, rtol=1e-12)
    batch_sse = float(np.asarray(batch["steady_state_error"]).reshape(-1)[0])
    np.testing.assert_allclose(batch_sse, sse, rtol=1e-12)
