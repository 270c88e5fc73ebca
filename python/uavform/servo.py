"""Inner loop: integral-servo cooperative control with pole placement or LQR
(docs/inner_loop.md).

Per channel the linear model is augmented with the integral of the tracking error
(Eq. 17) and the gains ``K = [K1 K2]`` place the closed-loop poles of the 8-state
augmented pair; the law is ``u = −K1 (x − x_ref) − K2 ∫(y − r) dt`` (Eq. 19) written in
error coordinates (docs/inner_loop.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .airframe import Airframe
from .linearization import LinearModel, _finite

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

#: Default design poles (docs/inner_loop.md; the paper gives none).
DEFAULT_POLES_LON: ComplexArray = np.asarray(_core.default_poles_lon(), dtype=np.complex128)
DEFAULT_POLES_LAT: ComplexArray = np.asarray(_core.default_poles_lat(), dtype=np.complex128)


@dataclass(frozen=True)
class ServoGains:
    """Inner-loop gains of both channels, ``K_lon`` and ``K_lat`` of shape (2, 8).

    Lon columns: [V, α, θ, q, δt, δe, ∫e_V, ∫e_θ]; lon rows: [δt_cmd, δe_cmd].
    Lat columns: [β, φ, ψ, p, r, δa, δr, ∫e_ψ]; lat rows: [δa_cmd, δr_cmd].
    ``poles_lon``/``poles_lat`` are the achieved closed-loop poles of the augmented pairs.
    """

    K_lon: FloatArray
    K_lat: FloatArray
    poles_lon: ComplexArray
    poles_lat: ComplexArray
    method: str
    linear_model: LinearModel = field(repr=False)

    def _core_linear(self) -> Any:
        return _core_linear_model(self.linear_model)

    @classmethod
    def _from_core(cls, g: Any, linear_model: LinearModel) -> ServoGains:
        """The gains of a C++ ``ServoGainsData`` designed on ``linear_model``."""
        return cls(
            K_lon=np.array(g.K_lon),
            K_lat=np.array(g.K_lat),
            poles_lon=np.asarray(g.poles_lon, dtype=np.complex128),
            poles_lat=np.asarray(g.poles_lat, dtype=np.complex128),
            method=str(g.method),
            linear_model=linear_model,
        )


def _core_linear_model(m: LinearModel) -> Any:
    return _core.linear_model(m.A_lon, m.B_lon, m.C_lon, m.A_lat, m.B_lat, m.C_lat)


def augmented_pairs(
    linear_model: LinearModel,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(A_lon_aug, B_lon_aug, A_lat_aug, B_lat_aug)`` of Eq. (17), each channel 8 states."""
    return tuple(np.asarray(a) for a in _core.augmented_pairs(_core_linear_model(linear_model)))  # type: ignore[return-value]


def _matrix(value: Any, name: str, shape: tuple[int, int]) -> FloatArray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a real matrix") from None
    if arr.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: entries must be finite")
    return arr


def _poles(value: Any, name: str) -> ComplexArray:
    arr = np.asarray(value)
    if arr.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D sequence of 8 poles, got shape {arr.shape}")
    try:
        out = arr.astype(np.complex128)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: entries must be numbers") from None
    if out.shape[0] != 8:
        raise ValueError(f"{name}: expected 8 poles (augmented channel), got {out.shape[0]}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name}: entries must be finite")
    return out


def design_servo(
    linear_model: LinearModel,
    poles_lon: Any = None,
    poles_lat: Any = None,
    method: str = "place",
    Q_lon: Any = None,
    R_lon: Any = None,
    Q_lat: Any = None,
    R_lat: Any = None,
) -> ServoGains:
    """Design the inner-loop gains on the augmented pairs of ``linear_model``.

    ``method="place"`` (default) places ``poles_lon``/``poles_lat`` (8 each; default: the
    poles of docs/inner_loop.md). ``method="lqr"`` solves the Riccati equation with ``Q_*``
    (8×8, PSD) and ``R_*`` (2×2, PD), identity by default. Before designing, controllability of each
    augmented pair and the servo condition rank [[A, B], [C, 0]] = n + p are checked;
    failures raise :class:`uavform.ControllabilityError` naming the channel.
    """
    if not isinstance(linear_model, LinearModel):
        raise TypeError("linear_model: expected uavform.LinearModel (from uavform.linearize)")
    core_lin = _core_linear_model(linear_model)
    if method == "place":
        if any(v is not None for v in (Q_lon, R_lon, Q_lat, R_lat)):
            raise ValueError("Q_lon/R_lon/Q_lat/R_lat are only used with method='lqr'")
        pl = DEFAULT_POLES_LON if poles_lon is None else _poles(poles_lon, "poles_lon")
        pt = DEFAULT_POLES_LAT if poles_lat is None else _poles(poles_lat, "poles_lat")
        g = _core.design_servo_place(core_lin, pl, pt)
    elif method == "lqr":
        if poles_lon is not None or poles_lat is not None:
            raise ValueError("poles_lon/poles_lat are only used with method='place'")
        ql = np.eye(8) if Q_lon is None else _matrix(Q_lon, "Q_lon", (8, 8))
        rl = np.eye(2) if R_lon is None else _matrix(R_lon, "R_lon", (2, 2))
        qt = np.eye(8) if Q_lat is None else _matrix(Q_lat, "Q_lat", (8, 8))
        rt = np.eye(2) if R_lat is None else _matrix(R_lat, "R_lat", (2, 2))
        g = _core.design_servo_lqr(core_lin, ql, rl, qt, rt)
    else:
        raise ValueError(f"method: expected 'place' or 'lqr', got {method!r}")
    return ServoGains._from_core(g, linear_model)


