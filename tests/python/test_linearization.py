"""Trim, linearization and open-loop flight, checked against independent references."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import uavform
from uavform import _core
from uavform.linearization import AERO_STATE_NAMES, STATE_NAMES_LAT, STATE_NAMES_LON


def test_trim_38_matches_spec(trim38: uavform.TrimPoint) -> None:
    assert math.degrees(trim38.alpha) == pytest.approx(4.153, abs=1e-3)
    assert math.degrees(trim38.elevator) == pytest.approx(-10.71, abs=5e-3)
    assert trim38.throttle == pytest.approx(0.6075, abs=1e-4)
    assert trim38.theta == pytest.approx(trim38.alpha)
    assert trim38.aileron == 0.0 and trim38.rudder == 0.0
    assert isinstance(trim38.throttle, float)


@pytest.mark.parametrize("airspeed", [32.0, 38.0, 46.0])
@pytest.mark.parametrize("gamma_deg", [-5.0, -2.0, 0.0, 2.0, 5.0])
def test_trim_converges_over_band(paper, airspeed: float, gamma_deg: float) -> None:
    t = uavform.trim(paper, airspeed, 500.0, math.radians(gamma_deg))
    assert 0.0 <= t.throttle <= 1.0
    assert t.residual < 1e-10
    # Independent check: the model's own derivative vanishes at the returned state.
    dx = _core.derivative(paper.params, t.state(), t.controls())
    assert np.max(np.abs(dx[3:6])) / 9.80665 < 1e-10
    assert np.max(np.abs(dx[6:16])) < 1e-10
    assert -dx[2] == pytest.approx(airspeed * math.sin(math.radians(gamma_deg)), abs=1e-9)


@pytest.mark.parametrize(
    ("airspeed", "limit"), [(15.0, "stall"), (22.0, "elevator"), (120.0, "throttle")]
)
def test_trim_outside_envelope_names_limit(paper, airspeed: float, limit: str) -> None:
    with pytest.raises(uavform.TrimError, match=limit):
        uavform.trim(paper, airspeed, 500.0)


@pytest.mark.parametrize("bad", [0.0, -5.0, float("nan"), float("inf")])
def test_trim_bad_airspeed(paper, bad: float) -> None:
    with pytest.raises(ValueError, match="airspeed"):
        uavform.trim(paper, bad, 500.0)


def test_trim_bad_altitude_and_gamma(paper) -> None:
    with pytest.raises(ValueError, match="altitude"):
        uavform.trim(paper, 38.0, 50000.0)
    with pytest.raises(ValueError, match="flight_path_angle"):
        uavform.trim(paper, 38.0, 500.0, 2.0)
    with pytest.raises(TypeError, match="airframe"):
        uavform.trim("paper", 38.0, 500.0)  # type: ignore[arg-type]


def _numpy_jacobian(paper, trim: uavform.TrimPoint, h: float) -> tuple[np.ndarray, np.ndarray]:
    """An independent Jacobian: plain central differences in numpy at another step."""
    z0 = np.zeros(13)
    z0[[0, 1, 2, 4, 9, 10, 11, 12]] = [
        trim.airspeed, trim.alpha, trim.beta, trim.theta,
        trim.elevator, trim.aileron, trim.rudder, trim.throttle,
    ]  # fmt: skip
    u0 = trim.controls()
    p = paper.params

    def f(z: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.asarray(_core.aero_state_derivative(p, z, u, trim.altitude))

    A = np.zeros((13, 13))
    B = np.zeros((13, 4))
    for j in range(13):
        s = h * (trim.airspeed if j == 0 else 1.0)
        e = np.zeros(13)
        e[j] = s
        A[:, j] = (f(z0 + e, u0) - f(z0 - e, u0)) / (2 * s)
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        B[:, j] = (f(z0, u0 + e) - f(z0, u0 - e)) / (2 * h)
    return A, B


@pytest.mark.parametrize("airspeed", [32.0, 38.0, 46.0])
def test_linearization_agrees_with_independent_estimate(paper, airspeed: float) -> None:
    t = uavform.trim(paper, airspeed, 500.0)
    m = uavform.linearize(paper, t)
    A, B = _numpy_jacobian(paper, t, 3e-7)
    assert np.max(np.abs(m.A_full - A)) <= 1e-6 * np.max(np.abs(A))
    assert np.max(np.abs(m.B_full - B)) <= 1e-6 * np.max(np.abs(B))
    lon = [AERO_STATE_NAMES.index(n) for n in STATE_NAMES_LON]
    lat = [AERO_STATE_NAMES.index(n) for n in STATE_NAMES_LAT]
    np.testing.assert_allclose(m.A_lon, A[np.ix_(lon, lon)], rtol=0, atol=1e-6 * np.abs(A).max())
    np.testing.assert_allclose(m.A_lat, A[np.ix_(lat, lat)], rtol=0, atol=1e-6 * np.abs(A).max())
    # The other built-in method at a different step agrees as well.
    m2 = uavform.linearize(paper, t, method="central", step=1e-6)
    assert np.max(np.abs(m.A_full - m2.A_full)) <= 1e-6 * np.max(np.abs(m.A_full))
    assert m.max_cross_coupling < 1e-9


def test_linear_model_shapes_and_outputs(paper, trim38) -> None:
    m = uavform.linearize(paper, trim38)
    assert m.A_lon.shape == (6, 6) and m.B_lon.shape == (6, 2) and m.C_lon.shape == (2, 6)
    assert m.A_lat.shape == (7, 7) and m.B_lat.shape == (7, 2) and m.C_lat.shape == (1, 7)
    assert m.state_names_lon == ("V", "alpha", "theta", "q", "throttle", "elevator")
    assert m.state_names_lat == ("beta", "phi", "psi", "p", "r", "aileron", "rudder")
    np.testing.assert_array_equal(m.C_lon, [[1, 0, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0]])
    np.testing.assert_array_equal(m.C_lat, [[0, 0, 1, 0, 0, 0, 0]])
    assert m.A_bar.shape == (13, 13)
    names = {md.name for md in m.modes("lon")} | {md.name for md in m.modes("lat")}
    assert {"short period", "phugoid", "dutch roll", "roll", "spiral"} <= names


def _discrete(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A * dt
    M[:n, n:] = B * dt
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n:]


def _simulate_linear(A, B, u: np.ndarray, dt: float) -> np.ndarray:
    Ad, Bd = _discrete(A, B, dt)
    x = np.zeros(A.shape[0])
    out = [x]
    for uk in u:
        x = Ad @ x + Bd @ uk
        out.append(x)
    return np.array(out)


def _doublet(t: float, amp: float) -> float:
    return amp if t < 0.5 else (-amp if t < 1.0 else 0.0)


def test_elevator_doublet_nonlinear_matches_linear(paper, trim38) -> None:
    dt, duration = 0.01, 5.0
    amp = math.radians(1.0)
    res = uavform.fly_open_loop(
        paper, trim38, duration, dt, lambda t: [_doublet(t, amp), 0.0, 0.0, 0.0]
    )
    assert res.status == "ok"
    m = uavform.linearize(paper, trim38)
    steps = len(res.time) - 1
    u = np.array([[0.0, _doublet(k * dt, amp)] for k in range(steps)])  # [throttle, elevator]
    lin = _simulate_linear(m.A_lon, m.B_lon, u, dt)
    nonlin = {
        "V": res.airspeed - trim38.airspeed,
        "alpha": res.alpha - trim38.alpha,
        "theta": res.pitch - trim38.theta,
        "q": res.q,
    }
    for k, name in enumerate(("V", "alpha", "theta", "q")):
        peak = np.max(np.abs(lin[:, k]))
        assert peak > 0
        assert np.max(np.abs(nonlin[name] - lin[:, k])) <= 0.05 * peak, name


def test_aileron_doublet_nonlinear_matches_linear(paper, trim38) -> None:
    dt, duration = 0.01, 5.0
    amp = math.radians(1.0)
    res = uavform.fly_open_loop(
        paper, trim38, duration, dt, lambda t: [0.0, _doublet(t, amp), 0.0, 0.0]
    )
    m = uavform.linearize(paper, trim38)
    steps = len(res.time) - 1
    u = np.array([[_doublet(k * dt, amp), 0.0] for k in range(steps)])  # [aileron, rudder]
    lin = _simulate_linear(m.A_lat, m.B_lat, u, dt)
    nonlin = {"beta": res.beta, "phi": res.roll, "psi": res.heading, "p": res.p, "r": res.r}
    for k, name in enumerate(("beta", "phi", "psi", "p", "r")):
        peak = np.max(np.abs(lin[:, k]))
        assert peak > 0
        assert np.max(np.abs(nonlin[name] - lin[:, k])) <= 0.05 * peak, name


def test_open_loop_trim_stays_put_and_flies_straight(paper) -> None:
    t = uavform.trim(paper, 40.0, 800.0)
    res = uavform.fly_open_loop(paper, t, 10.0, 0.02, heading=math.radians(30))
    assert res.status == "ok"
    assert np.max(np.abs(res.airspeed - 40.0)) < 1e-9
    assert np.max(np.abs(res.altitude - 800.0)) < 1e-8
    assert np.max(np.abs(res.course - math.radians(30))) < 1e-12
    ground = np.hypot(res.north[-1], res.east[-1])
    assert ground == pytest.approx(400.0, rel=1e-10)
    # A climbing trim holds its flight path while the density barely changes.
    c = uavform.trim(paper, 40.0, 800.0, math.radians(2.0))
    res = uavform.fly_open_loop(paper, c, 2.0, 0.02)
    assert np.max(np.abs(res.flight_path_angle - math.radians(2))) < 1e-4
    assert res.altitude[-1] == pytest.approx(800.0 + 80.0 * math.sin(math.radians(2)), abs=1e-2)


def test_open_loop_array_deflections_and_errors(paper, trim38) -> None:
    offsets = np.zeros((100, 4))
    offsets[:, 3] = 0.1
    res = uavform.fly_open_loop(paper, trim38, 1.0, 0.01, offsets)
    assert res.states.shape == (101, 16)
    assert res.throttle[-1] > trim38.throttle
    with pytest.raises(ValueError, match="deflections"):
        uavform.fly_open_loop(paper, trim38, 1.0, 0.01, np.zeros((99, 4)))
    with pytest.raises(ValueError, match="deflections"):
        uavform.fly_open_loop(paper, trim38, 1.0, 0.01, lambda t: [0.0, 0.0])
    with pytest.raises(ValueError, match="dt"):
        uavform.fly_open_loop(paper, trim38, 1.0, 0.0)
    with pytest.raises(ValueError, match="duration"):
        uavform.fly_open_loop(paper, trim38, -1.0, 0.01)
    with pytest.raises(ValueError, match="deflections"):
        bad = np.zeros((100, 4))
        bad[3, 0] = np.nan
        uavform.fly_open_loop(paper, trim38, 1.0, 0.01, bad)


def test_open_loop_divergence_is_a_status(paper, trim38) -> None:
    # A statically unstable airframe pitches up into the Euler-angle singularity: the run
    # stops there with a status and a reason, never with NaN rows.
    res = uavform.fly_open_loop(
        paper.replace(C_m_alpha=2.0), trim38, 60.0, 0.01, lambda t: [-0.2, 0.0, 0.0, 0.0]
    )
    assert res.status == "diverged", res.reason
    assert "pitch" in res.reason
    assert res.diverged_at is not None and res.diverged_at < 60.0
    assert np.all(np.isfinite(res.states))
    assert len(res.time) == res.states.shape[0]
