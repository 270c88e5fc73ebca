"""The inner-loop design of a scenario is one C++ call (docs/inner_loop.md): equal, bit for
bit, to the public functions trim, linearize and design_servo chained; made once per design;
its errors name the scenario key; the C++ spec carries the request and gets its servo from
the design."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import uavform
from uavform import _core
from uavform.spec import _inner_loop_cached, build_spec, inner_loop

TRIM_FIELDS = (
    "airspeed", "altitude", "flight_path_angle", "alpha", "beta", "theta", "elevator",
    "aileron", "rudder", "throttle", "residual",
)  # fmt: skip
MODEL_FIELDS = ("A_lon", "B_lon", "C_lon", "A_lat", "B_lat", "C_lat", "A_full", "B_full")
POLES_LON = [-6 + 4j, -6 - 4j, -1.5 + 1j, -1.5 - 1j, -4, -20, -0.8, -1.1]


def _scenario(**servo: Any) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.trim_airspeed, sc.trim_altitude = 40.0, 800.0
    for key, value in servo.items():
        setattr(sc.servo, key, value)
    return sc


def _chained(sc: uavform.Scenario) -> tuple[Any, Any, Any]:
    tp = uavform.trim(sc.airframe, sc.trim_airspeed, sc.trim_altitude)
    lin = uavform.linearize(sc.airframe, tp)
    sv = sc.servo
    if sv.method == "place":
        g = uavform.design_servo(lin, poles_lon=sv.poles_lon, poles_lat=sv.poles_lat)
    else:
        g = uavform.design_servo(
            lin, method="lqr", Q_lon=sv.Q_lon, R_lon=sv.R_lon, Q_lat=sv.Q_lat, R_lat=sv.R_lat
        )
    return tp, lin, g


def _assert_same_trim_and_model(loop: Any, tp: Any, lin: Any) -> None:
    for key in TRIM_FIELDS:
        assert getattr(loop.trim_point, key) == getattr(tp, key), key
    for key in MODEL_FIELDS:
        np.testing.assert_array_equal(getattr(loop.linear_model, key), getattr(lin, key), key)
    assert loop.linear_model.max_cross_coupling == lin.max_cross_coupling
    assert loop.linear_model.trim_point == loop.trim_point


@pytest.mark.parametrize(
    "servo",
    [
        {},
        {"poles_lon": POLES_LON},
        {"method": "lqr"},
        {"method": "lqr", "Q_lon": np.diag([1.0, 2, 3, 1, 1, 1, 4, 5]), "R_lat": 2 * np.eye(2)},
    ],
    ids=["default_poles", "poles_lon", "lqr_identity", "lqr_weighted"],
)
def test_the_design_equals_the_chained_public_functions(servo: dict[str, Any]) -> None:
    sc = _scenario(**servo)
    loop = inner_loop(sc)
    tp, lin, g = _chained(sc)
    _assert_same_trim_and_model(loop, tp, lin)
    for key in ("K_lon", "K_lat", "poles_lon", "poles_lat"):
        np.testing.assert_array_equal(getattr(loop.gains, key), getattr(g, key), key)
    assert loop.gains.method == g.method == sc.servo.method
    assert loop.gains.linear_model is loop.linear_model


def test_given_gains_are_flown_as_they_are_with_their_achieved_poles() -> None:
    placed = inner_loop(_scenario())
    k_lon = placed.gains.K_lon * 1.01
    sc = _scenario(K_lon=k_lon, K_lat=placed.gains.K_lat, method="lqr")  # the gains win
    loop = inner_loop(sc)
    tp, lin, _ = _chained(_scenario())
    _assert_same_trim_and_model(loop, tp, lin)
    np.testing.assert_array_equal(loop.gains.K_lon, k_lon)
    np.testing.assert_array_equal(loop.gains.K_lat, placed.gains.K_lat)
    assert loop.gains.method == "given"
    # The achieved poles against numpy's eigenvalues of A_aug − B_aug K (independent).
    a_lon, b_lon, a_lat, b_lat = uavform.servo.augmented_pairs(lin)
    for got, a, b, k in (
        (loop.gains.poles_lon, a_lon, b_lon, k_lon),
        (loop.gains.poles_lat, a_lat, b_lat, placed.gains.K_lat),
    ):
        want = np.linalg.eigvals(a - b @ k)
        np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-10)
    # 1% more longitudinal gain moves the longitudinal poles off the default ones.
    assert np.max(np.abs(np.sort_complex(loop.gains.poles_lon) - np.sort_complex(
        placed.gains.poles_lon))) > 1e-3  # fmt: skip


def test_a_scenario_is_designed_by_one_cpp_call_per_design(monkeypatch) -> None:
    calls = []
    design = _core.design_inner_loop

    def counted(*args: Any) -> Any:
        calls.append(args)
        return design(*args)

    def chained_step(*args: Any) -> Any:
        raise AssertionError("the scenario path must not chain trim, linearize and design")

    monkeypatch.setattr(_core, "design_inner_loop", counted)
    for name in ("trim", "linearize", "design_servo_place", "design_servo_lqr", "ServoConfig"):
        monkeypatch.setattr(_core, name, chained_step)
    _inner_loop_cached.cache_clear()
    try:
        sc = _scenario(poles_lon=POLES_LON)
        first = build_spec(sc)
        assert len(calls) == 1
        second = build_spec(sc.copy())  # the same design: from the cache
        assert len(calls) == 1
        np.testing.assert_array_equal(first.servo.gains.K_lon, second.servo.gains.K_lon)
        sc.servo.poles_lat = [-12, -2 + 3j, -2 - 3j, -1.2, -0.9, -0.7, -20, -22]
        build_spec(sc)
        assert len(calls) == 2
        sc.plant = "point_mass"  # no inner loop
        build_spec(sc)
        assert len(calls) == 2
    finally:
        _inner_loop_cached.cache_clear()


def test_the_spec_carries_the_request_and_gets_its_servo_from_the_design() -> None:
    sc = _scenario(method="lqr", R_lon=3 * np.eye(2))
    sc.servo.saturation = False
    request = sc.to_spec()
    il = request.inner_loop
    assert (il.trim_airspeed, il.trim_altitude) == (40.0, 800.0)
    assert il.design.method == _core.ServoMethod.lqr
    np.testing.assert_array_equal(il.design.R_lon, 3 * np.eye(2))
    assert il.design.Q_lon.size == 0  # identity, the C++ default
    assert (il.saturation, il.anti_windup) == (False, True)
    assert request.servo.trim.airspeed == 0.0  # not designed yet

    spec = build_spec(sc)
    loop = inner_loop(sc)
    np.testing.assert_array_equal(spec.servo.gains.K_lon, loop.gains.K_lon)
    np.testing.assert_array_equal(spec.servo.gains.K_lat, loop.gains.K_lat)
    assert spec.servo.trim.alpha == loop.trim_point.alpha
    assert (spec.servo.saturation, spec.servo.anti_windup) == (False, True)
    np.testing.assert_array_equal(spec.linear.A_lon, loop.linear_model.A_lon)
    np.testing.assert_array_equal(spec.linear.A, loop.linear_model.A_full)
    # The C++ spec designs itself from its request to the same numbers.
    request.design_inner_loop()
    np.testing.assert_array_equal(request.servo.gains.K_lon, loop.gains.K_lon)
    np.testing.assert_array_equal(request.linear.B_lat, loop.linear_model.B_lat)
    # A design for another trim is not the spec's; nor is a servo once the request moved.
    with pytest.raises(uavform.ConfigError, match=r"^servo: the design is trimmed at 38") as exc:
        request.set_inner_loop(inner_loop(uavform.Scenario.paper())._design)
    assert exc.value.path == "servo"
    spec.inner_loop.trim_airspeed = 39.0
    with pytest.raises(uavform.ConfigError, match=r"^servo: designed at 40 m/s") as exc:
        spec.validate()
    assert exc.value.path == "servo"


def test_a_scenario_reports_design_errors_at_their_keys() -> None:
    cases: list[tuple[dict[str, Any], str]] = [
        ({"poles_lon": POLES_LON[:3]}, "servo.poles_lon"),
        ({"poles_lat": [-1.0, -2, -3, -4, -5, -6, -7, -8, -9]}, "servo.poles_lat"),
        ({"poles_lon": [-1 + 1j, -2, -3, -4, -5, -6, -7, -8]}, "servo.poles_lon"),  # no conjugate
        ({"method": "lqr", "Q_lat": -np.eye(8)}, "servo.Q_lat"),  # not semidefinite
        ({"method": "lqr", "R_lon": np.zeros((2, 2))}, "servo.R_lon"),  # not definite
    ]
    for servo, path in cases:
        with pytest.raises(uavform.ConfigError) as exc:
            build_spec(_scenario(**servo))
        assert exc.value.path == path, (servo, exc.value)
        assert str(exc.value).startswith(f"{path}: "), str(exc.value)
    sc = _scenario()
    sc.trim_altitude = 20000.0
    with pytest.raises(uavform.TrimError, match="outside the envelope"):
        build_spec(sc)
    sc = uavform.Scenario.paper()  # at 38 m/s, 500 m: a transmission zero at the origin
    sc.airframe = uavform.Airframe.paper_uav().replace(Jx=613583387863072.0)
    with pytest.raises(uavform.ConfigError, match=r"^servo: the inner loop cannot be designed"):
        build_spec(sc)


def test_the_cpp_call_names_every_key_of_its_request() -> None:
    params = uavform.Airframe.paper_uav().params

    def path_of(v: float, h: float, **fields: Any) -> str | None:
        r = _core.ServoDesignSpec()
        for key, value in fields.items():
            setattr(r, key, value)
        try:
            _core.design_inner_loop(params, v, h, r)
        except uavform.ConfigError as exc:
            assert str(exc).startswith(f"{exc.path}: ")
            return exc.path
        return None

    given = _core.ServoMethod.given
    lqr = _core.ServoMethod.lqr
    assert path_of(-5.0, 500.0) == "trim_airspeed"
    assert path_of(float("nan"), 500.0) == "trim_airspeed"
    assert path_of(38.0, float("inf")) == "trim_altitude"
    assert path_of(38.0, 500.0, poles_lon=np.ones(7, dtype=complex)) == "servo.poles_lon"
    assert path_of(38.0, 500.0, method=lqr, Q_lon=np.eye(3)) == "servo.Q_lon"
    assert path_of(38.0, 500.0, method=lqr, R_lat=np.eye(8)) == "servo.R_lat"
    assert path_of(38.0, 500.0, method=given, K_lat=np.zeros((2, 8))) == "servo.K_lon"
    assert path_of(38.0, 500.0, method=given, K_lon=np.zeros((2, 8))) == "servo.K_lat"
    k_bad = np.zeros((2, 8))
    k_bad[0, 0] = np.nan
    assert path_of(38.0, 500.0, method=given, K_lon=k_bad, K_lat=np.zeros((2, 8))) == (
        "servo.K_lon"
    )
    assert path_of(38.0, 500.0, method=given, K_lon=np.zeros((2, 8)), K_lat=np.zeros((2, 8))) is (
        None
    )
    bad = uavform.Airframe.paper_uav().params
    bad.mass = -1.0
    with pytest.raises(uavform.ConfigError, match=r"^airframe: mass") as exc:
        _core.design_inner_loop(bad, 38.0, 500.0, _core.ServoDesignSpec())
    assert exc.value.path == "airframe"
