"""The ``[[events]]`` array: scheduled changes of a mission (docs/network.md).

Each event has a ``time`` [s] (applied at the first control step at or after it) and a
``kind`` with its own keys:

* ``link_down`` / ``link_up``: ``edges``, a list of ``[j, i]`` as in ``topology.edges``;
* ``uav_lost``: ``uav`` (0-based); it stops transmitting and leaves the metrics;
* ``set_offsets``: ``offsets`` (one row per UAV) and ``transition`` [s] (0: at once);
* ``set_gamma``: ``gamma``.

A key of another kind is an error. Times in order, UAVs and edges that exist and a UAV lost
only once are checked by the C++ library (``events[3].time``, ``events[2].edges[0]``).
An event after which the UAVs still in the formation have no spanning tree is a finding
of :func:`uavform.check` (``no_spanning_tree``, its path ``events[k]``), replayed by the
C++ library next to its event code (``cut_off_after_events``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ._parse import FloatArray, as_float, as_table, check_keys, choice, fail, integer, rows
from ._strict import Strict
from .comm import edge

#: Name → C++ enum value of the event kinds.
EVENT_KIND: dict[str, Any] = dict(_core.EventKind.__members__)
EVENT_KINDS = tuple(EVENT_KIND)
#: Per kind: its required keys and its optional keys (besides time and kind).
KIND_KEYS: dict[str, tuple[set[str], set[str]]] = {
    "link_down": ({"edges"}, set()),
    "link_up": ({"edges"}, set()),
    "uav_lost": ({"uav"}, set()),
    "set_offsets": ({"offsets"}, {"transition"}),
    "set_gamma": ({"gamma"}, set()),
}
_OPTIONAL = ("edges", "uav", "offsets", "transition", "gamma")


def _edges(value: Any, where: str) -> list[tuple[int, int]]:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not isinstance(value, (list, tuple)):
        fail(where, "expected a list of [j, i] (UAV i hears UAV j)")
    return [edge(e, f"{where}[{k}]") for k, e in enumerate(value)]


@dataclass(eq=False)
class Event(Strict):
    """One scheduled event; the fields other than ``time`` and ``kind`` are None unless
    the kind uses them (``offsets``: one row per UAV). Equal when their tables are."""

    time: float
    kind: str
    edges: list[tuple[int, int]] | None = None
    uav: int | None = None
    offsets: FloatArray | None = None
    transition: float | None = None
    gamma: float | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Event):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]  # mutable

    def _check_fields(self, where: str) -> str:
        kind = choice(self.kind, f"{where}.kind", EVENT_KINDS)
        required, optional = KIND_KEYS[kind]
        for name in _OPTIONAL:
            value = getattr(self, name)
            if value is None and name in required:
                fail(f"{where}.{name}", f"missing key (kind {kind} needs it)")
            if value is not None and name not in required | optional:
                keys = ", ".join(sorted({"time", "kind", *required, *optional}))
                fail(f"{where}.{name}", f"not a key of kind {kind} (its keys: {keys})")
        return kind

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Event:
        t = as_table(table, where)
        check_keys(t, {"time", "kind", *_OPTIONAL}, {"time", "kind"}, where)
        kind = choice(t["kind"], f"{where}.kind", EVENT_KINDS)
        required, optional = KIND_KEYS[kind]
        for name in _OPTIONAL:
            if name in t and name not in required | optional:
                keys = ", ".join(sorted({"time", "kind", *required, *optional}))
                fail(f"{where}.{name}", f"not a key of kind {kind} (its keys: {keys})")
        check_keys(t, {"time", "kind", *required, *optional}, {"time", "kind", *required}, where)
        return cls(
            time=as_float(t["time"], f"{where}.time"),
            kind=kind,
            edges=_edges(t["edges"], f"{where}.edges") if "edges" in t else None,
            uav=integer(t["uav"], f"{where}.uav") if "uav" in t else None,
            offsets=rows(t["offsets"], f"{where}.offsets") if "offsets" in t else None,
            transition=as_float(t["transition"], f"{where}.transition")
            if "transition" in t
            else None,
            gamma=as_float(t["gamma"], f"{where}.gamma") if "gamma" in t else None,
        )

    def to_dict(self) -> dict[str, Any]:
        """The event's keys; a field of another kind set from Python is written too, so
        that reading the result back names it."""
        d: dict[str, Any] = {"time": float(self.time), "kind": self.kind}
        if self.edges is not None:
            d["edges"] = [[int(j), int(i)] for j, i in self.edges]
        if self.uav is not None:
            d["uav"] = int(self.uav)
        if self.offsets is not None:
            d["offsets"] = np.asarray(self.offsets, dtype=float).tolist()
        if self.transition is not None:
            d["transition"] = float(self.transition)
        if self.gamma is not None:
            d["gamma"] = float(self.gamma)
        return d

    def to_spec(self, where: str) -> Any:
        kind = self._check_fields(where)
        e = _core.EventSpec()
        e.time = as_float(self.time, f"{where}.time")
        e.kind = EVENT_KIND[kind]
        if self.edges is not None:
            e.edges = _edges(self.edges, f"{where}.edges")
        if self.uav is not None:
            e.uav = integer(self.uav, f"{where}.uav")
        if self.offsets is not None:
            e.offsets = np.ascontiguousarray(rows(self.offsets, f"{where}.offsets").T)
        if self.transition is not None:
            e.transition = as_float(self.transition, f"{where}.transition")
        if self.gamma is not None:
            e.gamma = as_float(self.gamma, f"{where}.gamma")
        return e


def _blend(tau: Any) -> Any:
    """The quintic blend of a ``set_offsets`` transition (docs/network.md)."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10.0 - 15.0 * tau + 6.0 * tau**2)


def slot_offsets(scenario: Any, times: Any) -> FloatArray:
    """The slot offsets in force at ``times`` (k, n, 3), in the frame of
    ``formation.frame``, blended through each ``set_offsets`` transition from the step it
    applies at (the first at or after its time; one during a transition starts from the
    offsets of that moment), as the guidance blends them (docs/network.md)."""
    times = np.atleast_1d(np.asarray(times, dtype=float))
    base = np.asarray(scenario.formation.offsets, dtype=float)
    s = np.broadcast_to(base, (times.size, *base.shape)).copy()
    dt = float(scenario.dt)
    current = base  # the blend's start s⁰
    start = -math.inf
    target, length = current, 0.0
    for e in scenario.events:
        if e.kind != "set_offsets":
            continue
        te = math.ceil(float(e.time) / dt - 1e-9) * dt
        # s⁰ of this event: the previous blend at t_e.
        tau = 1.0 if length == 0.0 else (te - start) / length
        current = current + float(_blend(np.asarray(tau))) * (target - current)
        start, target, length = te, np.asarray(e.offsets, dtype=float), float(e.transition or 0.0)
        after = times >= te - 1e-9
        if length == 0.0:
            s[after] = target
        else:
            sig = _blend((times[after] - te) / length)[:, None, None]
            s[after] = current + sig * (target - current)
    return s


__all__ = ["EVENT_KINDS", "Event", "slot_offsets"]
