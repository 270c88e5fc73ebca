"""The one table of the scenario's enum names and the defaults of its fields.

The names are the C++ enums' names as the binding exports them, so the TOML parser, the spec
builder and the C++ library cannot disagree. The defaults of every field the C++
``ScenarioSpec`` holds are that struct's defaults; the few fields it does not hold (the trim
the inner loop is designed at, the servo design method and switches) are those of its
``InnerLoopSpec``, the request the inner loop is designed from.
"""

from __future__ import annotations

from typing import Any

from .. import _core

#: Name → C++ enum value, per enum field of a scenario.
PLANT: dict[str, Any] = dict(_core.SimPlant.__members__)
CONVERSION: dict[str, Any] = dict(_core.Conversion.__members__)
SYNC_MODE: dict[str, Any] = dict(_core.SyncMode.__members__)
FRAME: dict[str, Any] = dict(_core.FormationFrame.__members__)
NOISE_MODEL: dict[str, Any] = dict(_core.NoiseModel.__members__)
TURBULENCE_MODEL: dict[str, Any] = dict(_core.TurbulenceModel.__members__)
TURBULENCE_INTENSITY: dict[str, Any] = dict(_core.TurbulenceIntensity.__members__)
TURBULENCE_CORRELATION: dict[str, Any] = dict(_core.TurbulenceCorrelation.__members__)
#: Inner-loop design methods of the ``[servo]`` table (docs/inner_loop.md); explicit gains
#: need no method (the request's method is then ``SERVO_GIVEN``).
SERVO_METHOD: dict[str, Any] = {
    k: v for k, v in _core.ServoMethod.__members__.items() if k != "given"
}
SERVO_GIVEN: Any = _core.ServoMethod.given

PLANTS = tuple(PLANT)
CONVERSIONS = tuple(CONVERSION)
SYNC_MODES = tuple(SYNC_MODE)
FRAMES = tuple(FRAME)
NOISE_MODELS = tuple(NOISE_MODEL)
TURBULENCE_MODELS = tuple(TURBULENCE_MODEL)
TURBULENCE_INTENSITIES = tuple(TURBULENCE_INTENSITY)
TURBULENCE_CORRELATIONS = tuple(TURBULENCE_CORRELATION)
SERVO_METHODS = tuple(SERVO_METHOD)

#: The C++ defaults, read once.
SPEC_DEFAULTS = _core.ScenarioSpec()
#: The inner loop's: trim, design method, saturation and anti-windup.
SERVO_DEFAULTS = SPEC_DEFAULTS.inner_loop

TRIM_AIRSPEED = float(SERVO_DEFAULTS.trim_airspeed)  # m/s
TRIM_ALTITUDE = float(SERVO_DEFAULTS.trim_altitude)  # m
SERVO_METHOD_DEFAULT = str(SERVO_DEFAULTS.design.method.name)
AIRFRAME_DEFAULT = "paper_uav"


def sync_default_gains(mode: str) -> tuple[float, float]:
    """(K3, K4) a scenario uses in sync mode ``mode`` when it does not set them."""
    k3, k4 = _core.sync_default_gains(SYNC_MODE[mode])
    return (float(k3), float(k4))


#: Sync gains used when the scenario does not set K3, K4 (docs/synchronization.md).
SYNC_DEFAULT_GAINS = {m: sync_default_gains(m) for m in SYNC_MODES if m != "off"}


def name_of(value: Any) -> str:
    """The table name of a C++ enum value."""
    return str(value.name)


__all__ = [
    "CONVERSION", "CONVERSIONS", "FRAME", "FRAMES", "NOISE_MODEL", "NOISE_MODELS", "PLANT",
    "PLANTS", "SERVO_GIVEN", "SERVO_METHOD", "SERVO_METHODS", "SYNC_DEFAULT_GAINS", "SYNC_MODE",
    "SYNC_MODES",
    "TURBULENCE_CORRELATION", "TURBULENCE_CORRELATIONS", "TURBULENCE_INTENSITIES",
    "TURBULENCE_INTENSITY", "TURBULENCE_MODEL", "TURBULENCE_MODELS", "name_of",
    "sync_default_gains",
]  # fmt: skip
