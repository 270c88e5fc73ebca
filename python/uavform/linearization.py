"""Trim, linearization and open-loop flight of one aircraft (docs/airframe.md).

The computations run in the C++ core; this module validates arguments, converts to
and from numpy, and names things.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import block_diag

from . import _core
from .airframe import Airframe

FloatArray = NDArray[np.float64]

STATE_NAMES: tuple[str, ...] = tuple(_core.STATE_NAMES)
CONTROL_NAMES: tuple[str, ...] = tuple(_core.CONTROL_NAMES)
STATE_NAMES_LON = ("V", "alpha", "theta", "q", "throttle", "elevator")
STATE_NAMES_LAT = ("beta", "phi", "psi", "p", "r", "aileron", "rudder")
INPUT_NAMES_LON = ("throttle_cmd", "elevator_cmd")
INPUT_NAMES_LAT = ("aileron_cmd", "rudder_cmd")
AERO_STATE_NAMES = (
    "V", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r",
    "elevator", "aileron", "rudder", "throttle",
)  # fmt: skip


def _finite(value: Any, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} = {v} must be finite")
    return v


def _airframe(airframe: Any) -> Airframe:
    if not isinstance(airframe, Airframe):
        raise TypeError(f"airframe: expected uavform.Airframe, got {type(airframe).__name__}")
    return airframe


@dataclass(frozen=True)
class TrimPoint:
    """Straight-flight trim. Angles in radians, throttle in [0, 1]."""

    airspeed: float
    altitude: float
    flight_path_angle: float
    alpha: float
    theta: float
    elevator: float
    aileron: float
    rudder: float
    throttle: float
    beta: float = 0.0
    residual: float = 0.0

    def _to_core(self) -> _core.TrimPoint:
        t = _core.TrimPoint()
        for key in (
            "airspeed", "altitude", "flight_path_angle", "alpha", "beta", "theta",
            "elevator", "aileron", "rudder", "throttle", "residual",
        ):  # fmt: skip
            setattr(t, key, _finite(getattr(self, key), f"trim_point.{key}"))
        return t

    @classmethod
    def _from_core(cls, t: _core.TrimPoint) -> TrimPoint:
        return cls(
            airspeed=t.airspeed, altitude=t.altitude, flight_path_angle=t.flight_path_angle,
            alpha=t.alpha, theta=t.theta, elevator=t.elevator, aileron=t.aileron,
            rudder=t.rudder, throttle=t.throttle, beta=t.beta, residual=t.residual,
        )  # fmt: skip

    def state(self, heading: float = 0.0) -> FloatArray:
        """The 16-element 6-DOF state at this trim (NED position (0, 0, -altitude))."""
        return np.asarray(self._to_core().state(_finite(heading, "heading")))

    def controls(self) -> FloatArray:
        """Actuator commands (elevator, aileron, rudder, throttle)."""
        return np.array([self.elevator, self.aileron, self.rudder, self.throttle])


def trim(
    airframe: Airframe, airspeed: float, altitude: float, flight_path_angle: float = 0.0
) -> TrimPoint:
    """Trim for straight wings-level flight.

    Raises ``ValueError`` for bad arguments and :class:`uavform.TrimError` (a subclass)
    when the request is outside the flight envelope; the message names the limit.
    """
    af = _airframe(airframe)
    t = _core.trim(
        af.params,
        _finite(airspeed, "airspeed"),
        _finite(altitude, "altitude"),
        _finite(flight_path_angle, "flight_path_angle"),
    )
    return TrimPoint._from_core(t)


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of a linear model with its engineering reading."""

    name: str
    eigenvalue: complex
    frequency: float  # natural frequency [rad/s]
    damping: float  # damping ratio (1 for a stable real pole, -1 unstable)
    time_constant: float | None  # 1/|Re| for real poles [s]


