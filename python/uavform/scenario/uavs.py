"""The ``[[uavs]]`` array: each UAV's initial state (Table 1 of the paper, docs/scenarios.md)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ._parse import FloatArray, angle, as_float, as_table, check_keys, fail, vector
from ._strict import Strict

_KEYS = {"position", "airspeed", "flight_path_angle", "flight_path_angle_deg", "course",
         "course_deg"}  # fmt: skip


@dataclass
class UavInitial(Strict):
    """Initial state of one UAV (Table 1): position in G (north, east, up) [m], airspeed
    [m/s], flight-path angle and course [rad]; trim angle of attack, no rates/bank/sideslip."""

    position: FloatArray
    airspeed: float
    flight_path_angle: float = 0.0
    course: float = 0.0

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=np.float64)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> UavInitial:
        t = as_table(table, where)
        check_keys(t, _KEYS, {"position", "airspeed"}, where)
        return cls(
            position=vector(t["position"], f"{where}.position"),
            airspeed=as_float(t["airspeed"], f"{where}.airspeed"),
            flight_path_angle=angle(t, "flight_path_angle", where, 0.0),
            course=angle(t, "course", where, 0.0),
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "position": [float(x) for x in np.asarray(self.position).ravel()],
            "airspeed": float(self.airspeed),
            "flight_path_angle": float(self.flight_path_angle),
            "course": float(self.course),
        }

    def to_core(self, where: str) -> Any:
        u = _core.UavInit()
        u.position = vector(self.position, f"{where}.position")
        u.airspeed = as_float(self.airspeed, f"{where}.airspeed")
        u.flight_path_angle = as_float(self.flight_path_angle, f"{where}.flight_path_angle")
        u.course = as_float(self.course, f"{where}.course")
        return u


def uavs_from_list(value: Any, where: str) -> list[UavInitial]:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (list, tuple)):
        fail(where, f"expected a non-empty list of tables, got {type(value).__name__}")
    if not value:
        fail(where, "expected a non-empty list of tables, got an empty list")
    return [UavInitial.from_dict(u, f"{where}[{k}]") for k, u in enumerate(value)]


def uavs_to_spec(uavs: list[UavInitial], spec: Any, where: str) -> None:
    if not isinstance(uavs, list):
        fail(where, f"expected a list of uavform.scenario.UavInitial, got {type(uavs).__name__}")
    out = []
    for k, u in enumerate(uavs):
        if not isinstance(u, UavInitial):
            fail(f"{where}[{k}]", f"expected uavform.scenario.UavInitial, got {type(u).__name__}")
        out.append(u.to_core(f"{where}[{k}]"))
    spec.uavs = out
