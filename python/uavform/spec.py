"""From a :class:`~uavform.scenario.Scenario` to the C++ ``ScenarioSpec`` every run shares:
the spec's fields with the inner loop's design request, and the design (trim, linearization
and servo gains, made by one C++ call and cached per design).

docs/architecture.md shows where this sits on the data path.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from . import _core
from .airframe import Airframe
from .control import ControllabilityError
from .errors import ConfigError, TrimError
from .linearization import LinearModel, TrimPoint
from .scenario import Scenario
from .scenario._parse import as_float
from .scenario.servo import ServoSpec
from .servo import ServoGains


@dataclass(frozen=True)
class InnerLoop:
    """Trim, linearization and servo gains a scenario flies with."""

    trim_point: TrimPoint
    linear_model: LinearModel
    gains: ServoGains
    # The C++ design these were read from (what build_spec gives the spec).
    _design: Any = field(default=None, repr=False, compare=False)


#: The fields of the C++ design request, in the order of the cache key.
_REQUEST_FIELDS = ("poles_lon", "poles_lat", "Q_lon", "R_lon", "Q_lat", "R_lat", "K_lon", "K_lat")


def _servo_key(sc: Scenario) -> tuple[Any, ...]:
    """The cache key of the design: the airframe, the trim and the request's arrays (their
    shape, type and bytes: exact)."""
    if not isinstance(sc.airframe, Airframe):
        raise ConfigError(
            f"airframe: expected uavform.Airframe, got {type(sc.airframe).__name__}",
            path="airframe",
        )
    sv = sc.servo
    if not isinstance(sv, ServoSpec):
        raise ConfigError(f"servo: expected uavform.scenario.ServoSpec, got {sv!r}", path="servo")
    sv.check()
    request = sv.design_request()
    arrays = []
    for key in _REQUEST_FIELDS:
        a = np.ascontiguousarray(getattr(request, key))
        arrays.append((a.shape, a.dtype.str, a.tobytes()))
    return (
        sc.airframe, as_float(sc.trim_airspeed, "trim_airspeed"),
        as_float(sc.trim_altitude, "trim_altitude"), request.method.name, tuple(arrays),
    )  # fmt: skip


@lru_cache(maxsize=64)
def _inner_loop_cached(key: tuple[Any, ...]) -> InnerLoop:
    airframe, v, h, method, arrays = key
    request = _core.ServoDesignSpec()
    request.method = _core.ServoMethod.__members__[method]
    for name, (shape, dtype, data) in zip(_REQUEST_FIELDS, arrays, strict=True):
        if data:
            setattr(request, name, np.frombuffer(data, dtype=dtype).reshape(shape))
    d = _core.design_inner_loop(airframe.params, v, h, request)
    tp = TrimPoint._from_core(d.trim)
    lin = LinearModel._from_core(d.linear, tp)
    return InnerLoop(tp, lin, ServoGains._from_core(d.gains, lin), d)


def inner_loop(scenario: Scenario) -> InnerLoop:
    """The trim, linear model and gains of ``scenario`` (one C++ call, cached per design).
    A trim outside the envelope is TrimError naming the limit; other bad inputs of the
    design are ConfigError naming the key (``trim_airspeed``, ``servo.poles_lon``, ...); an
    airframe whose inner loop cannot be designed (ControllabilityError) is a ConfigError of
    ``servo``, the ControllabilityError as its cause."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    try:
        return _inner_loop_cached(_servo_key(scenario))
    except (TrimError, ConfigError):
        raise
    except ControllabilityError as exc:
        raise ConfigError(
            f"servo: the inner loop cannot be designed for airframe {scenario.airframe.name!r}: "
            f"{exc}",
            path="servo",
        ) from exc


def build_spec(scenario: Scenario) -> Any:
    """The C++ ``ScenarioSpec`` of ``scenario`` (shared by every run), with the inner loop's
    design request and its design (trim, linear model, gains). Types are checked here; the
    meaning of the values is checked by the C++ entry point the spec is given to (once per
    call), whose errors are ConfigError naming the key path. Trim failures are TrimError
    naming the envelope limit."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    spec = scenario.to_spec()
    if scenario.plant != "point_mass":
        spec.set_inner_loop(inner_loop(scenario)._design)
    return spec


__all__ = ["InnerLoop", "build_spec", "inner_loop"]