@dataclass(frozen=True)
class LinearModel:
    """Linearization about a trim in deviation variables, in the paper's orderings.

    Longitudinal (Eqs. 7–9): x = [V, alpha, theta, q, throttle, elevator],
    u = [throttle_cmd, elevator_cmd], y = [V, theta]. Lateral (Eqs. 10–12):
    x = [beta, phi, psi, p, r, aileron, rudder], u = [aileron_cmd, rudder_cmd], y = psi.
    """

    A_lon: FloatArray
    B_lon: FloatArray
    C_lon: FloatArray
    A_lat: FloatArray
    B_lat: FloatArray
    C_lat: FloatArray
    trim_point: TrimPoint
    max_cross_coupling: float
    A_full: FloatArray = field(repr=False)
    B_full: FloatArray = field(repr=False)
    state_names_lon: tuple[str, ...] = STATE_NAMES_LON
    state_names_lat: tuple[str, ...] = STATE_NAMES_LAT
    input_names_lon: tuple[str, ...] = INPUT_NAMES_LON
    input_names_lat: tuple[str, ...] = INPUT_NAMES_LAT
    full_state_names: tuple[str, ...] = AERO_STATE_NAMES

    @classmethod
    def _from_core(cls, m: Any, trim_point: TrimPoint) -> LinearModel:
        """The model of a C++ ``LinearModelData`` linearized about ``trim_point``."""
        return cls(
            A_lon=np.array(m.A_lon), B_lon=np.array(m.B_lon), C_lon=np.array(m.C_lon),
            A_lat=np.array(m.A_lat), B_lat=np.array(m.B_lat),
            C_lat=np.array(m.C_lat).reshape(1, 7), trim_point=trim_point,
            max_cross_coupling=float(m.max_cross_coupling), A_full=np.array(m.A),
            B_full=np.array(m.B),
        )  # fmt: skip

    @property
    def A_bar(self) -> FloatArray:
        """Block-diagonal state matrix of Eq. (13), 13 x 13."""
        return block_diag(self.A_lon, self.A_lat)

    @property
    def B_bar(self) -> FloatArray:
        return block_diag(self.B_lon, self.B_lat)

    @property
    def C_bar(self) -> FloatArray:
        return block_diag(self.C_lon, self.C_lat)

    def to_control(self, channel: str = "both") -> Any:
        """The model as a ``control.StateSpace`` (the ``[control]`` extra), D = 0, with
        named states, inputs and outputs. ``channel="lon"``: Eqs. (7)–(9) (inputs
        throttle_cmd, elevator_cmd; outputs V, theta); ``"lat"``: Eqs. (10)–(12) (inputs
        aileron_cmd, rudder_cmd; output psi); ``"both"`` (default): the block-diagonal
        system of Eq. (13), lon first (``A_bar``, ``B_bar``, ``C_bar``)."""
        from ._extras import require

        ct = require("control", "control", "to_control needs python-control")
        Names = tuple[tuple[str, ...], ...]
        names_lon: Names = (self.state_names_lon, self.input_names_lon, ("V", "theta"))
        names_lat: Names = (self.state_names_lat, self.input_names_lat, ("psi",))
        names: Names
        if channel == "lon":
            A, B, C, names = self.A_lon, self.B_lon, self.C_lon, names_lon
        elif channel == "lat":
            A, B, C, names = self.A_lat, self.B_lat, self.C_lat, names_lat
        elif channel == "both":
            A, B, C = self.A_bar, self.B_bar, self.C_bar
            names = tuple(lo + la for lo, la in zip(names_lon, names_lat, strict=True))
        else:
            raise ValueError(f"channel: expected 'lon', 'lat' or 'both', got {channel!r}")
        states, inputs, outputs = (list(x) for x in names)
        D = np.zeros((C.shape[0], B.shape[1]))
        return ct.ss(A, B, C, D, states=states, inputs=inputs, outputs=outputs,
                     name=f"uav_{channel}")  # fmt: skip

    def modes(self, channel: str) -> list[Mode]:
        """Eigenvalues of one channel (``"lon"`` or ``"lat"``) with names."""
        af = self._time_constants
        if channel == "lon":
            return _name_modes(
                np.linalg.eigvals(self.A_lon).astype(np.complex128),
                lags={"throttle lag": af[0], "elevator lag": af[1]},
                pairs=("short period", "phugoid"),
                reals=(),
            )
        if channel == "lat":
            return _name_modes(
                np.linalg.eigvals(self.A_lat).astype(np.complex128),
                lags={"aileron lag": af[2], "rudder lag": af[3]},
                pairs=("dutch roll",),
                reals=("roll", "spiral"),
                zero_name="heading",
            )
        raise ValueError(f"channel: expected 'lon' or 'lat', got {channel!r}")

    @property
    def _time_constants(self) -> tuple[float, float, float, float]:
        # The actuator rows of A hold -1/T on the diagonal.
        return (
            -1.0 / self.A_lon[4, 4], -1.0 / self.A_lon[5, 5],
            -1.0 / self.A_lat[5, 5], -1.0 / self.A_lat[6, 6],
        )  # fmt: skip


