"""The ``[avoidance]`` table: repulsion between UAVs closer than a radius
(docs/missions.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ._parse import as_float, as_table, check_keys
from ._strict import Strict


@dataclass
class Avoidance(Strict):
    """Every UAV adds ``gain`` · Σ (R − d)/d · (ρ_i − ρ_j)/d over the UAVs closer than
    ``radius`` R [m] (measured positions, those in radio range). ``radius = 0``: off."""

    radius: float = 0.0
    gain: float = 0.0

    def is_default(self) -> bool:
        return float(self.radius) == 0.0 and float(self.gain) == 0.0

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Avoidance:
        t = as_table(table, where)
        check_keys(t, {"radius", "gain"}, set(), where)
        return cls(
            radius=as_float(t.get("radius", 0.0), f"{where}.radius"),
            gain=as_float(t.get("gain", 0.0), f"{where}.gain"),
        )

    def to_dict(self) -> dict[str, Any]:
        return {"radius": float(self.radius), "gain": float(self.gain)}

    def to_spec(self, spec: Any, where: str = "avoidance") -> None:
        a = spec.avoidance
        a.radius = as_float(self.radius, f"{where}.radius")
        a.gain = as_float(self.gain, f"{where}.gain")
        spec.avoidance = a
