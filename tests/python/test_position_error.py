"""Gauss–Markov and common-mode position error (docs/sensors.md), through the simulator.

The error a UAV measures is not recorded, so a probe formation makes it visible: point-mass
UAVs that hear nobody and follow a fixed virtual leader, ``a_i = −b [(ρ_i + e_i − s_i − ℓ) +
γ (v_i − v_ℓ)]`` (docs/guidance.md), without velocity noise. The point mass is exact under the
zero-order hold, so the recorded positions give each step's acceleration and velocity, and
from them ``e_i`` at every step. The references are independent of the library: a
re-implementation of the documented random streams (docs/montecarlo.md) in pure Python, the
closed-form moments of the Gauss–Markov process, and the noise-free run."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from documented_streams import domain_key, normals, stream_key
from scipy import stats
from steady_state import gps_error_spec
from uavform import Scenario, _core
from uavform.spec import build_spec

B, GAMMA, DT = 1.0, 2.0, 0.02  # the probe's leader weight, guidance gain and step
COMMON_DOMAIN = 0x436F6D6D6F  # "Commo"


# The documented streams (tests/python/documented_streams.py) as arrays.
def _normals(key: int, count: int) -> np.ndarray:
    return np.array(normals(key, count))


def _common_key(seed: int, run: int) -> int:
    return domain_key(COMMON_DOMAIN, seed, run, 0)


def _gauss_markov(xi: np.ndarray, sigma: float, tau: float | None) -> np.ndarray:
    """e_0 = σ ξ_0, e_k = φ e_{k−1} + σ √(1 − φ²) ξ_k per axis (rows = steps); white: σ ξ."""
    if tau is None:
        return sigma * xi
    phi = math.exp(-DT / tau)
    e = np.empty_like(xi)
    e[0] = sigma * xi[0]
    for k in range(1, len(xi)):
        e[k] = phi * e[k - 1] + sigma * math.sqrt(1.0 - phi * phi) * xi[k]
    return e


def test_python_streams_match_the_library() -> None:
    for seed, run, uav in [(0, 0, 0), (7, 3, 2), (2026, 11, 4)]:
        np.testing.assert_array_equal(
            _normals(stream_key(seed, run, uav), 9), _core.stream_normals(seed, run, uav, 9)
        )


# ------------------------------------------------------------------------------ probe
def probe(n: int, duration: float, sigma: float = 1.0) -> Scenario:
    """n point-mass UAVs that hear nobody, each pinned to a fixed leader in its slot."""
    sc = Scenario.paper()
    sc.plant = "point_mass"
    sc.dt = DT
    sc.duration = duration
    sc.guidance.gamma = GAMMA
    sc.topology = uavform.Topology.from_edges(n, [])
    sc.formation.offsets = np.column_stack([np.arange(n) * 3.0, np.zeros(n), np.zeros(n)])
    sc.uavs = sc.uavs[:1] * n
    sc.uavs = [u.__class__(**vars(u)) for u in sc.uavs]
    for i, u in enumerate(sc.uavs):
        u.position = np.asarray(sc.formation.offsets)[i].copy()
        u.airspeed, u.flight_path_angle, u.course = 0.01, 0.0, 0.0
    sc.guidance.leader = uavform.scenario.guidance.Leader(np.zeros(3), np.zeros(3), np.full(n, B))
    sc.noise.position_std = sigma
    return sc


def measured_error(sc: Scenario, spec: _core.ScenarioSpec, seed: int) -> np.ndarray:
    """The position error e (steps, n, 3) each UAV measured at t_0 … t_{N−2}."""
    out = _core.simulate(spec, seed)
    assert not out["diverged"]
    p = np.asarray(out["position"]).reshape(-1, sc.n, 3)
    s = np.asarray(sc.formation.offsets)
    v = np.array([[0.01, 0.0, 0.0]] * sc.n)
    e = np.empty((p.shape[0] - 1, sc.n, 3))
    for k in range(p.shape[0] - 1):
        a = 2.0 * (p[k + 1] - p[k] - DT * v) / DT**2
        e[k] = -a / B - (p[k] - s) - GAMMA * v
        v = v + DT * a
    return e


# -------------------------------------------------------------- the realization itself
@pytest.mark.parametrize(
    ("tau", "c"), [(None, 0.0), (None, 0.6), (3.0, 0.0), (3.0, 0.3), (3.0, 0.8), (0.5, 1.0)]
)
def test_error_is_the_documented_mix_of_the_two_streams(tau: float | None, c: float) -> None:
    """e_i = √c e_common + √(1 − c) e_indep,i with e_indep,i from the first three normals
    per step of UAV i's stream and e_common from the formation's common stream, drawn once
    per step: the UAV-stream part is the same sequence whatever c (and whatever model)."""
    sc = probe(3, 4.0, sigma=0.7)
    seed, steps = 5, 200
    e = measured_error(sc, gps_error_spec(sc, tau, c), seed)
    common = _gauss_markov(_normals(_common_key(seed, 0), 3 * steps).reshape(-1, 3), 0.7, tau)
    for i in range(sc.n):
        xi = _normals(stream_key(seed, 0, i), 3 * steps).reshape(-1, 3)
        ref = math.sqrt(c) * common + math.sqrt(1.0 - c) * _gauss_markov(xi, 0.7, tau)
        np.testing.assert_allclose(e[:, i], ref[: e.shape[0]], rtol=0, atol=1e-8)


def test_velocity_noise_keeps_its_draws() -> None:
    """With velocity noise, UAV i's stream gives per step three normals for its own part of
    the position error, then three for the velocity noise: the probe then sees
    n_p + γ n_v, and n_v is the white σ_v ξ of normals 4–6 of each step, for every model."""
    sc = probe(2, 3.0, sigma=0.5)
    sc.noise.velocity_std = 0.2
    seed, steps = 8, 150
    common = _normals(_common_key(seed, 0), 3 * steps).reshape(-1, 3)
    for tau, c in ((None, 0.0), (4.0, 0.5)):
        e = measured_error(sc, gps_error_spec(sc, tau, c), seed)
        for i in range(sc.n):
            xi = _normals(stream_key(seed, 0, i), 6 * steps).reshape(-1, 6)
            pos = math.sqrt(c) * _gauss_markov(common, 0.5, tau)
            pos = pos + math.sqrt(1.0 - c) * _gauss_markov(xi[:, :3], 0.5, tau)
            ref = pos + GAMMA * 0.2 * xi[:, 3:]
            np.testing.assert_allclose(e[:, i], ref[: e.shape[0]], rtol=0, atol=1e-8)


def test_white_without_common_part_is_todays_run() -> None:
    """white with c = 0 is the paper's measurement, whatever correlation_time says."""
    sc = Scenario.paper()
    sc.duration = 20.0
    today = _core.simulate(build_spec(sc), 3)
    spec = build_spec(sc)
    spec.noise.correlation_time = 5.0
    spec.noise.common_fraction = 0.0
    other = _core.simulate(spec, 3)
    for key in ("position", "formation_error", "airspeed", "course", "cross_coupled_error"):
        np.testing.assert_array_equal(np.asarray(other[key]), np.asarray(today[key]))