def _mode(name: str, lam: complex) -> Mode:
    wn = abs(lam)
    if wn == 0.0:
        return Mode(name, complex(lam), 0.0, 0.0, None)
    zeta = -lam.real / wn
    tc = 1.0 / abs(float(lam.real)) if abs(lam.imag) < 1e-12 and lam.real != 0 else None
    return Mode(name, complex(lam), float(wn), float(zeta), tc)


def _name_modes(
    eig: NDArray[np.complex128],
    lags: dict[str, float],
    pairs: Sequence[str],
    reals: Sequence[str],
    zero_name: str | None = None,
) -> list[Mode]:
    remaining = list(eig)
    named: list[Mode] = []
    scale = max(1.0, float(np.max(np.abs(eig))))
    for name, tc in lags.items():  # actuator poles sit at -1/T exactly
        idx = [i for i, lam in enumerate(remaining) if abs(lam + 1.0 / tc) < 1e-6 * scale]
        if idx:
            named.append(_mode(name, remaining.pop(idx[0])))
    if zero_name is not None:
        idx = [i for i, lam in enumerate(remaining) if abs(lam) < 1e-9 * scale]
        if idx:
            named.append(_mode(zero_name, remaining.pop(idx[0])))
    cplx = sorted((lam for lam in remaining if lam.imag > 1e-12), key=abs, reverse=True)
    real = sorted((lam for lam in remaining if abs(lam.imag) <= 1e-12), key=lambda z: z.real)
    for k, lam in enumerate(cplx):
        named.append(_mode(pairs[k] if k < len(pairs) else "oscillatory", lam))
    for k, lam in enumerate(real):
        named.append(_mode(reals[k] if k < len(reals) else "real", lam))
    return named


def linearize(airframe: Airframe, trim_point: TrimPoint, method: str = "five_point",
              step: float = 0.0) -> LinearModel:  # fmt: skip
    """Numerical Jacobians about ``trim_point`` in deviation variables.

    ``method`` is ``"five_point"`` (4th-order central differences, default) or
    ``"central"`` (2nd order); ``step`` is the relative step (0: the method's default).
    """
    af = _airframe(airframe)
    if not isinstance(trim_point, TrimPoint):
        raise TypeError("trim_point: expected uavform.TrimPoint (from uavform.trim)")
    methods = {"five_point": _core.DiffMethod.five_point, "central": _core.DiffMethod.central}
    if method not in methods:
        raise ValueError(f"method: expected one of {sorted(methods)}, got {method!r}")
    step = _finite(step, "step")
    if step < 0:
        raise ValueError(f"step = {step} must be >= 0")
    m = _core.linearize(af.params, trim_point._to_core(), methods[method], step)
    return LinearModel._from_core(m, trim_point)


@dataclass(frozen=True)
class OpenLoopResult:
    """Time series of one aircraft's 6-DOF states (NED internally; altitude up).

    ``states`` has one row per time and the columns of :data:`STATE_NAMES`; named
    views (``airspeed``, ``alpha``, ``pitch``, ...) are provided as attributes.
    """

    time: FloatArray
    states: FloatArray
    status: str
    diverged_at: float | None
    reason: str = ""

    def __getattr__(self, key: str) -> FloatArray:
        s = self.__dict__["states"]
        if key in STATE_NAMES:
            return s[:, STATE_NAMES.index(key)]
        u, v, w = s[:, 3], s[:, 4], s[:, 5]
        if key == "altitude":
            return -s[:, 2]
        if key == "airspeed":
            return np.sqrt(u * u + v * v + w * w)
        if key == "alpha":
            return np.arctan2(w, u)
        if key == "beta":
            va = np.sqrt(u * u + v * v + w * w)
            return np.arcsin(np.clip(v / va, -1, 1))
        if key in ("flight_path_angle", "course", "ground_velocity"):
            vel = _ned_velocity(s)
            if key == "ground_velocity":
                return vel
            if key == "course":
                return np.arctan2(vel[:, 1], vel[:, 0])
            return np.arctan2(-vel[:, 2], np.hypot(vel[:, 0], vel[:, 1]))
        raise AttributeError(f"OpenLoopResult has no series {key!r}")


