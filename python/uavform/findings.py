"""Findings: what a scenario has before it flies (docs/scenarios.md, "Findings").

:func:`check` reads a scenario and returns :class:`Finding` s — a graph that cannot hold
the formation, a lost UAV its neighbours keep following, settings that have no effect, an
angle in degrees given to a radian key, a formation whose stability margin is too small to
show within the run. ``simulate``, ``Simulation`` and ``monte_carlo`` call it and issue
each warning-level finding once as a :class:`UavformWarning`; their results keep them
(``SimulationResult.warnings``, ``MonteCarloResult.warnings``).

Severities: ``"warning"`` — the scenario is valid but will most likely not fly what was
meant (it is issued as a warning); ``"info"`` — worth knowing, not a mistake (returned by
:func:`check` only). A setting that can only be a mistake is not a finding but a
:class:`~uavform.ConfigError` when the scenario is validated.
"""

from __future__ import annotations

import math
import os
import sys
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # the scenario package imports this module's classes
    from .scenario import Scenario
    from .stability import StabilityReport

#: The severities of a finding.
SEVERITIES = ("warning", "info")
#: The codes :func:`check` reports (stable names, documented in docs/scenarios.md).
CODES = (
    "no_spanning_tree",
    "ghost_neighbour",
    "no_effect",
    "angle_in_degrees",
    "marginal_stability",
    "unstable",
    "no_dead_reckoning",
)
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class Finding:
    """One finding of :func:`check`: ``code`` (a stable short name, one of ``CODES``),
    ``path`` (the key path it concerns: ``"topology"``, ``"events[2]"``,
    ``"uavs[0].course"``), ``severity`` (``"warning"`` or ``"info"``) and ``message``
    (one line that says what to change)."""

    code: str
    path: str
    severity: str
    message: str

    def __post_init__(self) -> None:
        if self.severity not in SEVERITIES:
            raise ValueError(
                f"severity: expected one of {', '.join(SEVERITIES)}, got {self.severity!r}"
            )

    def __str__(self) -> str:
        """The line the command line prints: ``warning [code] path: message``."""
        return f"{self.severity} [{self.code}] {self.path}: {self.message}"


class UavformWarning(UserWarning):
    """A warning-level :class:`Finding`, issued by ``simulate``, ``Simulation`` and
    ``monte_carlo``; ``.finding`` is the finding."""

    def __init__(self, finding: Finding) -> None:
        if not isinstance(finding, Finding):
            raise TypeError(f"finding: expected uavform.Finding, got {type(finding).__name__}")
        super().__init__(f"[{finding.code}] {finding.path}: {finding.message}")
        self.finding = finding

    def __reduce__(self) -> tuple[Any, ...]:
        return (UavformWarning, (self.finding,))


def _warning(code: str, path: str, message: str) -> Finding:
    return Finding(code, path, "warning", message)


def _numbers(uavs: Sequence[int], limit: int = 8) -> str:
    """``"1, 2, 4"``, shortened past ``limit`` entries (``"1, 2, … (300 in all)"``)."""
    us = sorted(int(u) for u in uavs)
    text = ", ".join(map(str, us[:limit]))
    return text + (f", … ({len(us)} in all)" if len(us) > limit else "")


def _uav_list(uavs: Sequence[int], limit: int = 8) -> str:
    """``"UAV 3"`` or ``"UAVs 1, 2, 4"`` (0-based), shortened past ``limit`` entries."""
    return f"UAV {uavs[0]}" if len(uavs) == 1 else f"UAVs {_numbers(uavs, limit)}"


def duration_text(seconds: float) -> str:
    """A time span for people: ``"81 s"``, ``"4.2 h"``, ``"37 days"``."""
    if not math.isfinite(seconds):
        return "infinite"
    if seconds < 1000.0:
        return f"{seconds:.3g} s"
    if seconds < 86400.0:
        return f"{seconds / 3600.0:.2g} h"
    return f"{seconds / 86400.0:.3g} days"


