"""Pole placement fixes the inner loop's eigenvalues, not its eigenvectors, and the formation
sees both (docs/eigenstructure.md): uavform's placement against scipy's
``place_poles(method="YT")`` on the same augmented pairs (Eq. 17) and the same poles."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import scipy.linalg
from scipy.optimize import linear_sum_assignment
from scipy.signal import place_poles
from uavform import Scenario, analyze_stability
from uavform.scenario import ServoSpec
from uavform.servo import DEFAULT_POLES_LAT, DEFAULT_POLES_LON, augmented_pairs
from uavform.spec import inner_loop
from uavform.stability import closed_loop_model

POLES = {"lon": DEFAULT_POLES_LON, "lat": DEFAULT_POLES_LAT}
LON_STATES = ("dV", "dalpha", "dtheta", "q", "dthrottle", "delevator", "z_V", "z_theta",
              "dV_ref", "dgamma_ref", "drho_x", "drho_z")  # fmt: skip


@pytest.fixture(scope="module")
def paper() -> Scenario:
    return Scenario.paper()


@pytest.fixture(scope="module")
def pairs(paper: Scenario) -> dict[str, tuple[Any, Any]]:
    a_lon, b_lon, a_lat, b_lat = augmented_pairs(inner_loop(paper).linear_model)
    return {"lon": (a_lon, b_lon), "lat": (a_lat, b_lat)}


@pytest.fixture(scope="module")
def gains(paper: Scenario, pairs: dict[str, tuple[Any, Any]]) -> dict[str, dict[str, Any]]:
    g = inner_loop(paper).gains
    yt = {
        ch: place_poles(a, b, POLES[ch], method="YT", rtol=1e-8, maxiter=100).gain_matrix
        for ch, (a, b) in pairs.items()
    }
    return {"uavform": {"lon": g.K_lon, "lat": g.K_lat}, "yt": yt}


def flown(sc: Scenario, k: dict[str, Any], scale: float = 1.0) -> Scenario:
    s = sc.copy()
    s.servo = ServoSpec(K_lon=k["lon"], K_lat=k["lat"])
    if scale != 1.0:
        s.topology = sc.topology.scaled(scale)
    return s


def relative_pole_error(achieved: Any, requested: Any) -> float:
    achieved, requested = np.asarray(achieved), np.asarray(requested)
    r, c = linear_sum_assignment(np.abs(requested[:, None] - achieved[None, :]))
    return float(np.max(np.abs(achieved[c] - requested[r]) / np.abs(requested[r])))


def unit_eig(a: Any) -> tuple[Any, Any]:
    s, v = np.linalg.eig(a)
    return s, v / np.linalg.norm(v, axis=0)


def lon_block(sc: Scenario) -> tuple[Any, Any]:
    """The longitudinal part (north and up axes) of the per-UAV loop, A and M(γ)."""
    m = closed_loop_model(sc)
    i = [m.state_names.index(n) for n in LON_STATES]
    j = [k for k in range(m.A.shape[0]) if k not in i]
    mm = m.M(sc.guidance.gamma)
    for x in (m.A, mm):  # at course 0 the channels do not couple
        assert not np.any(x[np.ix_(i, j)]) and not np.any(x[np.ix_(j, i)])
    return m.A[np.ix_(i, i)], mm[np.ix_(i, i)]


def sensitivities(a: Any, m: Any) -> dict[complex, complex]:
    """ds/dλ = −wᴴ M v / wᴴ v of the non-zero eigenvalues s of A under A − λ M."""
    s, wl, vr = scipy.linalg.eig(a, left=True, right=True)
    out = {}
    for k in range(s.size):
        if abs(s[k]) > 1e-6:
            w, v = wl[:, k], vr[:, k]
            out[complex(s[k])] = complex(-(w.conj() @ m @ v) / (w.conj() @ v))
    return out


def first_order_crossing(a: Any, m: Any) -> float:
    """λ̂ = min over the eigenvalues moving right of −Re s / Re ds/dλ."""
    return min(-s.real / d.real for s, d in sensitivities(a, m).items() if d.real > 0)


def largest_stable_scale(sc: Scenario, k: dict[str, Any]) -> float:
    lo, hi = 1.0, 10.0
    assert (
        analyze_stability(flown(sc, k, lo)).stable
        and not analyze_stability(flown(sc, k, hi)).stable
    )
    while hi - lo > 1e-4:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if analyze_stability(flown(sc, k, mid)).stable else (lo, mid)
    return lo


def test_augmented_pairs_are_eq17_and_uavform_places_the_requested_poles(
    paper: Scenario, pairs: dict[str, tuple[Any, Any]], gains: dict[str, dict[str, Any]]
) -> None:
    lin = inner_loop(paper).linear_model
    for ch, (a, b) in pairs.items():
        a0, b0, c0 = (getattr(lin, f"{x}_{ch}") for x in "ABC")
        n, p = a0.shape[0], c0.shape[0]
        np.testing.assert_array_equal(a, np.block([[a0, np.zeros((n, p))], [c0, np.zeros((p, p))]]))
        np.testing.assert_array_equal(b, np.vstack([b0, np.zeros((p, b0.shape[1]))]))
        k = gains["uavform"][ch]
        assert relative_pole_error(np.linalg.eigvals(a - b @ k), POLES[ch]) < 1e-8


def test_scipy_knv0_refuses_the_complex_poles(pairs: dict[str, tuple[Any, Any]]) -> None:
    for ch, (a, b) in pairs.items():
        with pytest.raises(ValueError, match="Complex poles"):
            place_poles(a, b, POLES[ch], method="KNV0")


def test_same_inner_loop_eigenvalues(
    paper: Scenario, pairs: dict[str, tuple[Any, Any]], gains: dict[str, dict[str, Any]]
) -> None:
    for k in gains.values():
        g = inner_loop(flown(paper, k)).gains  # the gains as the scenario flies them
        assert g.method == "given"
        assert relative_pole_error(g.poles_lon, POLES["lon"]) < 1e-6
        assert relative_pole_error(g.poles_lat, POLES["lat"]) < 1e-6
        for ch, (a, b) in pairs.items():
            assert relative_pole_error(np.linalg.eigvals(a - b @ k[ch]), POLES[ch]) < 1e-6


def test_different_longitudinal_eigenvectors(
    pairs: dict[str, tuple[Any, Any]], gains: dict[str, dict[str, Any]]
) -> None:
    a, b = pairs["lon"]
    s_u, v_u = unit_eig(a - b @ gains["uavform"]["lon"])
    s_y, v_y = unit_eig(a - b @ gains["yt"]["lon"])
    r, c = linear_sum_assignment(np.abs(s_u[:, None] - s_y[None, :]))
    angles = np.degrees(np.arccos(np.clip(np.abs(np.sum(v_u[:, r].conj() * v_y[:, c], 0)), 0, 1)))
    assert np.max(angles) > 45.0  # measured 76° (the −4 pole's eigenvector)
    assert np.max(np.abs(gains["uavform"]["lon"] - gains["yt"]["lon"])) > 1.0  # measured 10.7
    cond_u, cond_y = np.linalg.cond(v_u), np.linalg.cond(v_y)
    assert abs(cond_u - cond_y) / cond_u > 5e-3  # measured 66.77 against 65.86
    # By the placement's own measure scipy's local optimum is the better one (|det X|
    # 9.37e-4 against 8.95e-4), and it is the one the formation tolerates less.
    assert abs(np.linalg.det(v_y)) > abs(np.linalg.det(v_u))


def test_same_lateral_eigenvectors(
    pairs: dict[str, tuple[Any, Any]], gains: dict[str, dict[str, Any]]
) -> None:
    """Both iterations reach the same lateral design, which is why the paper's margin, set by
    a lateral mode, is the same for both."""
    a, b = pairs["lat"]
    s_u, v_u = unit_eig(a - b @ gains["uavform"]["lat"])
    s_y, v_y = unit_eig(a - b @ gains["yt"]["lat"])
    r, c = linear_sum_assignment(np.abs(s_u[:, None] - s_y[None, :]))
    cos = np.abs(np.sum(v_u[:, r].conj() * v_y[:, c], 0))
    assert np.min(cos) > np.cos(np.radians(0.5))  # measured ≤ 0.03°


def test_equal_margins_at_the_paper_coupling(
    paper: Scenario, gains: dict[str, dict[str, Any]]
) -> None:
    for sampled in (False, True):
        m_u = analyze_stability(flown(paper, gains["uavform"]), sampled=sampled)
        m_y = analyze_stability(flown(paper, gains["yt"]), sampled=sampled)
        assert m_u.stable and m_y.stable
        # measured 3.3e-7 (continuous) and 3.2e-7 (sampled) on −0.0465 1/s
        assert abs(m_u.max_real_part - m_y.max_real_part) < 1e-6
    # ... but only the lateral modes agree: the longitudinal blocks' margins differ.
    lon = {}
    for name, k in gains.items():
        a, m = lon_block(flown(paper, k))
        lon[name] = max(np.max(np.linalg.eigvals(a - lam * m).real) for lam in (0.02, 0.04, 0.06))
    assert abs(lon["uavform"] - lon["yt"]) > 1e-4  # measured −0.05854 against −0.05890


def test_first_order_sensitivity(paper: Scenario, gains: dict[str, dict[str, Any]]) -> None:
    """ds/dλ from the eigenvectors against a finite difference of spec(A − λ M), and against
    the residue of the inner loop's transfer T(s) = s H C_v (sI − A)⁻¹ B_a G at the pole:
    ds/dλ = −(1 + γ p) / p² · tr Res_p T (docs/eigenstructure.md)."""
    h, eps, gamma = 1e-7, 1e-7, paper.guidance.gamma
    for k in gains.values():
        sc = flown(paper, k)
        a, m = lon_block(sc)
        sens = sensitivities(a, m)
        moved = np.linalg.eigvals(a - h * m)
        loop = closed_loop_model(sc)
        n = loop.A.shape[0]
        for p in (-1.5 + 1j, -4.0 + 0j, -6.0 + 4j):
            s0 = min(sens, key=lambda s: abs(s - p))
            ds = sens[s0]
            fd = (moved[np.argmin(np.abs(moved - s0))] - s0) / h
            assert abs(fd - ds) < 1e-4 * abs(ds)
            z = s0 + eps
            t = z * loop.H @ loop.C_v @ np.linalg.solve(z * np.eye(n) - loop.A, loop.B_a) @ loop.G
            residue = -(1 + gamma * s0) / s0**2 * np.trace(eps * t)
            assert abs(residue - ds) < 1e-4 * abs(ds)


def test_high_coupling_difference_has_the_first_order_sign(
    paper: Scenario, gains: dict[str, dict[str, Any]]
) -> None:
    """First order (the longitudinal channel, where the designs differ) says scipy's design
    reaches the imaginary axis at a smaller coupling; measured, it does, and at weights ×5
    and ×10 its margin is the larger."""
    predicted = {
        name: first_order_crossing(*lon_block(flown(paper, k))) for name, k in gains.items()
    }
    assert predicted["yt"] < predicted["uavform"]  # measured 0.251 against 0.294
    for scale, at_least in ((5.0, 0.05), (10.0, 0.05)):
        m_u = analyze_stability(flown(paper, gains["uavform"], scale)).max_real_part
        m_y = analyze_stability(flown(paper, gains["yt"], scale)).max_real_part
        # measured +0.100 against +0.186 (×5), +0.436 against +0.536 (×10)
        assert m_y - m_u > at_least
    s_u = largest_stable_scale(paper, gains["uavform"])
    s_y = largest_stable_scale(paper, gains["yt"])
    assert s_u - s_y > 0.3  # measured 3.98 against 3.31
