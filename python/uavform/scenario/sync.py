"""The ``[sync]`` table: synchronization of the position measurements (Eqs. 27–32,
docs/synchronization.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ._parse import as_float, as_table, check_keys, choice
from ._strict import Strict
from .names import SPEC_DEFAULTS, SYNC_MODE, SYNC_MODES, name_of, sync_default_gains


@dataclass
class Sync(Strict):
    """Synchronization. ``K3``/``K4`` ``None``: the mode's default (``gains()``)."""

    mode: str = name_of(SPEC_DEFAULTS.sync_mode)
    c: float = SPEC_DEFAULTS.sync_c
    d: float = SPEC_DEFAULTS.sync_d
    K3: float | None = None
    K4: float | None = None

    def gains(self) -> tuple[float, float]:
        """(K3, K4) the run uses: the ones set, else the mode's defaults ((0, 0) when off)."""
        d3, d4 = sync_default_gains(choice(self.mode, "sync.mode", SYNC_MODES))
        if self.mode == "off":
            return (0.0, 0.0)
        return (
            d3 if self.K3 is None else float(self.K3),
            d4 if self.K4 is None else float(self.K4),
        )

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Sync:
        t = as_table(table, where)
        check_keys(t, {"mode", "c", "d", "K3", "K4"}, set(), where)
        return cls(
            mode=choice(t.get("mode", cls.mode), f"{where}.mode", SYNC_MODES),
            c=as_float(t.get("c", cls.c), f"{where}.c"),
            d=as_float(t.get("d", cls.d), f"{where}.d"),
            K3=as_float(t["K3"], f"{where}.K3") if "K3" in t else None,
            K4=as_float(t["K4"], f"{where}.K4") if "K4" in t else None,
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"mode": self.mode, "c": float(self.c), "d": float(self.d)}
        if self.K3 is not None:
            d["K3"] = float(self.K3)
        if self.K4 is not None:
            d["K4"] = float(self.K4)
        return d

    def to_spec(self, spec: Any, where: str = "sync") -> None:
        mode = choice(self.mode, f"{where}.mode", SYNC_MODES)
        k3, k4 = sync_default_gains(mode)
        # Gains set while the mode is off are passed too, so that they are checked.
        k3 = k3 if self.K3 is None else as_float(self.K3, f"{where}.K3")
        k4 = k4 if self.K4 is None else as_float(self.K4, f"{where}.K4")
        spec.set_sync(
            SYNC_MODE[mode], as_float(self.c, f"{where}.c"), as_float(self.d, f"{where}.d"), k3, k4
        )