# ---------------------------------------------------------------- the graph
def _source_components(n: int, edges: Iterable[tuple[int, int]]) -> list[list[int]]:
    """The strongly connected components that hear nobody outside themselves (edge j → i:
    i hears j), each sorted, in order of their smallest UAV. A graph has a directed
    spanning tree iff there is exactly one."""
    out: list[list[int]] = [[] for _ in range(n)]
    inc: list[list[int]] = [[] for _ in range(n)]
    for j, i in edges:
        out[j].append(i)
        inc[i].append(j)
    # Kosaraju, iteratively: finishing order on the graph, then components on its reverse.
    seen = [False] * n
    order: list[int] = []
    for s in range(n):
        if seen[s]:
            continue
        seen[s] = True
        stack = [(s, 0)]
        while stack:
            u, k = stack.pop()
            if k < len(out[u]):
                stack.append((u, k + 1))
                v = out[u][k]
                if not seen[v]:
                    seen[v] = True
                    stack.append((v, 0))
            else:
                order.append(u)
    comp = [-1] * n
    groups: list[list[int]] = []
    for s in reversed(order):
        if comp[s] >= 0:
            continue
        comp[s] = len(groups)
        members, todo = [s], [s]
        while todo:
            u = todo.pop()
            for v in inc[u]:
                if comp[v] < 0:
                    comp[v] = comp[s]
                    members.append(v)
                    todo.append(v)
        groups.append(members)
    heard_from_outside = [False] * len(groups)
    for j, i in edges:
        if comp[j] != comp[i]:
            heard_from_outside[comp[i]] = True
    sources = [sorted(g) for c, g in enumerate(groups) if not heard_from_outside[c]]
    return sorted(sources, key=lambda g: g[0])


def _pinned(sc: Scenario) -> list[int]:
    """The UAVs the virtual leader is pinned into (weights > 0); [] without a leader."""
    leader = sc.guidance.leader
    if leader is None:
        return []
    w = np.asarray(leader.weights, dtype=float).ravel()
    return [int(i) for i in np.flatnonzero(w > 0.0)]


def _graph_findings(sc: Scenario) -> list[Finding]:
    from .scenario.events import cut_off_after_events

    n = sc.n
    edges = [(j, i) for j, i, _ in sc.topology.edges]
    pinned = _pinned(sc)
    if pinned:
        from .scenario.events import reached

        missing = sorted(set(range(n)) - reached(edges, pinned))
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
        groups = _source_components(n, edges)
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
    for k, cut in cut_off_after_events(sc.topology, sc.events, pinned=pinned):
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
    from .scenario.comm import number_or_inf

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


# ---------------------------------------------------------------- settings without effect
def _differs(value: Any, default: Any) -> bool:
    try:
        return not np.array_equal(np.asarray(value, dtype=float), np.asarray(default, dtype=float))
    except (TypeError, ValueError):
        return value != default


def _no_effect(path: str, value: Any, why: str, fix: str) -> Finding:
    shown = value if isinstance(value, str) else (
        np.asarray(value, dtype=float).tolist() if np.ndim(value) else f"{float(value):g}"
    )  # fmt: skip
    if isinstance(shown, str) and isinstance(value, str):
        shown = repr(value)
    return _warning("no_effect", path, f"{path} = {shown} has no effect {why}; {fix}")


