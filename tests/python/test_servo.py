"""Inner-loop design and step responses (docs/inner_loop.md, Eqs. 14–19)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import uavform
from uavform.servo import DEFAULT_POLES_LAT, DEFAULT_POLES_LON, augmented_pairs


@pytest.fixture(scope="module")
def lin(paper, trim38) -> uavform.LinearModel:
    return uavform.linearize(paper, trim38)


@pytest.fixture(scope="module")
def gains(lin) -> uavform.ServoGains:
    return uavform.design_servo(lin)


def _match(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance after greedy matching of two pole sets, relative to |b|."""
    a = list(a)
    worst = 0.0
    for p in b:
        k = int(np.argmin([abs(x - p) for x in a]))
        worst = max(worst, abs(a.pop(k) - p) / max(1.0, abs(p)))
    return worst


def test_default_poles_are_achieved(lin, gains) -> None:
    assert gains.K_lon.shape == (2, 8) and gains.K_lat.shape == (2, 8)
    A_lon, B_lon, A_lat, B_lat = augmented_pairs(lin)
    # Independent check of the returned gains with numpy's eigenvalues.
    assert _match(np.linalg.eigvals(A_lon - B_lon @ gains.K_lon), DEFAULT_POLES_LON) < 1e-8
    assert _match(np.linalg.eigvals(A_lat - B_lat @ gains.K_lat), DEFAULT_POLES_LAT) < 1e-8
    assert _match(gains.poles_lon, DEFAULT_POLES_LON) < 1e-8
    assert gains.method == "place"
    # The augmented pair is Eq. (17): [[A, 0], [C, 0]], [[B], [0]].
    np.testing.assert_array_equal(A_lon[:6, :6], lin.A_lon)
    np.testing.assert_array_equal(A_lon[6:, :6], lin.C_lon)
    np.testing.assert_array_equal(B_lon[6:], 0)


def test_lqr_design_matches_python_control(lin) -> None:
    control = pytest.importorskip("control")
    Q = np.diag([1, 10, 10, 1, 0.1, 0.1, 5, 5.0])
    g = uavform.design_servo(lin, method="lqr", Q_lon=Q, R_lon=np.eye(2), Q_lat=np.eye(8))
    A_lon, B_lon, A_lat, B_lat = augmented_pairs(lin)
    K_ref, _, _ = control.lqr(A_lon, B_lon, Q, np.eye(2))
    np.testing.assert_allclose(g.K_lon, K_ref, rtol=1e-7, atol=1e-9 * np.abs(K_ref).max())
    K_ref, _, _ = control.lqr(A_lat, B_lat, np.eye(8), np.eye(2))
    np.testing.assert_allclose(g.K_lat, K_ref, rtol=1e-7, atol=1e-9 * np.abs(K_ref).max())
    assert np.all(g.poles_lon.real < 0) and g.method == "lqr"


def _zoh_reference(lin, gains, dv, dg, dc, duration, dt):
    """Independent numpy re-implementation of the unsaturated ZOH loop on the linear plant."""
    t0 = lin.trim_point
    A = lin.A_bar
    B = lin.B_bar
    n = 13
    M = np.zeros((17, 17))
    M[:n, :n] = A * dt
    M[:n, n:] = B * dt
    E = scipy.linalg.expm(M)
    Phi, Gam = E[:n, :n], E[:n, n:]
    x = np.zeros(n)
    z_lon = np.zeros(2)
    z_lat = 0.0
    out = []
    for _ in range(int(round(duration / dt)) + 1):
        e_lon = x[:6].copy()
        e_lon[0] -= dv
        e_lon[2] -= dg
        e_lat = x[6:].copy()
        e_lat[2] -= dc
        u_lon = -gains.K_lon[:, :6] @ e_lon - gains.K_lon[:, 6:] @ z_lon
        u_lat = -gains.K_lat[:, :7] @ e_lat - gains.K_lat[:, 7] * z_lat
        out.append(x.copy())
        z_lon = z_lon + dt * np.array([e_lon[0], e_lon[2]])
        z_lat = z_lat + dt * e_lat[2]
        x = Phi @ x + Gam @ np.concatenate([u_lon, u_lat])
    return np.array(out), t0


def test_linear_steps_track_with_zero_error(paper, lin, gains) -> None:
    dv, dg, dc = 2.0, math.radians(2.0), math.radians(10.0)
    r = uavform.servo_step_response(
        paper, gains, dv, dg, dc, plant="linear", duration=60.0, saturation=False
    )
    assert r.status == "ok"
    assert abs(r.airspeed[-1] - r.airspeed_ref) < 1e-6
    assert abs(r.pitch[-1] - r.pitch_ref) < 1e-6
    assert abs(r.heading[-1] - r.heading_ref) < 1e-6
    assert abs(r.sideslip[-1]) < 1e-6 and abs(r.bank[-1]) < 1e-6
    # The steady state is coordinated level-turn-free flight on the new course.
    assert abs(r.course[-1] - dc) < 1e-6
    ref, t0 = _zoh_reference(lin, gains, dv, dg, dc, 60.0, 0.02)
    np.testing.assert_allclose(r.airspeed, t0.airspeed + ref[:, 0], atol=1e-9)
    np.testing.assert_allclose(r.heading, ref[:, 8], atol=1e-9)
    np.testing.assert_allclose(r.bank, ref[:, 7], atol=1e-9)


def test_linear_steps_with_saturation_on_still_track(paper, gains) -> None:
    r = uavform.servo_step_response(
        paper, gains, 2.0, math.radians(2.0), math.radians(10.0), plant="linear"
    )
    assert abs(r.airspeed[-1] - r.airspeed_ref) < 1e-6
    assert abs(r.heading[-1] - r.heading_ref) < 1e-6
    assert abs(r.sideslip[-1]) < 1e-6 and abs(r.bank[-1]) < 1e-6


