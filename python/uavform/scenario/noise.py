"""The ``[noise]`` table: measurement noise (docs/synchronization.md) and the model of the
position error — white or Gauss–Markov, with a share common to every UAV (docs/sensors.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ._parse import FloatArray, as_float, as_table, check_keys, choice, rows
from ._strict import Strict
from .names import NOISE_MODEL, NOISE_MODELS, SPEC_DEFAULTS, name_of

_DEFAULTS = SPEC_DEFAULTS.noise
#: The keys of the position-error model: written only when one differs from its default,
#: so that a white-noise scenario's file and hash stay as they were.
_MODEL_KEYS = ("model", "correlation_time", "common_fraction")


@dataclass
class Noise(Strict):
    """Measurement noise: Gaussian on position (σ per axis) and optionally velocity;
    optional constant position bias per UAV (rows). The position error is ``white`` or
    ``gauss_markov`` with ``correlation_time`` τ [s]; ``common_fraction`` c ∈ [0, 1] of its
    variance is shared by every UAV (docs/sensors.md)."""

    position_std: float = 0.0
    velocity_std: float = 0.0
    bias: FloatArray | None = None
    model: str = name_of(_DEFAULTS.model)
    correlation_time: float = _DEFAULTS.correlation_time
    common_fraction: float = _DEFAULTS.common_fraction

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Noise:
        t = as_table(table, where)
        check_keys(t, {"position_std", "velocity_std", "bias", *_MODEL_KEYS}, set(), where)
        return cls(
            position_std=as_float(t.get("position_std", cls.position_std), f"{where}.position_std"),
            velocity_std=as_float(t.get("velocity_std", cls.velocity_std), f"{where}.velocity_std"),
            bias=rows(t["bias"], f"{where}.bias") if "bias" in t else None,
            model=choice(t.get("model", cls.model), f"{where}.model", NOISE_MODELS),
            correlation_time=as_float(
                t.get("correlation_time", cls.correlation_time), f"{where}.correlation_time"
            ),
            common_fraction=as_float(
                t.get("common_fraction", cls.common_fraction), f"{where}.common_fraction"
            ),
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "position_std": float(self.position_std),
            "velocity_std": float(self.velocity_std),
        }
        if self.bias is not None:
            d["bias"] = np.asarray(self.bias, dtype=float).tolist()
        model = {
            "model": self.model,
            "correlation_time": float(self.correlation_time),
            "common_fraction": float(self.common_fraction),
        }
        if model != {k: getattr(Noise, k) for k in _MODEL_KEYS}:
            d.update(model)
        return d

    def to_spec(self, spec: Any, where: str = "noise") -> None:
        bias = np.zeros((3, 0)) if self.bias is None else rows(self.bias, f"{where}.bias").T
        spec.set_noise(
            as_float(self.position_std, f"{where}.position_std"),
            as_float(self.velocity_std, f"{where}.velocity_std"),
            np.ascontiguousarray(bias),
        )
        spec.noise.model = NOISE_MODEL[choice(self.model, f"{where}.model", NOISE_MODELS)]
        spec.noise.correlation_time = as_float(self.correlation_time, f"{where}.correlation_time")
        spec.noise.common_fraction = as_float(self.common_fraction, f"{where}.common_fraction")