def _setting_findings(sc: Scenario) -> list[Finding]:
    from .scenario import Comm, Noise, Turbulence

    found: list[Finding] = []
    t, t0 = sc.turbulence, Turbulence()
    if t.model == "none":
        for key in ("intensity", "sigma", "length", "correlation"):
            value = getattr(t, key)
            if _differs(value, getattr(t0, key)):
                found.append(
                    _no_effect(
                        f"turbulence.{key}",
                        value,
                        "while turbulence.model = 'none' (still air)",
                        "set turbulence.model = 'dryden' to fly the turbulence, or remove it",
                    )  # fmt: skip
                )
    y = sc.sync
    if y.mode == "off":
        for key in ("K3", "K4"):
            value = getattr(y, key)
            if value is not None:
                found.append(
                    _no_effect(
                        f"sync.{key}",
                        value,
                        "while sync.mode = 'off'",
                        "set sync.mode = 'estimator' or 'acceleration' to use it, or remove it",
                    )  # fmt: skip
                )
    c, c0 = sc.comm, Comm()
    if c.loss_model == "bernoulli":
        for key in ("p_good_to_bad", "p_bad_to_good", "loss_bad"):
            value = getattr(c, key)
            if _differs(value, getattr(c0, key)):
                found.append(
                    _no_effect(
                        f"comm.{key}",
                        value,
                        "with comm.loss_model = 'bernoulli'",
                        "set comm.loss_model = 'gilbert_elliott' to use the chain, or remove it",
                    )  # fmt: skip
                )
    else:
        why = "with comm.loss_model = 'gilbert_elliott' (the chain alone sets the losses)"
        fix = "set comm.loss_model = 'bernoulli' to use it, or remove it"
        if _differs(c.loss, c0.loss):
            found.append(_no_effect("comm.loss", c.loss, why, fix))
        for q, link in enumerate(c.links):
            if link.loss is not None:
                found.append(_no_effect(f"comm.links[{q}].loss", link.loss, why, fix))
    nz, nz0 = sc.noise, Noise()
    if nz.model == "white" and _differs(nz.correlation_time, nz0.correlation_time):
        found.append(
            _no_effect(
                "noise.correlation_time",
                nz.correlation_time,
                "with noise.model = 'white'",
                "set noise.model = 'gauss_markov' to use it, or remove it",
            )  # fmt: skip
        )
    sv = sc.servo
    if sv.K_lon is None:
        unused = ("Q_lon", "R_lon", "Q_lat", "R_lat") if sv.method == "place" else (
            "poles_lon", "poles_lat")  # fmt: skip
        other = "lqr" if sv.method == "place" else "place"
        for key in unused:
            value = getattr(sv, key)
            if value is not None:
                found.append(
                    _warning(
                        "no_effect",
                        f"servo.{key}",
                        f"servo.{key} has no effect with servo.method = {sv.method!r}; set "
                        f"servo.method = {other!r} to use it, or remove it",
                    )
                )
    g = sc.guidance
    if g.leader is not None and not np.any(np.asarray(g.leader.weights, dtype=float) > 0):
        found.append(
            _warning(
                "no_effect",
                "guidance.leader.weights",
                "the virtual leader has no effect: every weight is 0, so no UAV hears it; "
                "give a weight > 0 to the UAVs that should follow it, or remove the leader",
            )
        )
    if g.reference_anti_windup is True and not sv.saturation:
        found.append(
            _warning(
                "no_effect",
                "guidance.reference_anti_windup",
                "guidance.reference_anti_windup = true has no effect with servo.saturation = "
                "false (nothing is clipped); set servo.saturation = true to use it, or "
                "remove it",
            )
        )
    found += _after_the_end(sc)
    return found


def _after_the_end(sc: Scenario) -> list[Finding]:
    """Events and gusts that start after the run ends never act."""
    found = []
    end = float(sc.duration)
    for k, e in enumerate(sc.events):
        if float(e.time) > end:
            found.append(
                _warning(
                    "no_effect",
                    f"events[{k}].time",
                    f"events[{k}] ({e.kind} at {e.time:g} s) has no effect: the run ends at "
                    f"{end:g} s; make duration longer or the event earlier",
                )
            )
    for k, gust in enumerate(sc.wind.gusts):
        start = float(gust.start if hasattr(gust, "start") else gust["start"])  # type: ignore[index]
        if start >= end:
            found.append(
                _warning(
                    "no_effect",
                    f"wind.gusts[{k}].start",
                    f"wind.gusts[{k}] (start {start:g} s) has no effect: the run ends at "
                    f"{end:g} s; make duration longer or the gust earlier",
                )
            )
    return found


# ---------------------------------------------------------------- angles
def angle_finding(path: str, value: float) -> Finding | None:
    """The finding of a radian key ``path`` whose ``value`` lies beyond ±2π (most likely
    degrees), or None."""
    if not math.isfinite(value) or abs(value) <= _TWO_PI:
        return None
    key, deg = path.rsplit(".", 1)[-1], f"{path}_deg"
    return _warning(
        "angle_in_degrees",
        path,
        f"{path} = {value:g} rad is beyond ±2π ({math.degrees(value):g}°): {key} takes "
        f"radians; if {value:g} is meant in degrees, write {deg.rsplit('.', 1)[-1]} = "
        f"{value:g} instead",
    )


