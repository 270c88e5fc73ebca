"""The ``[servo]`` table: how the inner loop is designed (docs/inner_loop.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ._parse import FloatArray, as_table, boolean, check_keys, choice, fail, poles, rows
from ._strict import Strict
from .names import SERVO_DEFAULTS, SERVO_GIVEN, SERVO_METHOD, SERVO_METHOD_DEFAULT, SERVO_METHODS

#: Matrix fields and the shape each must have (8 augmented states, 2 inputs per channel).
MATRICES: dict[str, tuple[int, int]] = {
    "Q_lon": (8, 8), "R_lon": (2, 2), "Q_lat": (8, 8), "R_lat": (2, 2),
    "K_lon": (2, 8), "K_lat": (2, 8),
}  # fmt: skip
_POLES = ("poles_lon", "poles_lat")


@dataclass
class ServoSpec(Strict):
    """Inner-loop design: pole placement (``poles_*`` None: the defaults of
    docs/inner_loop.md) or LQR (``Q_*``/``R_*`` None: identity); or explicit gains
    ``K_lon``/``K_lat`` (2×8)."""

    method: str = SERVO_METHOD_DEFAULT
    poles_lon: list[complex] | None = None
    poles_lat: list[complex] | None = None
    Q_lon: FloatArray | None = None
    R_lon: FloatArray | None = None
    Q_lat: FloatArray | None = None
    R_lat: FloatArray | None = None
    K_lon: FloatArray | None = None
    K_lat: FloatArray | None = None
    saturation: bool = SERVO_DEFAULTS.saturation
    anti_windup: bool = SERVO_DEFAULTS.anti_windup

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> ServoSpec:
        t = as_table(table, where)
        check_keys(t, {"method", "saturation", "anti_windup", *_POLES, *MATRICES}, set(), where)
        sv = cls(
            method=choice(t.get("method", cls.method), f"{where}.method", SERVO_METHODS),
            saturation=boolean(t.get("saturation", cls.saturation), f"{where}.saturation"),
            anti_windup=boolean(t.get("anti_windup", cls.anti_windup), f"{where}.anti_windup"),
        )
        for key in _POLES:
            if key in t:
                setattr(sv, key, poles(t[key], f"{where}.{key}"))
        for key, (r, c) in MATRICES.items():
            if key in t:
                setattr(sv, key, rows(t[key], f"{where}.{key}", c, r))
        sv.check_gains(where)
        return sv

    def check_gains(self, where: str = "servo") -> None:
        """Explicit gains come in pairs (a shape rule of the design, not a range), and
        replace the design: poles or LQR weights given with them could only be a mistake."""
        if (self.K_lon is None) != (self.K_lat is None):
            fail(f"{where}.K_lon", "give both K_lon and K_lat, or neither")
        if self.K_lon is not None:
            for key in (*_POLES, *(k for k in MATRICES if not k.startswith("K_"))):
                if getattr(self, key) is not None:
                    fail(
                        f"{where}.{key}",
                        "not used with explicit K_lon and K_lat, which are flown as given: "
                        f"remove K_lon and K_lat to design the inner loop with {key}, or "
                        f"remove {key}",
                    )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "method": self.method,
            "saturation": bool(self.saturation),
            "anti_windup": bool(self.anti_windup),
        }
        for key in _POLES:
            val = getattr(self, key)
            if val is not None:
                d[key] = [[float(complex(p).real), float(complex(p).imag)] for p in val]
        for key in MATRICES:
            val = getattr(self, key)
            if val is not None:
                d[key] = np.asarray(val, dtype=float).tolist()
        return d

    def check(self, where: str = "servo") -> None:
        """Types and shapes of the fields as set from Python."""
        choice(self.method, f"{where}.method", SERVO_METHODS)
        boolean(self.saturation, f"{where}.saturation")
        boolean(self.anti_windup, f"{where}.anti_windup")
        for key in _POLES:
            val = getattr(self, key)
            if val is not None:
                poles(val, f"{where}.{key}")
        for key, (r, c) in MATRICES.items():
            val = getattr(self, key)
            if val is not None:
                rows(val, f"{where}.{key}", c, r)
        self.check_gains(where)

    def design_request(self) -> Any:
        """The C++ design request (``ServoDesignSpec``) of the fields as :meth:`check`
        accepts them: explicit gains if given, else the method's own fields (a field left
        None takes the C++ default: the default poles, identity weights)."""
        r = _core.ServoDesignSpec()
        if self.K_lon is not None:
            r.method = SERVO_GIVEN
            r.K_lon = rows(self.K_lon, "servo.K_lon", 8, 2)
            r.K_lat = rows(self.K_lat, "servo.K_lat", 8, 2)
            return r
        r.method = SERVO_METHOD[self.method]
        if self.method == "place":
            for key in _POLES:
                val = getattr(self, key)
                if val is not None:
                    setattr(r, key, np.asarray(poles(val, f"servo.{key}"), dtype=np.complex128))
            return r
        for key in ("Q_lon", "R_lon", "Q_lat", "R_lat"):
            val = getattr(self, key)
            if val is not None:
                n, m = MATRICES[key]
                setattr(r, key, rows(val, f"servo.{key}", m, n))
        return r