# ------------------------------------------------------------------ the moments of e
def _ci(samples: np.ndarray, level: float) -> tuple[float, float]:
    z = stats.norm.ppf(0.5 + level / 2)
    half = z * samples.std(ddof=1) / math.sqrt(samples.size)
    return samples.mean() - half, samples.mean() + half


def test_gauss_markov_variance_and_autocorrelation() -> None:
    """σ² and σ² exp(−lag/τ), from 24 independent runs of 4 UAVs (288 independent series of
    5,000 steps = 100 τ, c = 0). Each series gives an unbiased estimate of E[e_k e_{k+L}]
    (the start is stationary, so there is no transient); the CI is the normal one over the
    independent series, family-wise 95% (Bonferroni over the five checks). The stationary
    start itself: the variance of e_0 over the series, by its χ² interval."""
    sigma, tau = 1.3, 1.0
    sc = probe(4, 100.0, sigma)
    spec = gps_error_spec(sc, tau, 0.0)
    series = np.concatenate(
        [measured_error(sc, spec, seed).reshape(-1, 12).T for seed in range(24)]
    )  # (288, steps)
    level = 1 - 0.05 / 5
    for lag in (0, 10, 25, 50):  # 0, 0.2 τ, 0.5 τ, τ
        est = (series[:, : series.shape[1] - lag] * series[:, lag:]).mean(axis=1)
        lo, hi = _ci(est, level)
        expected = sigma**2 * math.exp(-lag * DT / tau)
        assert lo <= expected <= hi, (lag, lo, expected, hi)
    e0 = series[:, 0]
    chi2 = (e0**2).sum() / sigma**2
    dof = e0.size
    assert stats.chi2.ppf((1 - level) / 2, dof) <= chi2 <= stats.chi2.ppf((1 + level) / 2, dof)


