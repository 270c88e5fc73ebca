"""noise_covariance with a Gauss–Markov and common-mode position error (docs/sensors.md): the
shaping state appended to the loop, checked against a covariance recursion written here from
the model, against scipy's Stein solver on the library's sampled matrices, against closed-form
limits, and against Monte Carlo studies of the simulator started in the steady state."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from scipy.linalg import null_space, solve_discrete_lyapunov
from steady_state import CHI, gps_error_spec, in_formation, mean_interval, sampled_loop
from uavform import Scenario, _core


def covariance(spec: _core.ScenarioSpec, method: str = "auto") -> np.ndarray:
    m = getattr(_core.NoiseCovarianceMethod, method)
    r = _core.noise_covariance(spec, CHI, m, False)
    return np.asarray(r.uav).reshape(3, -1, 3).transpose(1, 0, 2)  # (n, 3, 3)


def _phi_drive(sigma: float, tau: float | None, dt: float) -> tuple[float, float]:
    if tau is None:
        return 0.0, sigma
    phi = math.exp(-dt / tau)
    return phi, sigma * math.sqrt(1.0 - phi * phi)


def _augmented_slot_covariance(
    Phi: np.ndarray, Gp: np.ndarray, Gv: np.ndarray, sc: Scenario, tau: float | None, c: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The augmented loop [x; e_1 … e_n; e_common] of docs/sensors.md: (A, Q, mixing)."""
    n = sc.n
    phi, drive = _phi_drive(sc.noise.position_std, tau, sc.dt)
    S = np.hstack(
        [math.sqrt(1 - c) * np.eye(3 * n), math.sqrt(c) * np.kron(np.ones((n, 1)), np.eye(3))]
    )
    N, q = Phi.shape[0], S.shape[1]
    A = np.block([[Phi, Gp @ S], [np.zeros((q, N)), phi * np.eye(q)]])
    Q = np.zeros((N + q, N + q))
    Q[:N, :N] = sc.noise.velocity_std**2 * Gv @ Gv.T
    Q[N:, N:] = drive**2 * np.eye(q)
    return A, Q, S