SERIES_COLUMNS = (
    "time", "airspeed", "flight_path_angle", "course", "pitch", "heading", "sideslip",
    "bank", "elevator", "aileron", "rudder", "throttle", "saturated",
)  # fmt: skip


@dataclass(frozen=True)
class ServoStepResponse:
    """One UAV under the inner loop after reference steps at t = 0 (SI units, radians).

    Series: ``time, airspeed, flight_path_angle, course, pitch, heading, sideslip, bank,
    elevator, aileron, rudder, throttle`` (actual actuator positions) and ``saturated``
    (a command was clipped at that step). References: ``airspeed_ref, pitch_ref,
    heading_ref``.
    """

    time: FloatArray
    airspeed: FloatArray
    flight_path_angle: FloatArray
    course: FloatArray
    pitch: FloatArray
    heading: FloatArray
    sideslip: FloatArray
    bank: FloatArray
    elevator: FloatArray
    aileron: FloatArray
    rudder: FloatArray
    throttle: FloatArray
    saturated: NDArray[np.bool_]
    airspeed_ref: float
    pitch_ref: float
    heading_ref: float
    plant: str
    status: str
    diverged_at: float | None
    reason: str = ""


def servo_step_response(
    airframe: Airframe,
    gains: ServoGains,
    airspeed_step: float = 0.0,
    flight_path_step: float = 0.0,
    course_step: float = 0.0,
    plant: str = "linear",
    duration: float = 60.0,
    dt: float = 0.02,
    saturation: bool = True,
    anti_windup: bool = True,
) -> ServoStepResponse:
    """Step response of one UAV under the inner loop, from the gains' trim.

    The references step at t = 0 by ``airspeed_step`` [m/s], ``flight_path_step`` [rad]
    (pitch reference θ_ref = γ_ref + α_trim) and ``course_step`` [rad] (ψ_ref = χ_ref).
    ``plant`` is ``"linear"`` (Eq. 13, exact zero-order-hold transition) or
    ``"nonlinear"`` (the 6-DOF model, RK4). The control is evaluated once per ``dt``.
    """
    if not isinstance(airframe, Airframe):
        raise TypeError("airframe: expected uavform.Airframe")
    if not isinstance(gains, ServoGains):
        raise TypeError("gains: expected uavform.ServoGains (from uavform.design_servo)")
    if plant not in ("linear", "nonlinear"):
        raise ValueError(f"plant: expected 'linear' or 'nonlinear', got {plant!r}")
    dv = _finite(airspeed_step, "airspeed_step")
    dg = _finite(flight_path_step, "flight_path_step")
    dc = _finite(course_step, "course_step")
    duration = _finite(duration, "duration")
    dt = _finite(dt, "dt")
    if dt <= 0:
        raise ValueError(f"dt = {dt} must be > 0")
    if duration <= 0:
        raise ValueError(f"duration = {duration} must be > 0")
    trim = gains.linear_model.trim_point
    series, diverged, diverged_at, reason = _core.servo_step_response(
        airframe.params, trim._to_core(), gains._core_linear(), gains.K_lon, gains.K_lat,
        plant == "nonlinear", dv, dg, dc, duration, dt, bool(saturation), bool(anti_windup),
    )  # fmt: skip
    s = np.asarray(series)
    cols = {name: s[:, k].copy() for k, name in enumerate(SERIES_COLUMNS)}
    return ServoStepResponse(
        **{k: v for k, v in cols.items() if k != "saturated"},
        saturated=cols["saturated"] > 0.5,
        airspeed_ref=trim.airspeed + dv,
        pitch_ref=trim.theta + dg,
        heading_ref=dc,
        plant=plant,
        status="diverged" if diverged else "ok",
        diverged_at=float(diverged_at) if diverged else None,
        reason=reason,
    )


__all__ = [
    "DEFAULT_POLES_LAT", "DEFAULT_POLES_LON", "ServoGains", "ServoStepResponse",
    "augmented_pairs", "design_servo", "servo_step_response",
]  # fmt: skip