@pytest.mark.parametrize(
    ("dv", "dg_deg", "dc_deg"),
    [(2.0, 0.0, 0.0), (0.0, 2.0, 0.0), (0.0, 0.0, 10.0), (2.0, 2.0, 10.0)],
)
def test_nonlinear_steps_settle_within_2_percent(paper, gains, dv, dg_deg, dc_deg) -> None:
    dg, dc = math.radians(dg_deg), math.radians(dc_deg)
    r = uavform.servo_step_response(paper, gains, dv, dg, dc, plant="nonlinear", duration=60.0)
    assert r.status == "ok", r.reason
    late = r.time >= 40.0  # the last 20 s: settled and no sustained oscillation
    for series, ref, step, floor in (
        (r.airspeed, r.airspeed_ref, dv, 2.0),
        (r.pitch, r.pitch_ref, dg, math.radians(2.0)),
        (r.heading, r.heading_ref, dc, math.radians(10.0)),
    ):
        band = 0.02 * max(abs(step), floor)
        assert np.max(np.abs(series[late] - ref)) < band
    assert np.max(np.abs(r.sideslip[late])) < 0.02 * math.radians(10.0)
    assert np.max(np.abs(r.bank[late])) < 0.02 * math.radians(10.0)


def _overshoot(r, ref: float, start: float) -> float:
    step = ref - start
    return float(np.max((r.airspeed - ref) * np.sign(step)) / abs(step))


def test_throttle_saturation_recovers_without_windup(paper, gains) -> None:
    # +4 m/s at once asks for more than full throttle for about 2 s.
    kw = dict(plant="linear", duration=60.0)
    on = uavform.servo_step_response(paper, gains, 4.0, **kw)
    off = uavform.servo_step_response(paper, gains, 4.0, anti_windup=False, **kw)
    assert on.saturated.any()
    assert np.max(on.throttle) <= paper.throttle_max + 1e-12
    start = gains.linear_model.trim_point.airspeed
    os_on, os_off = _overshoot(on, on.airspeed_ref, start), _overshoot(off, off.airspeed_ref, start)
    assert on.saturated.sum() > 50  # the throttle really sits at its limit for a while
    assert os_on < 0.02, os_on  # bounded overshoot
    assert os_off > 0.5  # the integrator winds up without the protection
    assert abs(on.airspeed[-1] - on.airspeed_ref) < 1e-3
    # The nonlinear plant recovers as well.
    nl = uavform.servo_step_response(paper, gains, 4.0, plant="nonlinear", duration=60.0)
    assert nl.saturated.any() and nl.status == "ok"
    assert _overshoot(nl, nl.airspeed_ref, start) < 0.05
    assert abs(nl.airspeed[-1] - nl.airspeed_ref) < 0.02 * 4.0


def test_bad_design_inputs(lin) -> None:
    with pytest.raises(ValueError, match="poles_lon"):
        uavform.design_servo(lin, poles_lon=[-1, -2, -3])
    with pytest.raises(ValueError, match="poles_lat"):
        uavform.design_servo(lin, poles_lat=[-1, -2, -3, -4, -5, -6, -7, float("nan")])
    with pytest.raises(ValueError, match="method"):
        uavform.design_servo(lin, method="magic")
    with pytest.raises(ValueError, match="Q_lon"):
        uavform.design_servo(lin, method="lqr", Q_lon=np.eye(3))
    with pytest.raises(ValueError, match="conjugate"):
        uavform.design_servo(lin, poles_lon=[-1 + 1j, -2, -3, -4, -5, -6, -7, -8])
    # Poles the channel cannot be given (repeated far beyond its dynamics: the eigenvector
    # matrix is singular) name the channel's key; a scenario reports them at servo.poles_lon.
    huge = [1e308, 1e308, -1e308, -1e308, 1e30, 1e30, -1e30, -1e30]
    with pytest.raises(ValueError, match="^poles_lon: place: .*cannot be assigned"):
        uavform.design_servo(lin, poles_lon=huge)
    sc = uavform.Scenario.paper()
    sc.servo.poles_lon = [complex(p) for p in huge]
    with pytest.raises(uavform.ConfigError, match="^servo.poles_lon: ") as err:
        uavform.simulate(sc, seed=0)
    assert err.value.path == "servo.poles_lon"


def test_uncontrollable_channel_raises(lin) -> None:
    import dataclasses

    broken = dataclasses.replace(lin, B_lat=np.zeros((7, 2)))
    with pytest.raises(uavform.ControllabilityError, match="lateral"):
        uavform.design_servo(broken)
    # Output q instead of V: θ' = q, so a constant q != 0 cannot be held (a transmission
    # zero at the origin; the servo condition fails).
    C_bad = np.zeros((2, 6))
    C_bad[0, 3] = 1.0
    C_bad[1, 2] = 1.0
    with pytest.raises(uavform.ControllabilityError, match="longitudinal"):
        uavform.design_servo(dataclasses.replace(lin, C_lon=C_bad))


def test_step_response_bad_inputs(paper, gains) -> None:
    with pytest.raises(ValueError, match="plant"):
        uavform.servo_step_response(paper, gains, plant="quantum")
    with pytest.raises(ValueError, match="dt"):
        uavform.servo_step_response(paper, gains, dt=0.0)
    with pytest.raises(ValueError, match="airspeed_step"):
        uavform.servo_step_response(paper, gains, airspeed_step=float("nan"))
