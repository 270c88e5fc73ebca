"""From a :class:`~uavform.scenario.Scenario` to the C++ ``ScenarioSpec`` every run shares:
the trim, linearization and servo gains (cached per design) and the spec's fields.

docs/architecture.md shows where this sits on the data path.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from . import _core
from .control import ControllabilityError
from .errors import ConfigError, TrimError
from .flight import LinearModel, TrimPoint, linearize, trim
from .scenario import Scenario
from .scenario.servo import MATRICES
from .servo import ServoGains, augmented_pairs, design_servo

_SERVO_KEYS = {"method", "poles_lon", "poles_lat", *MATRICES}


@dataclass(frozen=True)
class InnerLoop:
    """Trim, linearization and servo gains a scenario flies with."""

    trim_point: TrimPoint
    linear_model: LinearModel
    gains: ServoGains


def _servo_key(sc: Scenario) -> tuple[Any, ...]:
    sv = sc.servo

    def freeze(v: Any) -> Any:
        return None if v is None else tuple(np.asarray(v, dtype=complex).ravel().tolist())

    return (
        sc.airframe, float(sc.trim_airspeed), float(sc.trim_altitude), sv.method,
        freeze(sv.poles_lon), freeze(sv.poles_lat), freeze(sv.Q_lon), freeze(sv.R_lon),
        freeze(sv.Q_lat), freeze(sv.R_lat), freeze(sv.K_lon), freeze(sv.K_lat),
    )  # fmt: skip


@lru_cache(maxsize=64)
def _inner_loop_cached(key: tuple[Any, ...]) -> InnerLoop:
    (airframe, v, h, method, pl, pt, ql, rl, qt, rt, kl, kt) = key
    tp = trim(airframe, v, h)
    lin = linearize(airframe, tp)

    def mat(x: Any, shape: tuple[int, int]) -> Any:
        return None if x is None else np.real(np.array(x, dtype=complex)).reshape(shape)

    if kl is not None:
        a_lon, b_lon, a_lat, b_lat = augmented_pairs(lin)
        g = ServoGains(
            K_lon=mat(kl, (2, 8)), K_lat=mat(kt, (2, 8)),
            poles_lon=np.linalg.eigvals(a_lon - b_lon @ mat(kl, (2, 8))),
            poles_lat=np.linalg.eigvals(a_lat - b_lat @ mat(kt, (2, 8))),
            method="given", linear_model=lin,
        )  # fmt: skip
    elif method == "place":
        g = design_servo(
            lin,
            poles_lon=None if pl is None else np.array(pl),
            poles_lat=None if pt is None else np.array(pt),
        )
    else:
        g = design_servo(
            lin, method="lqr", Q_lon=mat(ql, (8, 8)), R_lon=mat(rl, (2, 2)),
            Q_lat=mat(qt, (8, 8)), R_lat=mat(rt, (2, 2)),
        )  # fmt: skip
    return InnerLoop(tp, lin, g)


def inner_loop(scenario: Scenario) -> InnerLoop:
    """The trim, linear model and gains of ``scenario`` (cached per design). A trim outside
    the envelope is TrimError naming the limit; other bad inputs of the design are
    ConfigError naming the key (``trim_airspeed``, ``servo.poles_lon``, ...); an airframe
    whose inner loop cannot be designed (ControllabilityError) is a ConfigError of
    ``servo``, the ControllabilityError as its cause."""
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
    except ValueError as exc:
        raise _design_error(str(exc)) from None


def _design_error(msg: str) -> ConfigError:
    """The key path of a trim or servo-design argument error."""
    head = msg.split(":", 1)[0].strip()
    if head == "trim":
        path = "trim_altitude" if "altitude" in msg.split("=", 1)[0] else "trim_airspeed"
    elif head in _SERVO_KEYS:
        path = f"servo.{head}"
    else:
        path = "servo"
    return ConfigError(f"{path}: {msg}", path=path)


def build_spec(scenario: Scenario) -> Any:
    """The C++ ``ScenarioSpec`` of ``scenario`` (shared by every run), with the inner loop's
    trim and gains. Types are checked here; the meaning of the values is checked by the C++
    entry point the spec is given to (once per call), whose errors are ConfigError naming
    the key path. Trim failures are TrimError naming the envelope limit."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    spec = scenario.to_spec()
    if scenario.plant != "point_mass":
        loop = inner_loop(scenario)
        spec.servo = _core.ServoConfig(
            scenario.airframe.params, loop.trim_point._to_core(), loop.gains.K_lon,
            loop.gains.K_lat, bool(scenario.servo.saturation), bool(scenario.servo.anti_windup),
        )  # fmt: skip
        spec.linear = loop.gains._core_linear()
    return spec


__all__ = ["InnerLoop", "build_spec", "inner_loop"]
