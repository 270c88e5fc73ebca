"""The ``[guidance]`` table: the consensus law's gain and speed band (Eq. 2,
docs/guidance.md) and the optional ``[guidance.leader]`` virtual leader."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._parse import (
    FloatArray,
    angle,
    as_float,
    as_table,
    boolean,
    check_keys,
    choice,
    number_list,
    vector,
)
from ._strict import Strict
from .names import CONVERSION, CONVERSIONS, SPEC_DEFAULTS, name_of


@dataclass
class Leader(Strict):
    """Optional virtual leader: reference point ``position + velocity t`` pinned into the
    UAVs with ``weights[i] > 0``."""

    position: FloatArray
    velocity: FloatArray
    weights: FloatArray

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=np.float64)
        self.velocity = np.asarray(self.velocity, dtype=np.float64)
        self.weights = np.asarray(self.weights, dtype=np.float64)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Leader:
        t = as_table(table, where)
        keys = {"position", "velocity", "weights"}
        check_keys(t, keys, keys, where)
        return cls(
            vector(t["position"], f"{where}.position"),
            vector(t["velocity"], f"{where}.velocity"),
            number_list(t["weights"], f"{where}.weights"),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "position": np.asarray(self.position, dtype=float).tolist(),
            "velocity": np.asarray(self.velocity, dtype=float).tolist(),
            "weights": np.asarray(self.weights, dtype=float).tolist(),
        }

    def to_spec(self, spec: Any, where: str) -> None:
        spec.set_leader(
            vector(self.position, f"{where}.position"),
            vector(self.velocity, f"{where}.velocity"),
            number_list(self.weights, f"{where}.weights").tolist(),
        )


@dataclass
class Guidance(Strict):
    gamma: float = SPEC_DEFAULTS.gamma
    conversion: str = name_of(SPEC_DEFAULTS.conversion)
    speed_min: float = SPEC_DEFAULTS.speed_min
    speed_max: float = SPEC_DEFAULTS.speed_max
    leader: Leader | None = None
    #: Protections of the references (docs/guidance.md; the paper has none):
    #: |γ_ref| ≤ flight_path_max [rad] (None: no limit); with reference_anti_windup, V_ref and
    #: γ_ref held while the throttle or the elevator is clipped the way they ask for, χ_ref
    #: while the aileron or the rudder is, and V_ref drawn toward the airspeed after a lasting
    #: throttle clip. On by default, whatever the air; false flies the paper's references
    #: (Eq. 14), as the paper's built-in scenarios state.
    flight_path_max: float | None = None
    reference_anti_windup: bool = SPEC_DEFAULTS.reference_anti_windup

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Guidance:
        t = as_table(table, where)
        keys = {"gamma", "conversion", "speed_min", "speed_max", "leader",
                "flight_path_max", "flight_path_max_deg", "reference_anti_windup"}  # fmt: skip
        check_keys(t, keys, set(), where)
        limited = "flight_path_max" in t or "flight_path_max_deg" in t
        return cls(
            gamma=as_float(t.get("gamma", cls.gamma), f"{where}.gamma"),
            conversion=choice(
                t.get("conversion", cls.conversion), f"{where}.conversion", CONVERSIONS
            ),  # fmt: skip
            speed_min=as_float(t.get("speed_min", cls.speed_min), f"{where}.speed_min"),
            speed_max=as_float(t.get("speed_max", cls.speed_max), f"{where}.speed_max"),
            leader=Leader.from_dict(t["leader"], f"{where}.leader") if "leader" in t else None,
            flight_path_max=angle(t, "flight_path_max", where, None) if limited else None,
            reference_anti_windup=boolean(
                t.get("reference_anti_windup", cls.reference_anti_windup),
                f"{where}.reference_anti_windup",
            ),
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "gamma": float(self.gamma),
            "conversion": self.conversion,
            "speed_min": float(self.speed_min),
            "speed_max": float(self.speed_max),
        }
        if self.flight_path_max is not None:
            d["flight_path_max"] = float(self.flight_path_max)
        d["reference_anti_windup"] = boolean(
            self.reference_anti_windup, "guidance.reference_anti_windup"
        )
        if self.leader is not None:
            d["leader"] = self.leader.to_dict()
        return d

    def to_spec(self, spec: Any, where: str = "guidance") -> None:
        spec.gamma = as_float(self.gamma, f"{where}.gamma")
        spec.conversion = CONVERSION[choice(self.conversion, f"{where}.conversion", CONVERSIONS)]
        spec.speed_min = as_float(self.speed_min, f"{where}.speed_min")
        spec.speed_max = as_float(self.speed_max, f"{where}.speed_max")
        if self.flight_path_max is not None:
            spec.flight_path_max = as_float(self.flight_path_max, f"{where}.flight_path_max")
        spec.reference_anti_windup = boolean(
            self.reference_anti_windup, f"{where}.reference_anti_windup"
        )
        if self.leader is not None:
            self.leader.to_spec(spec, f"{where}.leader")
