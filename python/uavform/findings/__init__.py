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

import os
import sys
import warnings
from collections import OrderedDict
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

from .finding import CODES, SEVERITIES, Finding, UavformWarning, duration_text
from .graph import _ghost_findings, _graph_findings, _radio_findings
from .settings import _angle_findings, _setting_findings, angle_finding
from .stability import _stability_findings, stability_of

if TYPE_CHECKING:
    from ..scenario import Scenario


#: Beyond this many UAVs the findings computed before every run (:func:`run_findings`)
#: leave the stability analysis out: its dense Laplacian eigenproblem costs O(n³) (about a
#: second at 2,000 UAVs). :func:`check` runs it at any size.
RUN_STABILITY_MAX_N = 2000
_RUN_CACHE: OrderedDict[str, tuple[Finding, ...]] = OrderedDict()
_RUN_CACHE_SIZE = 32


def check(scenario: Scenario, *, stability: bool = True) -> list[Finding]:
    """The findings ``scenario`` has before it flies (docs/scenarios.md, "Findings"), in a
    fixed order: the graph, the radio, settings without effect, angles, stability. The
    scenario is validated first (ConfigError naming the key, TrimError naming the limit).
    The stability analysis runs only where it applies (an ideal radio, no events, a leader
    only on a straight path), and not at all with ``stability=False``; it solves the
    Laplacian's dense eigenproblem, O(n³): milliseconds for tens of UAVs, about a second
    for 2,000."""
    return _check(scenario, None, stability)


def _check(scenario: Scenario, spec: Any, stability: bool) -> list[Finding]:
    """:func:`check` with the scenario's :func:`~uavform.spec.build_spec` when the caller
    has built it already (None: built here)."""
    from ..scenario import Scenario
    from ..spec import build_spec

    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    # ConfigError with the key path, TrimError naming the limit, as simulate gives them.
    spec = build_spec(scenario) if spec is None else spec
    spec.validate()
    found = _graph_findings(scenario, spec)
    found += _ghost_findings(scenario)
    found += _radio_findings(scenario)
    found += _setting_findings(scenario)
    found += _angle_findings(scenario)
    if stability and not any(f.code == "no_spanning_tree" for f in found):
        found += _stability_findings(scenario)
    return found


def run_findings(scenario: Scenario, spec: Any = None) -> list[Finding]:
    """The findings ``simulate``, ``Simulation`` and ``monte_carlo`` compute before a run:
    :func:`check`'s, remembered per scenario content (a digest of it) so that a sweep
    of seeds pays once, and without the stability analysis beyond
    :data:`RUN_STABILITY_MAX_N` UAVs (an info finding ``stability_not_checked`` says so).
    ``spec``: the scenario's :func:`~uavform.spec.build_spec` if the caller has it, so that
    the scenario is not built again to be validated."""
    try:
        key = scenario._content_key()
    except (TypeError, ValueError, OverflowError):
        return _checked(scenario, spec, True)  # not a valid scenario: raises its ConfigError
    if key in _RUN_CACHE:
        _RUN_CACHE.move_to_end(key)
        return list(_RUN_CACHE[key])
    large = scenario.n > RUN_STABILITY_MAX_N
    found = _checked(scenario, spec, not large)
    if large:
        found.append(
            Finding(
                "stability_not_checked",
                "topology",
                "info",
                f"the stability analysis of {scenario.n} UAVs (O(n³)) is not run before every "
                "simulation; call uavform.check(scenario) or uavform.analyze_stability to "
                "have it",
            )
        )
    _RUN_CACHE[key] = tuple(found)
    if len(_RUN_CACHE) > _RUN_CACHE_SIZE:
        _RUN_CACHE.popitem(last=False)
    return found


def _checked(scenario: Scenario, spec: Any, stability: bool) -> list[Finding]:
    """:func:`check`'s findings; given the scenario's spec, without building it again."""
    if spec is None:
        return check(scenario, stability=stability)
    return _check(scenario, spec, stability)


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
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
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


__all__ = [
    "CODES", "RUN_STABILITY_MAX_N", "SEVERITIES", "Finding", "UavformWarning",
    "angle_finding", "check", "duration_text", "issue", "run_findings", "stability_of",
    "warnings_of",
]  # fmt: skip
