"""The ``[noise]`` table: measurement noise (docs/synchronization.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._parse import FloatArray, as_float, as_table, check_keys, rows


@dataclass
class Noise:
    """Measurement noise: white Gaussian on position (σ per axis) and optionally velocity;
    optional constant position bias per UAV (rows)."""

    position_std: float = 0.0
    velocity_std: float = 0.0
    bias: FloatArray | None = None

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Noise:
        t = as_table(table, where)
        check_keys(t, {"position_std", "velocity_std", "bias"}, set(), where)
        return cls(
            position_std=as_float(t.get("position_std", cls.position_std), f"{where}.position_std"),
            velocity_std=as_float(t.get("velocity_std", cls.velocity_std), f"{where}.velocity_std"),
            bias=rows(t["bias"], f"{where}.bias") if "bias" in t else None,
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "position_std": float(self.position_std),
            "velocity_std": float(self.velocity_std),
        }
        if self.bias is not None:
            d["bias"] = np.asarray(self.bias, dtype=float).tolist()
        return d

    def to_spec(self, spec: Any, where: str = "noise") -> None:
        bias = np.zeros((3, 0)) if self.bias is None else rows(self.bias, f"{where}.bias").T
        spec.set_noise(
            as_float(self.position_std, f"{where}.position_std"),
            as_float(self.velocity_std, f"{where}.velocity_std"),
            np.ascontiguousarray(bias),
        )