def _angle_findings(sc: Scenario) -> list[Finding]:
    found = []
    # The other radian keys are validated: uavs[k].flight_path_angle within ±90°,
    # guidance.flight_path_max in (0, π/2]; formation.axes_heading beyond ±2π is refused
    # when the file is read (it is turned into ground-frame offsets then).
    for k, u in enumerate(sc.uavs):
        f = angle_finding(f"uavs[{k}].course", float(u.course))
        if f is not None:
            found.append(f)
    return found


# ---------------------------------------------------------------- stability
def stability_of(scenario: Scenario) -> tuple[StabilityReport | None, str]:
    """The continuous-time stability analysis of ``scenario`` where it applies, or None and
    why not (the analysis refuses radios that are not ideal, events, a leader, ...). The
    nonlinear plant is analysed through its linearization (the ``linear`` plant)."""
    from .stability import analyze_stability

    sc = scenario
    if sc.plant == "nonlinear":
        sc = scenario.copy()
        sc.plant = "linear"
    try:
        return analyze_stability(sc), ""
    except ValueError as exc:
        return None, str(exc)


def _stability_findings(sc: Scenario) -> list[Finding]:
    rep, _ = stability_of(sc)
    if rep is None or not rep.has_spanning_tree:
        return []  # not analysable (skipped), or already a no_spanning_tree finding
    tc = rep.time_constant
    if rep.verdict == "marginal":
        return [
            _warning(
                "marginal_stability",
                "topology",
                f"the formation is only marginally stable: margin {rep.max_real_part:.3g} 1/s, "
                f"a time constant of {duration_text(tc)}, longer than the run "
                f"({sc.duration:g} s), so its errors do not decay within it; add edges "
                "(shortcuts across the graph) or raise the weights, or fly longer",
            )
        ]
    if rep.verdict == "unstable":
        return [
            _warning(
                "unstable",
                "guidance.gamma",
                f"the linearized formation is not stable (margin {rep.max_real_part:+.3g} 1/s; "
                f"{rep.reason}); its errors grow: change guidance.gamma (uavform.critical_gamma "
                "gives the smallest stable one) or the topology's weights",
            )
        ]
    return []


# ---------------------------------------------------------------- API
def check(scenario: Scenario) -> list[Finding]:
    """The findings ``scenario`` has before it flies (docs/scenarios.md, "Findings"), in a
    fixed order: the graph, the radio, settings without effect, angles, stability. The
    scenario is validated first (ConfigError naming the key, TrimError). The stability analysis runs
    only where it applies (an ideal radio, no events, no leader); the decomposed analysis
    keeps this fast for thousands of UAVs."""
    from .scenario import Scenario

    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    from .spec import build_spec

    # ConfigError with the key path, TrimError naming the limit, as simulate gives them.
    build_spec(scenario).validate()
    found = _graph_findings(scenario)
    found += _ghost_findings(scenario)
    found += _radio_findings(scenario)
    found += _setting_findings(scenario)
    found += _angle_findings(scenario)
    if not any(f.code == "no_spanning_tree" for f in found):
        found += _stability_findings(scenario)
    return found


def warnings_of(findings: Iterable[Finding]) -> tuple[Finding, ...]:
    """The warning-level findings, each once, in order."""
    out: list[Finding] = []
    for f in findings:
        if f.severity == "warning" and f not in out:
            out.append(f)
    return tuple(out)


def _user_stacklevel() -> int:
    """The ``stacklevel`` of the first frame outside the uavform package, counted from the
    caller of :func:`issue`, so that a warning points at the user's call."""
    package = os.path.dirname(os.path.abspath(__file__)) + os.sep
    frame = sys._getframe(2)  # the caller of issue()
    level = 2
    while frame is not None and frame.f_code.co_filename.startswith(package):
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return level


def issue(findings: Iterable[Finding]) -> tuple[Finding, ...]:
    """Issue each warning-level finding once as a :class:`UavformWarning` pointing at the
    user's call; returns them."""
    out = warnings_of(findings)
    if out:
        level = _user_stacklevel()
        for f in out:
            warnings.warn(UavformWarning(f), stacklevel=level)
    return out


__all__ = ["CODES", "SEVERITIES", "Finding", "UavformWarning", "check", "stability_of"]
