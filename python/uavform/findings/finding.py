"""The finding and its warning (docs/scenarios.md, "Findings"), and the text helpers
the checks share."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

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
    "stability_not_checked",
)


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