# ----------------------------------------------------------- independent recursion
def test_point_mass_matches_a_recursion_written_from_the_model() -> None:
    """Point mass, sync off: ZOH double integrators with Eq. (2) on the measured positions
    and velocities, and the position error e_i = √c e_common + √(1 − c) e_i,indep of
    Gauss–Markov processes, iterated P ← A P Aᵀ + Q from 0 on the whole state (rigid
    motion included; the slot-error map removes it)."""
    sc = in_formation("point_mass", "off", 0.3)
    sc.noise.velocity_std = 0.05
    tau, c = 2.0, 0.4
    n, dt, g = sc.n, sc.dt, sc.guidance.gamma
    L = np.asarray(sc.topology.laplacian)
    I3 = np.eye(3)
    F = np.block([[I3, dt * I3], [np.zeros((3, 3)), I3]])
    Ba = np.vstack([0.5 * dt * dt * I3, dt * I3])
    Phi = np.kron(np.eye(n), F) - np.kron(L, Ba @ np.hstack([I3, g * I3]))
    Gp = -np.kron(L, Ba)
    Gv = -np.kron(L, g * Ba)
    A, Q, _ = _augmented_slot_covariance(Phi, Gp, Gv, sc, tau, c)
    P = np.zeros_like(A)
    for _ in range(30_000):  # ρ(Φ̄)^(2·30000) ≈ e^−72, φ^(2·30000) = e^−600
        P = A @ P @ A.T + Q
    Cy = np.kron(np.eye(n) - np.full((n, n), 1.0 / n), np.hstack([I3, np.zeros((3, 3))]))
    Y = Cy @ P[: 6 * n, : 6 * n] @ Cy.T
    ref = np.stack([Y[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(n)])
    got = covariance(gps_error_spec(sc, tau, c))
    np.testing.assert_allclose(got, ref, rtol=1e-7, atol=1e-12 * np.abs(ref).max())


@pytest.mark.parametrize("plant", ["linear", "point_mass"])
@pytest.mark.parametrize("mode", ["off", "estimator"])
@pytest.mark.parametrize(("tau", "c"), [(30.0, 0.0), (5.0, 0.7), (None, 0.5)])
def test_matches_scipy_on_the_sampled_model(
    plant: str, mode: str, tau: float | None, c: float
) -> None:
    """scipy's Stein solver on the library's sampled per-UAV matrices with the shaping state
    appended here, the rigid motion removed by an SVD basis."""
    sc = in_formation(plant, mode, 1.0)
    sc.noise.velocity_std = 0.1
    spec = gps_error_spec(sc, tau, c)
    m = _core.linearize_uav(spec, CHI)
    d = _core.sample_uav(spec, CHI)
    n = sc.n
    L = np.asarray(sc.topology.laplacian)
    Phi, loc, cpl = sampled_loop(sc, d)
    Gp = np.kron(np.eye(n), loc[:, :3]) - np.kron(L, cpl[:, :3])
    Gv = np.kron(np.eye(n), loc[:, 3:]) - np.kron(L, cpl[:, 3:])
    Z = null_space(np.kron(np.ones((n, 1)), np.asarray(m.rigid_basis)).T)
    A, Q, _ = _augmented_slot_covariance(Z.T @ Phi @ Z, Z.T @ Gp, Z.T @ Gv, sc, tau, c)
    P = solve_discrete_lyapunov(A, Q)[: Z.shape[1], : Z.shape[1]]
    Cy = np.kron(np.eye(n) - np.full((n, n), 1.0 / n), np.asarray(m.C_p)) @ Z
    Y = Cy @ P @ Cy.T
    ref = np.stack([Y[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(n)])
    np.testing.assert_allclose(covariance(spec), ref, rtol=1e-7, atol=1e-10 * np.abs(ref).max())


# ------------------------------------------------------------------- closed-form limits
@pytest.mark.parametrize("mode", ["off", "estimator"])
@pytest.mark.parametrize("tau", [None, 20.0])
def test_common_part_is_invisible_in_the_slot_errors(mode: str, tau: float | None) -> None:
    """Without velocity noise, fraction c of σ² common equals σ²(1 − c) independent: the
    common part moves every UAV alike."""
    sc = in_formation("linear", mode, 1.0)
    P = covariance(gps_error_spec(sc, tau, 0.6))
    sc.noise.position_std = math.sqrt(0.4)
    ref = covariance(gps_error_spec(sc, tau, 0.0))
    np.testing.assert_allclose(P, ref, rtol=1e-8, atol=1e-14)
    assert np.trace(P, axis1=1, axis2=2).min() > 0


def test_fast_gauss_markov_is_white() -> None:
    """τ ≪ dt: φ = exp(−50) and the Gauss–Markov error is white noise of variance σ²."""
    sc = in_formation("linear", "estimator", 1.0)
    sc.noise.velocity_std = 0.1
    white = covariance(gps_error_spec(sc, None, 0.0))
    fast = covariance(gps_error_spec(sc, sc.dt / 50, 0.0))
    np.testing.assert_allclose(fast, white, rtol=1e-9, atol=1e-15)


def test_slow_error_passes_the_loop() -> None:
    """The loop averages white noise but follows a slow error: for τ ≫ the loop's time
    constants the slot-error variance tends to that of a constant error per UAV, σ² (1 − 1/n)
    per axis for sync off (the guidance settles on the measured positions, so each slot
    error is the UAV's error minus the formation mean), and grows with τ on the way."""
    sc = in_formation("point_mass", "off", 1.0)
    traces = [
        np.trace(covariance(gps_error_spec(sc, tau, 0.0)), axis1=1, axis2=2) for tau in (5, 50, 5e4)
    ]
    assert (traces[0] < traces[1]).all() and (traces[1] < traces[2]).all()
    np.testing.assert_allclose(traces[2], 3 * (1 - 1 / sc.n), rtol=2e-2)


def test_decomposed_agrees_with_dense() -> None:
    sc = in_formation("linear", "estimator", 1.0)
    sc.topology = uavform.Topology.ring(5, weight=0.02)
    sc.noise.velocity_std = 0.1
    spec = gps_error_spec(sc, 30.0, 0.5)
    np.testing.assert_allclose(
        covariance(spec, "decomposed"), covariance(spec, "dense"), rtol=1e-7, atol=1e-14
    )
    r = _core.noise_covariance(spec, CHI, _core.NoiseCovarianceMethod.dense, False)
    assert r.states == 5 * 28 - 6 + 18 and r.residual < 1e-10


# ------------------------------------------------------------------------- Monte Carlo
@pytest.mark.parametrize(("plant", "mode"), [("point_mass", "off"), ("linear", "estimator")])
def test_monte_carlo_variance_within_its_confidence_interval(plant: str, mode: str) -> None:
    """The acceptance check with a Gauss–Markov error (τ = 20 s) half common: 500 runs from
    the steady-state start, σ = 0.1 m. Each run's mean-square slot error over the last
    quarter (75–100 s) estimates trace P_i (the noise starts stationary and the loop's
    transient has decayed to e^−7 by 75 s); the runs are independent, so the normal CI over
    runs is valid: the formation mean at 95% and each UAV at 95% family-wise (Bonferroni)."""
    sc = in_formation(plant, mode, 0.1)
    spec = gps_error_spec(sc, 20.0, 0.5)
    expected = np.trace(covariance(spec), axis1=1, axis2=2)
    out = _core.run_batch([spec], 2026, 0, 500)
    assert (np.asarray(out["status"]) == 0).all()
    ms = np.asarray(out["rms_slot_error"])[0] ** 2  # (runs, n)

    lo, hi = mean_interval(ms.mean(axis=1), 0.95)
    assert lo <= expected.mean() <= hi, (lo, expected.mean(), hi)
    for i in range(sc.n):
        lo, hi = mean_interval(ms[:, i], 1 - 0.05 / sc.n)
        assert lo <= expected[i] <= hi, (i, lo, expected[i], hi)


def test_moving_air_it_cannot_carry_is_refused_naming_the_field() -> None:
    """The covariance propagates the measurement noise only: turbulence, and the wind
    estimate's low-pass of the velocity noise (integrated conversion in moving air), are
    refused with the field named. A steady wind is accepted: under the kinematic conversion
    it moves the formation without changing its errors (test_air_kinematics shows it on the
    simulator), so the covariance, which takes no wind, is the still air's."""
    still = uavform.Scenario.paper()
    windy = still.copy()
    windy.wind.steady = np.array([0.0, 10.0, 0.0])
    np.testing.assert_array_equal(uavform.noise_covariance(windy), uavform.noise_covariance(still))
    turbulent = still.copy()
    turbulent.turbulence.model, turbulent.turbulence.intensity = "dryden", "light"
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.noise_covariance(turbulent)
    assert exc.value.path == "turbulence.model"
    windy.guidance.conversion = "integrated"
    uavform.noise_covariance(windy)  # without velocity noise the estimate is the wind
    windy.noise.velocity_std = 0.5
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.noise_covariance(windy)
    assert exc.value.path == "guidance.conversion"
