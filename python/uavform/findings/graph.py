"""Findings of the graph and the radio: no directed spanning tree (at the start or after an
event), neighbours that follow a lost UAV for ever, positions used without dead reckoning."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _core
from .finding import Finding, _numbers, _uav_list, _warning

if TYPE_CHECKING:
    from ..scenario import Scenario


def _pinned(sc: Scenario) -> list[int]:
    """The UAVs the virtual leader is pinned into (weights > 0); [] without a leader."""
    leader = sc.guidance.leader
    if leader is None:
        return []
    w = np.asarray(leader.weights, dtype=float).ravel()
    return [int(i) for i in np.flatnonzero(w > 0.0)]


def _graph_findings(sc: Scenario, spec: Any) -> list[Finding]:
    """``spec``: the scenario's validated spec, whose events the C++ library replays."""
    n = sc.n
    pinned = _pinned(sc)
    if pinned:
        missing = sorted(set(range(n)) - set(sc.topology.reached_from(pinned)))
        if missing:
            return [
                _warning(
                    "no_spanning_tree",
                    "topology",
                    f"{_uav_list(missing)} (0-based) hear neither the virtual leader nor "
                    "anyone who does, directly or through others, and cannot keep the "
                    "formation: add edges [j, i] from the leader's side to them, or pin "
                    "them to the leader (guidance.leader.weights)",
                )
            ]
    else:
        groups = sc.topology.source_components()
        if len(groups) > 1:
            shown = "; ".join(f"{{{_numbers(g, 6)}}}" for g in groups[:4])
            more = f" and {len(groups) - 4} more" if len(groups) > 4 else ""
            return [
                _warning(
                    "no_spanning_tree",
                    "topology",
                    f"the graph has no directed spanning tree: {len(groups)} groups hear "
                    f"nobody outside themselves ({shown}{more}, 0-based), so they never "
                    "agree and drift apart; add an edge [j, i] so that one group is heard "
                    "by all others, directly or through others",
                )
            ]
    found = []
    for c in _core.cut_off_after_events(spec.topology, spec.events, pinned):
        k, cut = int(c.event), [int(u) for u in c.uavs]
        e = sc.events[k]
        verb = "no longer hears" if len(cut) == 1 else "no longer hear"
        root = "the virtual leader" if pinned else "the root"
        found.append(
            _warning(
                "no_spanning_tree",
                f"events[{k}]",
                f"after this {e.kind} at {e.time:g} s the UAVs still in the formation have no "
                f"directed spanning tree: {_uav_list(cut)} (0-based) {verb} {root}, directly "
                "or through others, and cannot keep the formation; keep another path to them "
                "(a link_up, or an edge that does not go down)",
            )
        )
    return found


def _unbounded(value: Any, where: str) -> float:
    """A validated ``comm.range`` or ``comm.max_age`` as a float (an integer too large for
    one is inf, as the radio reads it); None (the automatic max_age) is finite: nan."""
    from ..scenario.comm import number_or_inf

    return math.nan if value is None else number_or_inf(value, where)


def _explicit_inf(value: Any) -> bool:
    """``max_age`` given as inf (None, the automatic value, is finite)."""
    return _unbounded(value, "comm.max_age") == math.inf


def _widest_spread(sc: Scenario) -> float:
    """A bound on the distance between two UAVs of a run that does not diverge: their
    initial distance, plus the slot errors at which a run is stopped as diverged,
    max(max_slot_error, 100 × the initial spread) each (docs/scenarios.md), plus the
    slots' spread. A radio range beyond it never cuts a link."""
    p = np.array([np.asarray(u.position, dtype=float) for u in sc.uavs])
    s = np.asarray(sc.formation.offsets, dtype=float)

    def spread(x: Any) -> float:
        return float(np.ptp(x, axis=0).max() * math.sqrt(3.0)) if len(x) else 0.0

    d0 = spread(p)
    return d0 + 2.0 * max(float(sc.max_slot_error), 100.0 * d0) + spread(s)


def _ghost_findings(sc: Scenario) -> list[Finding]:
    c = sc.comm
    if not _explicit_inf(c.max_age):
        return []
    found = []
    hears: dict[int, list[int]] = {}
    for j, i, _ in sc.topology.edges:
        hears.setdefault(j, []).append(i)
    lost: set[int] = set()
    for k, e in enumerate(sc.events):
        if e.kind != "uav_lost" or e.uav is None:
            continue
        u = int(e.uav)
        lost.add(u)
        listeners = sorted(set(hears.get(u, [])) - lost)
        if not listeners:
            continue
        found.append(
            _warning(
                "ghost_neighbour",
                f"events[{k}]",
                f"UAV {u} is lost at {e.time:g} s while comm.max_age = inf: "
                f"{_uav_list(listeners)} (0-based) keep following its last message, "
                "dead-reckoned, for ever; set comm.max_age to a few seconds (e.g. 1) so "
                "that they forget it",
            )
        )
    rng = _unbounded(c.range, "comm.range")
    if rng < _widest_spread(sc):
        found.append(
            _warning(
                "ghost_neighbour",
                "comm.range",
                f"comm.range = {rng:g} m with comm.max_age = inf: a neighbour that flies out "
                "of range is followed at its last message, dead-reckoned, until it is back "
                "in range; set comm.max_age to a few seconds so that it is forgotten",
            )
        )
    return found


def _radio_findings(sc: Scenario) -> list[Finding]:
    """Information: received positions used as they are, without dead reckoning, on a
    radio that makes them old (docs/network.md, "Why extrapolate")."""
    c = sc.comm
    stale = c.delay > 0 or c.jitter > 0 or c.period > sc.dt or c.loss > 0
    stale = stale or c.loss_model != "bernoulli" or any(x.delay for x in c.links)
    if c.extrapolate or not stale:
        return []
    return [
        Finding(
            "no_dead_reckoning",
            "comm.extrapolate",
            "info",
            "comm.extrapolate = false on a radio whose data arrive old: each neighbour is "
            "seen v·τ behind its place (11 m at 38 m/s and 0.3 s), which biases the "
            "formation; leave extrapolate = true unless that bias is what is studied",
        )
    ]
