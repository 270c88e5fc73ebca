"""The steady covariance under packet loss and with a virtual leader (docs/design.md, "The
covariance under loss"): the second-moment solve against the Stein equation without loss,
against a dense Lyapunov solve built here with the leader, against 500 Monte Carlo runs under
loss; and the expected formation error against its definition."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from scipy.linalg import solve_discrete_lyapunov
from steady_state import CHI, in_formation, mean_interval, sampled_loop
from uavform import NotStableError, Scenario, _core
from uavform.covariance import expected_formation_error
from uavform.loss import loss_covariance
from uavform.scenario import Leader
from uavform.spec import build_spec


def _drop(sc: Scenario, p: float) -> Scenario:
    out = sc.copy()
    out.comm.on_loss = "drop"
    out.comm.loss = p
    return out


@pytest.mark.parametrize(
    "plant,mode,model",
    [
        ("linear", "off", "white"),
        ("linear", "estimator", "white"),
        ("point_mass", "off", "gauss_markov"),
        ("linear", "estimator", "gauss_markov"),
    ],
)
def test_without_loss_the_second_moment_is_the_stein_solution(
    plant: str, mode: str, model: str
) -> None:
    sc = in_formation(plant, mode, 1.0)
    sc.noise.velocity_std = 0.1
    if model == "gauss_markov":
        sc.noise.model, sc.noise.correlation_time = "gauss_markov", 30.0
        sc.noise.common_fraction = 0.3
    stein = uavform.noise_covariance(sc, course=CHI, joint=True, method="dense")
    second = loss_covariance(_drop(sc, 0.0), CHI)
    assert np.allclose(second, stein, rtol=1e-7, atol=1e-9 * np.abs(stein).max())


def _led(plant: str, mode: str, weights: list[float]) -> Scenario:
    sc = in_formation(plant, mode, 1.0)
    v = sc.trim_airspeed
    sc.guidance.leader = Leader([0.0, 0.0, 500.0], [v * math.cos(CHI), v * math.sin(CHI), 0.0],
                                weights)  # fmt: skip
    return sc


@pytest.mark.parametrize("mode", ["off", "estimator"])
def test_leader_covariance_against_a_dense_lyapunov_solve(mode: str) -> None:
    """Φ = I ⊗ F − L ⊗ M − diag(b) ⊗ B_a(C_g + γ C_v), the leader's noise through the
    guidance (position and velocity without sync; velocity only with the estimator, whose
    guidance uses ξ), on the whole state: no rigid motion is left."""
    b = np.array([0.1, 0.0, 0.05, 0.0, 0.0])
    sc = _led("linear", mode, b.tolist())
    spec = build_spec(sc)
    d = _core.sample_uav(spec, CHI)
    m = _core.linearize_uav(spec, CHI)
    Phi, local, coupled = sampled_loop(sc, d)
    g = sc.guidance.gamma
    Ba = np.asarray(d.B_a)
    lead = np.zeros_like(coupled)
    lead[:, 3:] = g * Ba
    if mode == "off":
        lead[:, :3] = Ba
    n = sc.n
    Phi = Phi - np.kron(np.diag(b), Ba @ (np.asarray(m.C_g) + g * np.asarray(m.C_v)))
    L = np.asarray(sc.topology.laplacian)
    Gam = np.kron(np.eye(n), local) - np.kron(L, coupled) - np.kron(np.diag(b), lead)
    W = np.kron(np.eye(n), np.diag([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]))  # σ_p = 1, σ_v = 0
    X = solve_discrete_lyapunov(Phi, Gam @ W @ Gam.T)
    Cy = np.kron(np.eye(n) - 1.0 / n, np.asarray(m.C_p))
    expected = Cy @ X @ Cy.T
    got = uavform.noise_covariance(sc, course=CHI, joint=True)
    assert np.allclose(got, expected, rtol=1e-6, atol=1e-9 * np.abs(expected).max())
    # and the second-moment solve, an independent route, agrees
    assert np.allclose(loss_covariance(_drop(sc, 0.0), CHI), expected, rtol=1e-6,
                       atol=1e-9 * np.abs(expected).max())  # fmt: skip
    with pytest.raises(ValueError, match="leader"):
        uavform.noise_covariance(sc, course=CHI, method="decomposed")


def test_loss_covariance_against_500_monte_carlo_runs() -> None:
    """The paper formation (linear plant, σ = 1 m) with 40 % of the messages dropped: the
    mean over runs of each run's mean-square slot error (its last quarter, 150–200 s, the
    formation started in its slots) against the analytic trace."""
    sc = _drop(in_formation("linear", "off", 1.0, duration=200.0), 0.4)
    P = uavform.noise_covariance(sc, course=CHI)
    assert P.loss == pytest.approx(0.4)
    analytic = float(np.mean(P.slot_error**2))
    none = float(np.mean(uavform.noise_covariance(_drop(sc, 0.0), course=CHI).slot_error ** 2))
    assert analytic > 1.05 * none  # loss costs precision: the coupling filters less often
    mc = uavform.monte_carlo(sc, runs=500, seed=11, workers=2)
    cols = [f"rms_slot_error_{i}" for i in range(sc.n)]
    per_run = np.mean([np.asarray(mc.runs[c]) ** 2 for c in cols], axis=0)
    lo, hi = mean_interval(per_run, 0.95)
    assert lo <= analytic <= hi, (lo, analytic, hi, none)


def test_not_mean_square_stable_is_not_a_covariance() -> None:
    sc = in_formation("linear", "off", 1.0)
    sc.topology = sc.topology.scaled(5.0)  # unstable without loss (docs/design.md)
    with pytest.raises(NotStableError, match="mean-square"):
        uavform.noise_covariance(_drop(sc, 0.1), course=CHI)


def test_expected_formation_error_matches_its_definition() -> None:
    """Two UAVs: E² = |y_1 − y_2|² exactly; more: the sampled value against a direct
    sample mean of a known covariance, and the bounds max_i e_i ≤ E ≤ 2 max_i e_i in RMS."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6))
    J2 = A @ A.T
    D = np.hstack([np.eye(3), -np.eye(3)])
    assert expected_formation_error(J2)[0] == pytest.approx(math.sqrt(np.trace(D @ J2 @ D.T)))
    sc = in_formation("linear", "off", 1.0)
    P = uavform.noise_covariance(sc, course=CHI)
    J = P.joint_covariance
    y = rng.multivariate_normal(np.zeros(J.shape[0]), J, size=20000).reshape(-1, sc.n, 3)
    pair = np.linalg.norm(y[:, :, None, :] - y[:, None, :, :], axis=3).max(axis=(1, 2))
    direct = math.sqrt(float(np.mean(pair**2)))
    assert P.formation_error == pytest.approx(direct, rel=0.02)
    assert P.formation_error_stderr < 0.005 * P.formation_error
    slot = P.slot_error
    assert slot.max() < P.formation_error < 2 * math.sqrt(np.sum(slot**2))