def test_two_uavs_errors_correlate_with_the_common_fraction() -> None:
    """Cov(e_i, e_j) = c σ² for i ≠ j, Var(e_i) = σ²: 120 independent runs, each giving one
    estimate of each (averaged over its pairs and axes; runs are independent, pairs within
    a run are not), normal CI over runs, family-wise 95% over the two checks."""
    sigma, tau, c = 1.0, 0.5, 0.6
    sc = probe(4, 40.0, sigma)
    spec = gps_error_spec(sc, tau, c)
    cov, var = [], []
    for seed in range(120):
        e = measured_error(sc, spec, seed)  # (steps, 4, 3)
        C = np.einsum("kia,kja->ij", e, e) / (3 * e.shape[0])
        var.append(np.diag(C).mean())
        cov.append(C[~np.eye(4, dtype=bool)].mean())
    for est, expected in ((np.array(cov), c * sigma**2), (np.array(var), sigma**2)):
        lo, hi = _ci(est, 1 - 0.05 / 2)
        assert lo <= expected <= hi, (lo, expected, hi)


# -------------------------------------------------------- the formation and the errors
@pytest.mark.parametrize(
    ("plant", "mode", "tau"),
    [
        ("linear", "off", 60.0),
        ("linear", "estimator", 60.0),
        ("linear", "acceleration", None),
        ("point_mass", "estimator", 5.0),
        ("nonlinear", "estimator", 60.0),
    ],
)
def test_common_error_only_is_invisible_to_the_formation(
    plant: str, mode: str, tau: float | None
) -> None:
    """c = 1: every UAV measures the same error and the guidance uses only differences, so
    the formation error is the noise-free run's (to rounding)."""
    sc = Scenario.paper()
    sc.plant = plant
    sc.sync.mode = mode
    sc.duration = 60.0 if plant == "nonlinear" else 200.0
    sc.noise.position_std = 0.0
    quiet = _core.simulate(build_spec(sc), 1)
    sc.noise.position_std = 2.0
    spec = gps_error_spec(sc, tau, 1.0)
    noisy = _core.simulate(spec, 1)
    assert not noisy["diverged"]
    np.testing.assert_allclose(
        np.asarray(noisy["formation_error"]),
        np.asarray(quiet["formation_error"]),
        rtol=0.0,
        atol=1e-9,
    )
    # ... and the error is there: with c = 0.5 the formation error moves.
    spec.noise.common_fraction = 0.5
    half = _core.simulate(spec, 1)
    assert (
        np.abs(np.asarray(half["formation_error"]) - np.asarray(quiet["formation_error"])).max()
        > 1e-3
    )


@pytest.mark.parametrize("correlation", [None, "independent", "frozen"])
def test_same_seed_same_run_whatever_the_workers(correlation: str | None) -> None:
    """The Gauss–Markov error alone, and with turbulence drawn per UAV or frozen in the air
    mass (its own streams): one worker or two, the same runs bit for bit."""
    sc = Scenario.paper()
    sc.duration = 30.0
    if correlation is not None:
        sc.turbulence.model = "dryden"
        sc.turbulence.intensity = "moderate"
        sc.turbulence.correlation = correlation
    spec = gps_error_spec(sc, 60.0, 0.5)
    a = _core.run_batch([spec], 9, 0, 6, workers=1)
    b = _core.run_batch([spec], 9, 0, 6, workers=2)
    for key in ("rms_slot_error", "steady_state_error", "final_formation_error", "status"):
        np.testing.assert_array_equal(np.asarray(a[key]), np.asarray(b[key]))
    # ... and the run is not white noise's
    white = _core.run_batch([build_spec(sc)], 9, 0, 6, workers=1)
    assert not np.array_equal(np.asarray(a["rms_slot_error"]), np.asarray(white["rms_slot_error"]))


@pytest.mark.parametrize("plant", ["linear", "nonlinear", "point_mass"])
def test_every_plant_flies_gauss_markov_error_in_moving_air(plant: str) -> None:
    """The paper scenario with a Gauss–Markov GPS error (τ = 60 s) of each common fraction, in
    a crosswind with moderate turbulence frozen in the air mass: no run diverges, and the
    formation holds within the few metres the error's independent part explains
    (docs/conditions.md: 3.6 m at c = 0 in still air, falling about as √(1 − c)) on top of
    what the turbulence alone costs (the same run at c = 1, whose error every receiver shares
    and the guidance, using differences, does not see)."""
    sc = Scenario.paper()
    sc.plant = plant
    sc.wind.steady = np.array([-8.0, 6.0, 0.0])
    sc.turbulence.model = "dryden"
    sc.turbulence.intensity = "moderate"
    turbulence_alone = float(
        np.asarray(_core.simulate(gps_error_spec(sc, 60.0, 1.0), 21)["steady_state_error"])
    )
    for c in (0.0, 0.5, 0.9):
        spec = gps_error_spec(sc, 60.0, c)
        out = _core.simulate(spec, 21)
        assert not out["diverged"], (c, out["reason"])
        fe = np.asarray(out["formation_error"])
        assert np.isfinite(fe).all()
        bound = 8.0 * math.sqrt(1.0 - c) + turbulence_alone + 0.5
        assert np.asarray(out["steady_state_error"]) < bound, c
