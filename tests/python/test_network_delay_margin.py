"""The delay margin of the paper loop with dead reckoning (docs/network.md, "The delay margin,
from long runs"), judged from the decay rate of long noise-free runs, not from 200 s: 3 s of
delay is slow but stable, 3.8 s still decays, 4 s grows."""

from __future__ import annotations

import numpy as np
import uavform
from uavform.scenario import Scenario


def _paper(delay: float, duration: float, scale: float = 1.0) -> Scenario:
    """The noise-free paper scenario with ``delay`` on every link; ``scale`` < 1 moves Table 1's
    initial errors (positions off the slots, speeds, courses, flight-path angles) that much
    closer, so the run stays linear."""
    sc = Scenario.paper()
    sc.noise.position_std = 0.0
    sc.duration = duration
    sc.record_every = 25
    sc.comm.delay = delay
    if scale != 1.0:
        off = np.asarray(sc.to_spec().offsets).T
        p = np.array([u.position for u in sc.uavs], dtype=float)
        c = (p - off).mean(axis=0)
        course = np.mean([u.course for u in sc.uavs])
        for i, u in enumerate(sc.uavs):
            u.position = off[i] + c + scale * (p[i] - off[i] - c)
            u.airspeed = 38.0 + scale * (u.airspeed - 38.0)
            u.flight_path_angle = scale * u.flight_path_angle
            u.course = course + scale * (u.course - course)
    return sc


def _envelope(r: uavform.SimulationResult, start: float, stop: float) -> float:
    t, e = np.asarray(r.time), np.asarray(r.formation_error)
    return float(e[(t >= start) & (t < stop)].max())


def test_three_seconds_of_delay_is_slow_but_stable() -> None:
    r = uavform.simulate(_paper(3.0, 1000.0))
    assert r.status == "ok"
    assert float(r.formation_error[np.searchsorted(r.time, 200.0)]) > 1.0  # unsettled at 200 s
    assert r.settling_time is not None and 250.0 < r.settling_time < 300.0
    # The envelope's decay rate over 400–900 s: about 0.022 1/s.
    rate = np.log(_envelope(r, 800, 900) / _envelope(r, 400, 500)) / 400.0
    assert -0.03 < rate < -0.015
    assert _envelope(r, 900, 1000) < 1e-5


def test_the_margin_lies_between_3_8_and_4_seconds() -> None:
    below = uavform.simulate(_paper(3.8, 2000.0, scale=1e-4))
    above = uavform.simulate(_paper(4.0, 900.0, scale=1e-4))
    assert below.status == above.status == "ok"
    # 3.8 s: decays at about 0.002 1/s (e^-2 over 1,000 s).
    assert _envelope(below, 1900, 2000) < 0.3 * _envelope(below, 900, 1000)
    # 4 s: grows at about 0.0037 1/s.
    assert _envelope(above, 800, 900) > 5.0 * _envelope(above, 200, 300)
