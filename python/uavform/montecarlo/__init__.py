"""Monte Carlo noise studies: ``uavform.monte_carlo(scenario, runs, ...)`` (docs/montecarlo.md).

A study runs ``runs`` noise realizations of one scenario, optionally in several variants
(overrides of the scenario: ``{"estimator": {"sync.mode": "estimator"}}``). Run ``k`` of a
variant is the simulation with noise streams of (study seed, run index ``k``), so every
number is the same whatever the worker count, the split into chunks, the executor, or an
interruption and resume in between.

The package is split by concern: ``stats`` (t intervals, Welch), ``overrides`` (the
dotted-path override language), ``checkpoint`` (the resumable store), ``result``
(:class:`MonteCarloResult`), ``execution`` (chunks, executors, signals) and ``api``
(:func:`monte_carlo`).
"""

from __future__ import annotations

from .api import monte_carlo
from .overrides import apply_overrides
from .result import MonteCarloResult
from .schema import METRICS, STATUS_NAMES, UNITS
from .stats import Comparison, t_quantile, welch

__all__ = [
    "METRICS",
    "STATUS_NAMES",
    "UNITS",
    "Comparison",
    "MonteCarloResult",
    "apply_overrides",
    "monte_carlo",
    "t_quantile",
    "welch",
]
