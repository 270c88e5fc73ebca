"""A 100,000-UAV ring runs a few steps inside the suite's budget (docs/metrics.md, "At scale";
docs/performance.md): the set-up and the pair searches are no longer quadratic, and what they
find is what the ring's geometry says."""

from __future__ import annotations

import numpy as np
import uavform


def test_a_100000_uav_ring_runs_and_measures_its_pairs() -> None:
    sc = uavform.Scenario.build("ring", 100_000, topology=("ring", 2), plant="linear",
                                duration=0.04)  # fmt: skip
    sc.record_every = 1
    r = uavform.simulate(sc, threads=2)
    assert r.status == "ok" and r.position.shape == (3, 100_000, 3)
    # On a ring the closest two UAVs are neighbours on it: the smallest distance between
    # consecutive UAVs, from the recorded positions.
    p = r.position[0]
    gaps = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1)
    assert abs(r.min_separation[0] - gaps.min()) <= 1e-9 * gaps.min()
    i, j = r.closest_pair[0]
    assert j - i == 1 or (i, j) == (0, 99_999)
    # Started in their slots: every slot position is the same point, up to rounding.
    assert r.formation_error[0] < 1e-6
