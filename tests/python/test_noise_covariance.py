"""uavform.noise_covariance (docs/synchronization.md): the steady-state slot-error covariance
from the discrete Lyapunov equation, checked against an independent covariance recursion, against
Monte Carlo studies of the simulator, and for its invariances and bad input."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
import uavform
from scipy import stats
from steady_state import CHI, in_formation, mean_interval, sampled_loop
from uavform import NotStableError, Scenario, _core
from uavform.spec import build_spec


# ----------------------------------------------------------------- independent reference
def covariance_by_recursion(sc: Scenario, steps: int) -> np.ndarray:
    """P_{k+1} = Φ P_k Φᵀ + Γ W Γᵀ from P_0 = 0 on the whole state, rigid motion included
    (it random-walks; the slot-error map removes it), then the slot-error blocks. Point
    mass, sync off: written here from the model (ZOH double integrators, Eq. (2) with the
    measured positions and velocities), not from the library's matrices."""
    n, dt, g = sc.n, sc.dt, sc.guidance.gamma
    L = np.asarray(sc.topology.laplacian)
    I3 = np.eye(3)
    F = np.block([[I3, dt * I3], [np.zeros((3, 3)), I3]])
    Ba = np.vstack([0.5 * dt * dt * I3, dt * I3])
    K = np.hstack([I3, g * I3])  # a_i = −Σ a_ij K (x_i − x_j) per UAV state [ρ, v]
    Phi = np.kron(np.eye(n), F) - np.kron(L, Ba @ K)
    Gam = -np.kron(L, Ba @ K)  # noise [ñ_p, ñ_v] enters like the state in the differences
    sp, sv = sc.noise.position_std, sc.noise.velocity_std
    W = np.kron(np.eye(n), np.diag([sp**2] * 3 + [sv**2] * 3))
    Q = Gam @ W @ Gam.T
    P = np.zeros_like(Phi)
    for _ in range(steps):
        P = Phi @ P @ Phi.T + Q
    Cy = np.kron(np.eye(n) - np.full((n, n), 1.0 / n), np.hstack([I3, np.zeros((3, 3))]))
    Y = Cy @ P @ Cy.T
    return np.stack([Y[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(n)])


@pytest.mark.parametrize("velocity_std", [0.0, 0.05])
def test_point_mass_matches_the_covariance_recursion(velocity_std: float) -> None:
    sc = in_formation("point_mass", "off", 0.3)
    sc.noise.velocity_std = velocity_std
    P = uavform.noise_covariance(sc, course=CHI)
    ref = covariance_by_recursion(sc, 30_000)  # ρ(Φ̄)^(2·30000) ≈ e^−72
    assert P.shape == (5, 3, 3)
    np.testing.assert_allclose(P, ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())


def _quotient_reference(sc: Scenario, course: float) -> np.ndarray:
    """scipy's Stein solver on the library's sampled per-UAV matrices, the rigid motion
    removed by an SVD basis: checks the C++ reduction and doubling."""
    from scipy.linalg import null_space, solve_discrete_lyapunov

    spec = build_spec(sc)
    m = _core.linearize_uav(spec, course)
    d = _core.sample_uav(spec, course)
    n = sc.n
    L = np.asarray(sc.topology.laplacian)
    Phi, loc, cpl = sampled_loop(sc, d)
    Gam = np.kron(np.eye(n), loc) - np.kron(L, cpl)
    sp, sv = sc.noise.position_std, sc.noise.velocity_std
    W = np.kron(np.eye(n), np.diag([sp**2] * 3 + [sv**2] * 3))
    U = np.kron(np.ones((n, 1)), np.asarray(m.rigid_basis))
    Z = null_space(U.T)
    P = solve_discrete_lyapunov(Z.T @ Phi @ Z, Z.T @ Gam @ W @ Gam.T @ Z)
    Cy = np.kron(np.eye(n) - np.full((n, n), 1.0 / n), np.asarray(m.C_p)) @ Z
    Y = Cy @ P @ Cy.T
    return np.stack([Y[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(n)])


@pytest.mark.parametrize("plant", ["linear", "point_mass"])
@pytest.mark.parametrize("mode", ["off", "estimator"])
def test_matches_scipy_on_the_sampled_model(plant: str, mode: str) -> None:
    sc = in_formation(plant, mode, 1.0)
    sc.noise.velocity_std = 0.1
    P = uavform.noise_covariance(sc, course=CHI)
    ref = _quotient_reference(sc, CHI)
    np.testing.assert_allclose(P, ref, rtol=1e-8, atol=1e-10 * np.abs(ref).max())


# ------------------------------------------------------------------------- Monte Carlo
@pytest.mark.parametrize("plant", ["point_mass", "linear"])
@pytest.mark.parametrize("mode", ["off", "estimator"])
def test_monte_carlo_variance_within_its_confidence_interval(plant: str, mode: str) -> None:
    """The acceptance check of the analytic covariance: ≥ 500 runs, small noise (σ = 0.1 m,
    linear regime). Each run's mean-square slot error over the steady-state window (the last
    quarter, 75–100 s: the covariance has converged to e^−7 of its final value by 75 s)
    estimates trace P_i; the runs are independent, so the normal CI over runs is valid.
    Checked: the formation mean at 95% and each UAV at 95% family-wise (Bonferroni over the
    five UAVs)."""
    sc = in_formation(plant, mode, 0.1)
    P = uavform.noise_covariance(sc, course=CHI)
    expected = np.trace(P, axis1=1, axis2=2)
    mc = uavform.monte_carlo(sc, runs=500, seed=2026, progress=False)
    runs = mc.runs
    assert (runs["status"] == "ok").all()
    ms = np.column_stack([runs[f"rms_slot_error_{i}"].to_numpy() ** 2 for i in range(sc.n)])
    R = ms.shape[0]
    assert R == 500

    lo, hi = mean_interval(ms.mean(axis=1), 0.95)
    assert lo <= expected.mean() <= hi, (lo, expected.mean(), hi)
    for i in range(sc.n):
        lo, hi = mean_interval(ms[:, i], 1 - 0.05 / sc.n)
        assert lo <= expected[i] <= hi, (i, lo, expected[i], hi)


def test_monte_carlo_axis_covariance_of_the_final_sample() -> None:
    """The whole 3 × 3 blocks, not only their traces: the slot-error vectors at t = 100 s
    of 600 independent runs (linear plant, estimator sync) against P, each of the 30
    distinct entries within its 95% family-wise CI (Bonferroni; the CI of a sample
    covariance entry from the variance of the products)."""
    sc = in_formation("linear", "estimator", 0.1)
    P = uavform.noise_covariance(sc, course=CHI)
    samples = []
    for seed in range(600):
        r = uavform.simulate(sc, seed=seed)
        rel = r.position[-1] - np.asarray(sc.formation.offsets)
        samples.append(rel - rel.mean(axis=0))
    y = np.asarray(samples)  # (runs, n, 3), mean zero by symmetry of the noise
    z = stats.norm.ppf(1 - 0.05 / 2 / 30)
    for i in range(sc.n):
        for a in range(3):
            for b in range(a, 3):
                prod = y[:, i, a] * y[:, i, b]
                half = z * prod.std(ddof=1) / math.sqrt(prod.size)
                assert abs(prod.mean() - P[i, a, b]) <= half, (i, a, b, prod.mean(), P[i, a, b])


# -------------------------------------------------------------------------- properties
def test_scales_with_the_noise_variance_and_is_psd() -> None:
    sc = in_formation("linear", "off", 1.0)
    P1 = uavform.noise_covariance(sc, course=CHI)
    sc.noise.position_std = 2.0
    P2 = uavform.noise_covariance(sc, course=CHI)
    np.testing.assert_allclose(P2, 4.0 * P1, rtol=1e-10)
    J = uavform.noise_covariance(sc, course=CHI, joint=True)
    assert J.shape == (15, 15)
    np.testing.assert_array_equal(J, J.T)
    w = np.linalg.eigvalsh(J)
    assert w.min() > -1e-12 * w.max()
    # The slot errors sum to zero over the UAVs: the joint covariance has 1 ⊗ I3 in its
    # kernel (three zero eigenvalues).
    ones = np.kron(np.ones((5, 1)), np.eye(3))
    assert np.abs(J @ ones).max() < 1e-12 * np.abs(J).max()
    np.testing.assert_allclose(J[:3, :3], P2[0])


def test_zero_noise_gives_zero() -> None:
    sc = in_formation("point_mass", "estimator", 0.0)
    P = uavform.noise_covariance(sc, course=CHI)
    assert P.shape == (5, 3, 3)
    assert not P.any()


def test_turns_with_the_course() -> None:
    """Horizontal covariance in ground axes is the course-frame one rotated."""
    sc = in_formation("linear", "estimator", 1.0)
    P0 = uavform.noise_covariance(sc, course=0.0)
    Pc = uavform.noise_covariance(sc, course=CHI)
    c, s = math.cos(CHI), math.sin(CHI)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(Pc, R @ P0 @ R.T, rtol=1e-8, atol=1e-12)


def test_default_course_is_the_predicted_consensus() -> None:
    sc = Scenario.paper()
    V, gamma, chi = uavform.consensus_state(sc)
    # Roots U1, U2, U3 weighted 1/2, 1/3, 1/6 (left null vector of the paper's Laplacian).
    courses = np.radians([48.8, 57.4, 68.5])
    assert chi == pytest.approx(courses @ [0.5, 1 / 3, 1 / 6], abs=1e-12)
    assert V == pytest.approx(38.0 * 0.5 + 39.0 / 3 + 40.8 / 6, abs=1e-12)
    np.testing.assert_array_equal(
        uavform.noise_covariance(sc), uavform.noise_covariance(sc, course=chi)
    )


def test_estimator_lowers_the_paper_slot_variance() -> None:
    """The analytic form of the paper's claim (docs/paper_reproduction.md)."""
    sc = Scenario.paper()
    off = np.trace(uavform.noise_covariance(sc), axis1=1, axis2=2)
    sc.sync.mode = "estimator"
    est = np.trace(uavform.noise_covariance(sc), axis1=1, axis2=2)
    assert (est < off).all()


# ------------------------------------------------------------------------------ errors
def test_unsupported_scenarios_name_the_field() -> None:
    sc = in_formation("nonlinear", "off", 0.1)
    with pytest.raises(ValueError, match="plant"):
        uavform.noise_covariance(sc)
    sc = in_formation("linear", "acceleration", 0.1)
    with pytest.raises(ValueError, match="sync.mode"):
        uavform.noise_covariance(sc)
    sc = in_formation("linear", "off", 0.1)
    with pytest.raises(ValueError, match="course"):
        uavform.noise_covariance(sc, course=float("nan"))
    with pytest.raises(TypeError, match="scenario"):
        uavform.noise_covariance("paper")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="joint"):
        uavform.noise_covariance(sc, joint=1)  # type: ignore[arg-type]


def test_unstable_loop_has_no_steady_state() -> None:
    sc = in_formation("linear", "off", 0.1)
    sc.guidance.gamma = -6.0  # the paper's printed sign (E1)
    with pytest.raises(NotStableError, match="no steady-state covariance"):
        uavform.noise_covariance(sc, course=CHI)
    assert issubclass(NotStableError, ValueError)


def test_no_spanning_tree_has_no_steady_state() -> None:
    sc = in_formation("point_mass", "off", 0.1)
    sc.topology = uavform.Topology.from_edges(5, [(0, 1), (1, 0), (2, 3), (3, 4)], weight=0.02)
    with pytest.raises(NotStableError, match="spanning tree"):
        uavform.noise_covariance(sc, course=CHI)
    with pytest.raises(ValueError, match="spanning tree"):
        uavform.consensus_state(sc)


# ------------------------------------------------------------------ decomposed method
def _undirected(n: int, plant: str, mode: str) -> Scenario:
    """n UAVs on a ring with chords, symmetric random weights, in formation along 55.3°."""
    rng = np.random.default_rng(n)
    a = np.zeros((n, n))
    for i in range(n):
        for k in (1, 2):
            w = rng.uniform(0.01, 0.03)
            a[i, (i + k) % n] = a[(i + k) % n, i] = w
    sc = Scenario.paper()
    sc.topology = uavform.Topology.from_adjacency(a)
    base = sc.uavs[0]
    sc.uavs = [type(base)(**vars(base)) for _ in range(n)]
    offsets = np.column_stack([np.zeros(n), 6.0 * np.arange(n), np.zeros(n)])
    sc.formation.offsets = offsets
    for i, u in enumerate(sc.uavs):
        u.position = np.array([0.0, 0.0, 500.0]) + offsets[i]
        u.airspeed, u.flight_path_angle, u.course = sc.trim_airspeed, 0.0, CHI
    sc.plant, sc.sync.mode = plant, mode
    sc.noise.velocity_std = 0.05
    return sc


@pytest.mark.parametrize("plant", ["linear", "point_mass"])
@pytest.mark.parametrize("mode", ["off", "estimator"])
def test_decomposed_equals_dense_for_symmetric_weights(plant: str, mode: str) -> None:
    sc = _undirected(9, plant, mode)
    dense = uavform.noise_covariance(sc, course=CHI, joint=True, method="dense")
    dec = uavform.noise_covariance(sc, course=CHI, joint=True, method="decomposed")
    np.testing.assert_allclose(dec, dense, rtol=1e-7, atol=1e-9 * np.abs(dense).max())
    auto = uavform.noise_covariance(sc, course=CHI, joint=True)
    np.testing.assert_array_equal(auto, dec)  # auto picks the decomposition


def test_decomposed_scales_to_many_uavs() -> None:
    """500 UAVs (11,000 states with the linear plant): the per-UAV variances are positive,
    and the ring's UAVs, statistically alike, have similar variances."""
    sc = _undirected(500, "linear", "off")
    P = uavform.noise_covariance(sc, course=CHI)
    tr = np.trace(P, axis1=1, axis2=2)
    assert P.shape == (500, 3, 3)
    assert (tr > 0).all()
    assert tr.max() < 3.0 * tr.min()


def test_decomposed_refuses_directed_graphs() -> None:
    sc = in_formation("point_mass", "off", 0.1)  # the paper's directed topology
    with pytest.raises(ValueError, match="symmetric"):
        uavform.noise_covariance(sc, course=CHI, method="decomposed")
    with pytest.raises(ValueError, match="method"):
        uavform.noise_covariance(sc, course=CHI, method="fast")
    # auto falls back to the dense method for a directed graph
    np.testing.assert_array_equal(
        uavform.noise_covariance(sc, course=CHI),
        uavform.noise_covariance(sc, course=CHI, method="dense"),
    )


# ------------------------------------------------------------------------------- CLI
def test_cli_covariance(capsys: pytest.CaptureFixture[str], tmp_path: Any) -> None:
    import json

    from uavform.cli import main

    assert main(["covariance", "paper", "--sync", "estimator"]) == 0
    out = capsys.readouterr().out
    P = uavform.noise_covariance(_paper_with("estimator"))
    rms = np.sqrt(np.trace(P, axis1=1, axis2=2))
    assert f"{rms[0]:9.4f}" in out and "U5" in out
    assert main(["covariance", "paper", "--json", "--noise", "2"]) == 0
    data = json.loads(capsys.readouterr().out)
    off = uavform.noise_covariance(Scenario.paper())
    np.testing.assert_allclose(np.asarray(data["covariance"]), 4.0 * off, rtol=1e-12)
    # No steady state: exit 1 with the reason; bad input: exit 2 naming the problem.
    bad = Scenario.paper()
    bad.guidance.gamma = -6.0
    path = tmp_path / "unstable.toml"
    bad.to_toml(path)
    assert main(["covariance", str(path)]) == 1
    assert "no steady-state covariance" in capsys.readouterr().err
    assert main(["covariance", "paper", "--noise", "-1"]) == 2
    assert "position_std" in capsys.readouterr().err


def _paper_with(mode: str) -> Scenario:
    sc = Scenario.paper()
    sc.sync.mode = mode
    return sc
