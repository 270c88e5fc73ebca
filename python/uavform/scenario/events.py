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
of :func:`uavform.check` (``no_spanning_tree``, its path ``events[k]``), replayed by
:func:`cut_off_after_events`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _core
from ..topology import Topology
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


# ---------------------------------------------------------------- the graph left behind
def reached(edges: Iterable[tuple[int, int]], sources: Iterable[int]) -> set[int]:
    """The UAVs that hear ``sources``, directly or through others (edge j → i), and the
    sources themselves."""
    out: dict[int, list[int]] = {}
    for j, i in edges:
        out.setdefault(j, []).append(i)
    seen = set(sources)
    todo = list(seen)
    while todo:
        for i in out.get(todo.pop(), []):
            if i not in seen:
                seen.add(i)
                todo.append(i)
    return seen


def cut_off_after_events(
    topology: Topology, events: Sequence[Event], pinned: Sequence[int] = ()
) -> list[tuple[int, list[int]]]:
    """Per event after which the UAVs still in the formation have no directed spanning
    tree: (index of the event, the UAVs cut off from the root). The root is the one of the
    original topology's spanning-tree roots still in the formation that reaches the most
    UAVs (when all are lost: the remaining UAV that does), so that a graph without a spanning
    tree always has UAVs cut off, even when its surviving roots no longer hear each other and
    reach everyone only together. With a virtual leader pinned into the UAVs ``pinned``, the
    leader is the root: cut off are the UAVs that hear none of the pinned UAVs still flying.
    Reported once per change."""
    n = topology.n
    all_edges = {(j, i) for j, i, _ in topology.edges}
    live, active = set(all_edges), set(range(n))
    roots = topology.spanning_tree_roots()
    out: list[tuple[int, list[int]]] = []
    previous: list[int] = []
    for k, e in enumerate(events):
        if e.kind in ("link_down", "link_up") and e.edges is not None:
            pairs = {(int(j), int(i)) for j, i in e.edges} & all_edges
            live = live - pairs if e.kind == "link_down" else live | pairs
        elif e.kind == "uav_lost" and e.uav is not None:
            active.discard(int(e.uav))
        else:
            continue
        edges = {(j, i) for j, i in live if j in active and i in active}
        order = sorted(active)
        index = {u: q for q, u in enumerate(order)}
        if not order:
            continue
        cut: list[int] = []
        if pinned:
            cut = sorted(active - reached(edges, [p for p in pinned if p in active]))
        else:
            sub = Topology.from_edges(len(order), [(index[j], index[i]) for j, i in sorted(edges)])
            if not sub.has_spanning_tree():
                src = [r for r in roots if r in active] or order
                reach = max((reached(edges, [u]) for u in src), key=len)
                cut = sorted(active - reach)
        if cut and cut != previous:
            out.append((k, cut))
        previous = cut
    return out


__all__ = ["EVENT_KINDS", "Event", "cut_off_after_events", "reached"]
