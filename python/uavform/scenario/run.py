"""The run settings: the scenario file's top-level keys (plant, trim, step, length,
recording, thresholds; docs/scenarios.md and docs/metrics.md)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ._parse import as_float, choice, integer
from .names import PLANT, PLANTS, SPEC_DEFAULTS, TRIM_AIRSPEED, TRIM_ALTITUDE, name_of

#: Number-valued run settings and their defaults.
FLOATS: dict[str, float] = {
    "trim_airspeed": TRIM_AIRSPEED,
    "trim_altitude": TRIM_ALTITUDE,
    "duration": SPEC_DEFAULTS.duration,
    "dt": SPEC_DEFAULTS.dt,
    "settle_threshold": SPEC_DEFAULTS.settle_threshold,
    "max_slot_error": SPEC_DEFAULTS.max_slot_error,
}
#: Integer-valued run settings and their defaults.
INTS: dict[str, int] = {"record_every": SPEC_DEFAULTS.record_every,
                        "substeps": SPEC_DEFAULTS.substeps}  # fmt: skip
PLANT_DEFAULT = name_of(SPEC_DEFAULTS.plant)
KEYS = {"plant", *FLOATS, *INTS}
#: The settings the C++ spec holds (the trim is the inner loop's, docs/inner_loop.md).
_SPEC_FLOATS = ("duration", "dt", "settle_threshold", "max_slot_error")


def run_from_dict(t: Mapping[str, Any], where: str) -> dict[str, Any]:
    """The run settings of the top-level table ``t`` (keys already checked)."""
    out: dict[str, Any] = {"plant": choice(t.get("plant", PLANT_DEFAULT), f"{where}.plant", PLANTS)}
    for key, default in FLOATS.items():
        out[key] = as_float(t.get(key, default), f"{where}.{key}")
    for key, idefault in INTS.items():
        out[key] = integer(t.get(key, idefault), f"{where}.{key}")
    return out


#: The order the settings are written in.
ORDER = ("plant", "trim_airspeed", "trim_altitude", "duration", "dt", "record_every", "substeps",
         "settle_threshold", "max_slot_error")  # fmt: skip


def run_to_dict(sc: Any) -> dict[str, Any]:
    return {key: float(getattr(sc, key)) if key in FLOATS else getattr(sc, key) for key in ORDER}


def run_to_spec(sc: Any, spec: Any) -> None:
    spec.plant = PLANT[choice(sc.plant, "plant", PLANTS)]
    for key in _SPEC_FLOATS:
        setattr(spec, key, as_float(getattr(sc, key), key))
    for key in INTS:
        setattr(spec, key, integer(getattr(sc, key), key))
    for key in ("trim_airspeed", "trim_altitude"):  # checked by the trim (docs/inner_loop.md)
        as_float(getattr(sc, key), key)
