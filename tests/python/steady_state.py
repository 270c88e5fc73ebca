"""What the noise-covariance and position-error tests share: the paper scenario started in
its steady state, a scenario's spec with a GPS-like position error, the sampled formation
loop, and the normal-approximation confidence interval of a Monte Carlo mean."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy import stats
from uavform import Scenario, _core
from uavform.spec import build_spec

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


def gps_error_spec(sc: Scenario, tau: float | None, c: float) -> _core.ScenarioSpec:
    """The spec of `sc` with a Gauss–Markov position error of correlation time `tau` (None:
    white) whose fraction `c` is common to the formation (docs/sensors.md)."""
    spec = build_spec(sc)
    if tau is not None:
        spec.noise.model = _core.NoiseModel.gauss_markov
        spec.noise.correlation_time = tau
    spec.noise.common_fraction = c
    return spec


def mean_interval(samples: np.ndarray, level: float) -> tuple[float, float]:
    """The two-sided `level` confidence interval of the mean of `samples` (normal
    approximation: the runs are many and independent)."""
    z = stats.norm.ppf(0.5 + level / 2)
    half = z * samples.std(ddof=1) / math.sqrt(samples.size)
    return samples.mean() - half, samples.mean() + half


def sampled_loop(sc: Scenario, d: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The formation's loop over one step from the core's sampled UAV model `d`
    (`_core.sample_uav`), written out from docs/montecarlo.md (the analytic covariance): the
    transition Φ = I ⊗ F − L ⊗ M(γ), and per UAV how its position and velocity noise (6
    columns) enter its own state (`local`) and, through the graph, its neighbours'
    (`coupled`, times −L)."""
    n, nx, dt, g = sc.n, np.asarray(d.F).shape[0], sc.dt, sc.guidance.gamma
    L = np.asarray(sc.topology.laplacian)
    Ba, Be = np.asarray(d.B_a), np.asarray(d.B_e)
    I3 = np.eye(3)
    local, coupled = np.zeros((nx, 6)), np.zeros((nx, 6))
    if sc.sync.mode == "estimator":
        K3, _ = sc.sync.gains()
        local[nx - 6 : nx - 3, :3] = dt * K3 * I3
        local[nx - 3 :, :3] = dt * I3
        local[nx - 6 : nx - 3, 3:] = dt * I3
        coupled[:, 3:] = g * Ba + sc.sync.c * Be
    else:
        coupled[:, :3] = Ba
        coupled[:, 3:] = g * Ba
    Phi = np.kron(np.eye(n), np.asarray(d.F)) - np.kron(L, np.asarray(d.M(g)))
    return Phi, local, coupled
