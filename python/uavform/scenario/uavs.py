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

    def __deepcopy__(self, memo: dict[int, Any]) -> UavInitial:
        out = self.copied()
        memo[id(self)] = out
        return out

    def copied(self) -> UavInitial:
        """A copy of its own: the fields are a position array and numbers, copied directly
        without the generic deep copy's bookkeeping (a scenario of 100,000 UAVs is copied for
        every result)."""
        out = UavInitial.__new__(UavInitial)
        fields = out.__dict__
        fields.update(self.__dict__)
        fields["position"] = np.array(self.position, dtype=np.float64, copy=True)
        return out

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


def _plain(uavs: list[Any]) -> tuple[FloatArray, FloatArray] | None:
    """(positions (n, 3), [airspeed, flight path, course] (n, 3)) when every UAV is a
    UavInitial of finite numbers, checked at once; None otherwise (the UAV-by-UAV path then
    names the offending field)."""
    if not all(type(u) is UavInitial for u in uavs):
        return None
    try:
        pos = np.array([u.position for u in uavs], dtype=np.float64)
        rest = np.array([(u.airspeed, u.flight_path_angle, u.course) for u in uavs],
                        dtype=np.float64)  # fmt: skip
    except (TypeError, ValueError, OverflowError):
        return None
    if pos.shape != (len(uavs), 3) or not (np.isfinite(pos).all() and np.isfinite(rest).all()):
        return None
    # Numbers only (a bool or a string that numpy would convert is the slow path's error),
    # judged by the few types present rather than UAV by UAV.
    kinds = {type(x) for u in uavs for x in (u.airspeed, u.flight_path_angle, u.course)}
    if not all(_is_number_type(t) for t in kinds):
        return None
    if {u.position.dtype for u in uavs} != {np.dtype(np.float64)}:
        return None
    return pos, rest


def _is_number_type(t: type) -> bool:
    return t is not bool and issubclass(t, (int, float, np.integer, np.floating))


def uavs_to_spec(uavs: list[UavInitial], spec: Any, where: str) -> None:
    if not isinstance(uavs, list):
        fail(where, f"expected a list of uavform.scenario.UavInitial, got {type(uavs).__name__}")
    plain = _plain(uavs)
    out = []
    if plain is not None:
        pos, rest = plain
        for k in range(len(uavs)):
            init = _core.UavInit()
            init.position = pos[k]
            init.airspeed, init.flight_path_angle, init.course = rest[k]
            out.append(init)
        spec.uavs = out
        return
    for k, u in enumerate(uavs):
        if not isinstance(u, UavInitial):
            fail(f"{where}[{k}]", f"expected uavform.scenario.UavInitial, got {type(u).__name__}")
        out.append(u.to_core(f"{where}[{k}]"))
    spec.uavs = out
