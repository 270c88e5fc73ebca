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
from .errors import ConfigError
from .flight import LinearModel, TrimPoint, linearize, trim
from .scenario import Scenario
from .servo import ServoGains, augmented_pairs, design_servo

_PLANT = {"linear": _core.SimPlant.linear, "nonlinear": _core.SimPlant.nonlinear,
          "point_mass": _core.SimPlant.point_mass}  # fmt: skip
_CONVERSION = {"kinematic": _core.Conversion.kinematic, "integrated": _core.Conversion.integrated}
_SYNC = {"off": _core.SyncMode.off, "estimator": _core.SyncMode.estimator,
         "acceleration": _core.SyncMode.acceleration}  # fmt: skip
_FRAME = {"ground": _core.FormationFrame.ground, "velocity": _core.FormationFrame.velocity}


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
    """The trim, linear model and gains of ``scenario`` (cached per design)."""
    return _inner_loop_cached(_servo_key(scenario))


def build_spec(scenario: Scenario) -> Any:
    """Validate ``scenario`` and build the C++ ``ScenarioSpec`` (shared by every run)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    scenario.validate()
    spec = _core.ScenarioSpec()
    uavs = []
    for u in scenario.uavs:
        ui = _core.UavInit()
        ui.position = np.asarray(u.position, dtype=float)
        ui.airspeed = float(u.airspeed)
        ui.flight_path_angle = float(u.flight_path_angle)
        ui.course = float(u.course)
        uavs.append(ui)
    spec.uavs = uavs
    spec.offsets = np.ascontiguousarray(np.asarray(scenario.formation.offsets, dtype=float).T)
    spec.frame = _FRAME[scenario.formation.frame]
    spec.topology = scenario.topology._core
    g = scenario.guidance
    spec.gamma = float(g.gamma)
    spec.conversion = _CONVERSION[g.conversion]
    spec.speed_min = float(g.speed_min)
    spec.speed_max = float(g.speed_max)
    if g.leader is not None:
        spec.set_leader(g.leader.position, g.leader.velocity, list(map(float, g.leader.weights)))
    bias = (
        np.zeros((3, 0))
        if scenario.noise.bias is None
        else np.ascontiguousarray(np.asarray(scenario.noise.bias, dtype=float).T)
    )
    spec.set_noise(float(scenario.noise.position_std), float(scenario.noise.velocity_std), bias)
    K3, K4 = scenario.sync.gains()
    spec.set_sync(_SYNC[scenario.sync.mode], float(scenario.sync.c), float(scenario.sync.d), K3, K4)
    spec.plant = _PLANT[scenario.plant]
    if scenario.plant != "point_mass":
        loop = inner_loop(scenario)
        spec.servo = _core.ServoConfig(
            scenario.airframe.params, loop.trim_point._to_core(), loop.gains.K_lon,
            loop.gains.K_lat, bool(scenario.servo.saturation), bool(scenario.servo.anti_windup),
        )  # fmt: skip
        spec.linear = loop.gains._core_linear()
    spec.duration = float(scenario.duration)
    spec.dt = float(scenario.dt)
    spec.substeps = int(scenario.substeps)
    spec.record_every = int(scenario.record_every)
    spec.settle_threshold = float(scenario.settle_threshold)
    spec.max_slot_error = float(scenario.max_slot_error)
    try:
        spec.validate()
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return spec


__all__ = ["InnerLoop", "build_spec", "inner_loop"]
