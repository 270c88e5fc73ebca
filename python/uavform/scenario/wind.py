"""The ``[wind]`` table: a steady wind and discrete "1 − cosine" gusts
``[[wind.gusts]]`` (docs/wind.md). Still air by default."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._parse import FloatArray, as_float, as_table, check_keys, fail, vector
from ._strict import Strict
from .names import SPEC_DEFAULTS

_GUST_KEYS = {"start", "length", "amplitude"}


def _steady_default() -> FloatArray:
    return np.array(SPEC_DEFAULTS.wind.steady, dtype=np.float64)


@dataclass
class Gust(Strict):
    """A 1 − cosine gust: ``amplitude`` (3, G frame, m/s) reached at ``length`` metres of
    air-relative path after ``start`` seconds, gone after twice that (docs/wind.md)."""

    start: float
    length: float
    amplitude: FloatArray

    def __post_init__(self) -> None:
        self.amplitude = np.asarray(self.amplitude, dtype=np.float64)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Gust:
        t = as_table(table, where)
        check_keys(t, _GUST_KEYS, _GUST_KEYS, where)
        return cls(
            start=as_float(t["start"], f"{where}.start"),
            length=as_float(t["length"], f"{where}.length"),
            amplitude=vector(t["amplitude"], f"{where}.amplitude"),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "start": float(self.start),
            "length": float(self.length),
            "amplitude": np.asarray(self.amplitude, dtype=float).tolist(),
        }

    def to_core(self, where: str) -> Any:
        from .. import _core

        return _core.GustSpec(
            as_float(self.start, f"{where}.start"),
            as_float(self.length, f"{where}.length"),
            vector(self.amplitude, f"{where}.amplitude"),
        )


def _gust(g: Any, where: str) -> Gust:
    """A gust given as a Gust or as its table (a Monte Carlo variant may set either)."""
    if isinstance(g, Gust):
        return g
    if isinstance(g, Mapping):
        return Gust.from_dict(g, where)
    fail(where, f"expected uavform.scenario.Gust or a table, got {g!r}")


@dataclass
class Wind(Strict):
    """The wind: ``steady`` (3, G frame: north, east, up; m/s) and a list of gusts."""

    steady: FloatArray = field(default_factory=_steady_default)
    gusts: list[Gust] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.steady = np.asarray(self.steady, dtype=np.float64)

    @property
    def still(self) -> bool:
        """True when the air does not move (the default)."""
        try:
            steady = np.asarray(self.steady, dtype=float)
        except (TypeError, ValueError):
            return False  # not a wind at all: to_dict and to_spec name the field
        return len(self.gusts) == 0 and not np.any(steady != 0.0)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Wind:
        t = as_table(table, where)
        check_keys(t, {"steady", "gusts"}, set(), where)
        gusts = t.get("gusts", [])
        if isinstance(gusts, Mapping) or not isinstance(gusts, (list, tuple)):
            fail(f"{where}.gusts", "expected a list of tables ([[wind.gusts]])")
        return cls(
            steady=vector(t["steady"], f"{where}.steady") if "steady" in t else _steady_default(),
            gusts=[Gust.from_dict(g, f"{where}.gusts[{k}]") for k, g in enumerate(gusts)],
        )

    def is_default(self) -> bool:
        """Still air: the scenario file leaves the table out (and keeps its hash)."""
        return self.still

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"steady": vector(self.steady, "wind.steady").tolist()}
        if self.gusts:
            d["gusts"] = [_gust(g, f"wind.gusts[{k}]").to_dict() for k, g in enumerate(self.gusts)]
        return d

    def to_spec(self, spec: Any, where: str = "wind") -> None:
        if not isinstance(self.gusts, (list, tuple)):
            fail(f"{where}.gusts", f"expected a list of Gust, got {type(self.gusts).__name__}")
        gusts = [_gust(g, f"{where}.gusts[{k}]").to_core(f"{where}.gusts[{k}]")
                 for k, g in enumerate(self.gusts)]  # fmt: skip
        spec.wind.steady = vector(self.steady, f"{where}.steady")
        spec.wind.gusts = gusts
