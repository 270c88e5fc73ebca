"""The ``[guidance]`` table: the consensus law's gain and speed band (Eq. 2,
docs/guidance.md) and the optional ``[guidance.leader]`` virtual leader."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _core
from ._parse import (
    FloatArray,
    angle,
    as_float,
    as_table,
    boolean,
    check_keys,
    choice,
    fail,
    number_list,
    vector,
)
from ._strict import Strict
from .comm import number_or_inf
from .names import CONVERSION, CONVERSIONS, SPEC_DEFAULTS, name_of


def _limit(table: Mapping[str, Any], key: str, where: str) -> float:
    """An angle limit: ``key`` [rad] or ``key_deg`` [deg], or ``inf`` for none."""
    for k in (key, f"{key}_deg"):
        if isinstance(table.get(k), float) and math.isinf(table[k]):
            if key in table and f"{key}_deg" in table:
                fail(f"{where}.{key}", f"give {key} or {key}_deg, not both")
            return number_or_inf(table[k], f"{where}.{k}")
    return angle(table, key, where, None)


#: The keys of each kind of leader segment (docs/missions.md); a turn's ``rate`` may also be
#: given as ``rate_deg`` [deg/s].
SEGMENT_KEYS: dict[str, tuple[str, ...]] = {
    "straight": ("duration",),
    "turn": ("rate", "duration"),
    "climb": ("rate", "duration"),
    "speed": ("target", "accel"),
}
SEGMENT_KIND: dict[str, Any] = dict(_core.SegmentKind.__members__)
FEEDFORWARDS = ("none", "full")
#: The autopilot's limits a scenario with a leader trajectory (a mission) flies with unless
#: it sets its own (docs/missions.md): bank and flight-path angle [deg].
MISSION_BANK_MAX_DEG = 30.0
MISSION_FLIGHT_PATH_MAX_DEG = 10.0


@dataclass
class Segment(Strict):
    """One segment of the leader's planned path (docs/missions.md): ``straight``
    (``duration`` [s]), ``turn`` (``rate`` [rad/s], + to the right, ``duration``), ``climb``
    (``rate``: the mean climb [m/s] over ``duration``; the climb rate rises from and returns
    to that at the segment's start as 1 − cos), ``speed`` (``target`` horizontal speed [m/s],
    reached at ``accel`` [m/s²])."""

    kind: str
    duration: float | None = None
    rate: float | None = None
    target: float | None = None
    accel: float | None = None

    def _keys(self, where: str) -> tuple[str, ...]:
        kind = choice(self.kind, f"{where}.kind", tuple(SEGMENT_KEYS))
        keys = SEGMENT_KEYS[kind]
        for key in ("duration", "rate", "target", "accel"):
            value = getattr(self, key)
            if key in keys and value is None:
                fail(f"{where}.{key}", f"missing key (a {kind} segment has {', '.join(keys)})")
            if key not in keys and value is not None:
                fail(f"{where}.{key}", f"not a key of a {kind} segment ({', '.join(keys)})")
        return keys

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Segment:
        t = as_table(table, where)
        kind = choice(t.get("kind"), f"{where}.kind", tuple(SEGMENT_KEYS)) if "kind" in t else None
        if kind is None:
            fail(f"{where}.kind", f"missing key (one of {', '.join(SEGMENT_KEYS)})")
        keys = set(SEGMENT_KEYS[kind])
        allowed = {"kind", *keys} | ({"rate_deg"} if kind == "turn" else set())
        required = {"kind", *keys} - ({"rate"} if kind == "turn" else set())
        check_keys(t, allowed, required, where)
        values: dict[str, float] = {}
        for key in keys:
            if key == "rate" and kind == "turn":
                values[key] = angle(t, "rate", where, None)
            else:
                values[key] = as_float(t[key], f"{where}.{key}")
        return cls(kind, **values)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind}
        for key in SEGMENT_KEYS.get(self.kind, ()):
            d[key] = float(getattr(self, key))
        return d

    def to_spec(self, where: str) -> Any:
        keys = self._keys(where)
        seg = _core.LeaderSegment()
        seg.kind = SEGMENT_KIND[self.kind]
        for key in keys:
            setattr(seg, key, as_float(getattr(self, key), f"{where}.{key}"))
        return seg


@dataclass
class Leader(Strict):
    """Optional virtual leader: reference point flown from ``position`` at ``velocity``,
    along ``trajectory`` (a list of :class:`Segment`; empty: a straight line), pinned into
    the UAVs with ``weights[i] > 0``. ``feedforward = "full"``: every UAV adds its slot's
    planned acceleration (docs/missions.md)."""

    position: FloatArray
    velocity: FloatArray
    weights: FloatArray
    trajectory: list[Segment] = field(default_factory=list)
    feedforward: str = "none"

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=np.float64)
        self.velocity = np.asarray(self.velocity, dtype=np.float64)
        self.weights = np.asarray(self.weights, dtype=np.float64)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Leader:
        t = as_table(table, where)
        keys = {"position", "velocity", "weights"}
        check_keys(t, keys | {"trajectory", "feedforward"}, keys, where)
        raw = t.get("trajectory", [])
        if not isinstance(raw, list):
            fail(f"{where}.trajectory", "expected an array of tables [[...trajectory]]")
        return cls(
            vector(t["position"], f"{where}.position"),
            vector(t["velocity"], f"{where}.velocity"),
            number_list(t["weights"], f"{where}.weights"),
            [Segment.from_dict(x, f"{where}.trajectory[{k}]") for k, x in enumerate(raw)],
            choice(t.get("feedforward", "none"), f"{where}.feedforward", FEEDFORWARDS),
        )

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "position": np.asarray(self.position, dtype=float).tolist(),
            "velocity": np.asarray(self.velocity, dtype=float).tolist(),
            "weights": np.asarray(self.weights, dtype=float).tolist(),
        }
        # Left out when at their defaults, so that a scenario without them keeps its hash.
        if self.trajectory:
            d["trajectory"] = [g.to_dict() for g in self.trajectory]
        if self.feedforward != "none":
            d["feedforward"] = self.feedforward
        return d

    def _segments(self, where: str) -> list[Any]:
        if not isinstance(self.trajectory, list):
            fail(f"{where}.trajectory", "expected a list of uavform.scenario.Segment")
        out = []
        for k, g in enumerate(self.trajectory):
            if not isinstance(g, Segment):
                fail(f"{where}.trajectory[{k}]", f"expected uavform.scenario.Segment, got {g!r}")
            out.append(g.to_spec(f"{where}.trajectory[{k}]"))
        return out

    def to_spec(self, spec: Any, where: str) -> None:
        spec.set_leader(
            vector(self.position, f"{where}.position"),
            vector(self.velocity, f"{where}.velocity"),
            number_list(self.weights, f"{where}.weights").tolist(),
            self._segments(where),
            choice(self.feedforward, f"{where}.feedforward", FEEDFORWARDS) == "full",
        )

    def path(self, t: Any) -> dict[str, Any]:
        """The leader at the times ``t`` [s] (docs/missions.md): ``position``,
        ``velocity``, ``acceleration`` (N, 3) in G, ``course`` and ``course_rate`` (N)."""
        where = "guidance.leader"
        try:
            p = _core.LeaderPath(
                vector(self.position, f"{where}.position"),
                vector(self.velocity, f"{where}.velocity"),
                self._segments(where),
            )
        except ValueError as exc:
            fail(f"{where}.{str(exc).split(': ', 1)[0]}", str(exc).split(": ", 1)[-1])
        tt = np.atleast_1d(np.asarray(t, dtype=np.float64))
        return {k: np.asarray(v) for k, v in p.at(tt).items()}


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
    #: The bank an autopilot allows [rad] (None: no limit): the guidance's horizontal
    #: acceleration across the velocity is held within g tan(bank_max). A scenario whose
    #: leader has a trajectory flies with MISSION_BANK_MAX_DEG and
    #: MISSION_FLIGHT_PATH_MAX_DEG unless it sets its own (``inf``: none).
    bank_max: float | None = None

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Guidance:
        t = as_table(table, where)
        keys = {"gamma", "conversion", "speed_min", "speed_max", "leader",
                "flight_path_max", "flight_path_max_deg", "reference_anti_windup",
                "bank_max", "bank_max_deg"}  # fmt: skip
        check_keys(t, keys, set(), where)
        limited = "flight_path_max" in t or "flight_path_max_deg" in t
        banked = "bank_max" in t or "bank_max_deg" in t
        return cls(
            gamma=as_float(t.get("gamma", cls.gamma), f"{where}.gamma"),
            conversion=choice(
                t.get("conversion", cls.conversion), f"{where}.conversion", CONVERSIONS
            ),  # fmt: skip
            speed_min=as_float(t.get("speed_min", cls.speed_min), f"{where}.speed_min"),
            speed_max=as_float(t.get("speed_max", cls.speed_max), f"{where}.speed_max"),
            leader=Leader.from_dict(t["leader"], f"{where}.leader") if "leader" in t else None,
            flight_path_max=_limit(t, "flight_path_max", where) if limited else None,
            bank_max=_limit(t, "bank_max", where) if banked else None,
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
        if self.bank_max is not None:
            d["bank_max"] = float(self.bank_max)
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
        mission = self.leader is not None and bool(self.leader.trajectory)
        if self.flight_path_max is not None:
            spec.flight_path_max = number_or_inf(self.flight_path_max, f"{where}.flight_path_max")
        elif mission:
            spec.flight_path_max = math.radians(MISSION_FLIGHT_PATH_MAX_DEG)
        if self.bank_max is not None:
            spec.bank_max = number_or_inf(self.bank_max, f"{where}.bank_max")
        elif mission:
            spec.bank_max = math.radians(MISSION_BANK_MAX_DEG)
        spec.reference_anti_windup = boolean(
            self.reference_anti_windup, f"{where}.reference_anti_windup"
        )
        if self.leader is not None:
            self.leader.to_spec(spec, f"{where}.leader")
