"""What the noise-covariance tests share: the paper scenario started in its steady state, and
the normal-approximation confidence interval of a Monte Carlo mean."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats
from uavform import Scenario

CHI = math.radians(55.3)  # the paper formation's axes heading


def in_formation(plant: str, mode: str, sigma: float, duration: float = 100.0) -> Scenario:
    """The paper scenario started in its steady state (every UAV in its slot at the trim
    speed, level, on course 55.3°), so that only the noise moves it."""
    sc = Scenario.paper()
    sc.plant = plant
    sc.sync.mode = mode
    sc.noise.position_std = sigma
    sc.duration = duration
    for i, u in enumerate(sc.uavs):
        u.position = np.array([0.0, 0.0, 500.0]) + np.asarray(sc.formation.offsets)[i]
        u.airspeed = sc.trim_airspeed
        u.flight_path_angle = 0.0
        u.course = CHI
    return sc


def mean_interval(samples: np.ndarray, level: float) -> tuple[float, float]:
    """The two-sided `level` confidence interval of the mean of `samples` (normal
    approximation: the runs are many and independent)."""
    z = stats.norm.ppf(0.5 + level / 2)
    half = z * samples.std(ddof=1) / math.sqrt(samples.size)
    return samples.mean() - half, samples.mean() + half
