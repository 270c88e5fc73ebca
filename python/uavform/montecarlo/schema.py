"""Names shared by the Monte Carlo result, the checkpoint store and the executors: the
per-run metrics, their units and the status codes (docs/montecarlo.md)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

#: Per-run scalar metrics, in the column order of :attr:`MonteCarloResult.runs`.
METRICS = (
    "diverged_at",
    "diverged_uav",
    "settling_time",
    "steady_state_error",
    "peak_formation_error",
    "final_formation_error",
)
UNITS = {
    "diverged_at": "s",
    "settling_time": "s",
    "steady_state_error": "m",
    "peak_formation_error": "m",
    "final_formation_error": "m",
    "rms_slot_error": "m",
    "formation_error": "m",
    "slot_error": "m",
    "time": "s",
    "diverged": "1",
    "settled": "1",
}
STATUS_NAMES = {-1: "not_run", 0: "ok", 1: "diverged"}


@dataclass(frozen=True)
class Chunk:
    """One unit of work: runs ``first .. first + count - 1`` of the listed variants."""

    variants: tuple[int, ...]
    first: int
    count: int

    def label(self, names: Sequence[str]) -> str:
        vs = ", ".join(repr(names[v]) for v in self.variants)
        return f"runs {self.first}..{self.first + self.count - 1} of {vs}"