def _ned_velocity(s: FloatArray) -> FloatArray:
    phi, th, psi = s[:, 6], s[:, 7], s[:, 8]
    u, v, w = s[:, 3], s[:, 4], s[:, 5]
    cp, sp, ct, st, cs, ss = (
        np.cos(phi),
        np.sin(phi),
        np.cos(th),
        np.sin(th),
        np.cos(psi),
        np.sin(psi),
    )
    vn = ct * cs * u + (sp * st * cs - cp * ss) * v + (cp * st * cs + sp * ss) * w
    ve = ct * ss * u + (sp * st * ss + cp * cs) * v + (cp * st * ss - sp * cs) * w
    vd = -st * u + sp * ct * v + cp * ct * w
    return np.stack([vn, ve, vd], axis=1)


Deflections = Callable[[float], Sequence[float]] | NDArray[np.float64] | None


def fly_open_loop(
    airframe: Airframe,
    trim_point: TrimPoint,
    duration: float,
    dt: float,
    deflections: Deflections = None,
    heading: float = 0.0,
    substeps: int = 1,
) -> OpenLoopResult:
    """Fly the nonlinear 6-DOF model from a trim with command offsets.

    ``deflections`` gives command offsets from trim in the order
    (elevator [rad], aileron [rad], rudder [rad], throttle [-]): a callable of time
    evaluated at every step ``t_k = k dt`` (before the run; the integration itself runs
    in C++), or an array of shape ``(steps, 4)``; ``None`` flies the trim. Commands are
    held over each step (zero-order hold) and clipped to the airframe's limits.
    """
    af = _airframe(airframe)
    if not isinstance(trim_point, TrimPoint):
        raise TypeError("trim_point: expected uavform.TrimPoint (from uavform.trim)")
    duration = _finite(duration, "duration")
    dt = _finite(dt, "dt")
    if dt <= 0:
        raise ValueError(f"dt = {dt} must be > 0")
    if duration <= 0:
        raise ValueError(f"duration = {duration} must be > 0")
    steps = int(round(duration / dt))
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * max(1.0, duration):
        raise ValueError(f"duration = {duration} must be a positive multiple of dt = {dt}")
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ValueError(f"substeps = {substeps!r} must be an integer >= 1")
    time = np.arange(steps + 1, dtype=np.float64) * dt
    if deflections is None:
        offsets = np.zeros((steps, 4))
    elif callable(deflections):
        offsets = np.array([np.asarray(deflections(t), dtype=float) for t in time[:-1]])
        if offsets.shape != (steps, 4):
            raise ValueError(
                f"deflections: the callable must return 4 offsets "
                f"(elevator, aileron, rudder, throttle), got shape {offsets.shape[1:]}"
            )
    else:
        offsets = np.asarray(deflections, dtype=float)
        if offsets.shape != (steps, 4):
            raise ValueError(
                f"deflections: expected an array of shape ({steps}, 4), got {offsets.shape}"
            )
    if not np.all(np.isfinite(offsets)):
        raise ValueError("deflections: entries must be finite")
    x0 = trim_point.state(heading)
    states, diverged, diverged_at, reason = _core.fly_open_loop(
        af.params, x0, trim_point.controls(), np.ascontiguousarray(offsets), dt, int(substeps)
    )
    states = np.asarray(states)
    return OpenLoopResult(
        time=time[: states.shape[0]],
        states=states,
        status="diverged" if diverged else "ok",
        diverged_at=diverged_at,
        reason=reason,
    )


__all__ = [
    "CONTROL_NAMES", "LinearModel", "Mode", "OpenLoopResult", "STATE_NAMES",
    "TrimPoint", "fly_open_loop", "linearize", "trim",
]  # fmt: skip
