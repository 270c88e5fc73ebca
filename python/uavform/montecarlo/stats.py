"""Statistics of a Monte Carlo study: the 95 % Student-t interval of a mean and Welch's
interval of a difference of means (docs/montecarlo.md). The t quantiles are scipy's."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import stats as _stats

FloatArray = NDArray[np.float64]


def t_quantile(p: float, dof: float) -> float:
    """Quantile of Student's t distribution with ``dof`` (> 0, not necessarily integer)
    degrees of freedom, for 0.5 <= p < 1 (NaN outside); ``scipy.stats.t.ppf``."""
    if not (0.5 <= p < 1.0) or not dof > 0 or math.isnan(dof):
        return math.nan
    return float(_stats.t.ppf(p, dof))


def mean_ci(x: FloatArray) -> tuple[float, float, float, float, int]:
    """Mean, sample std, and the 95 % t interval of the mean of the finite values."""
    v = x[np.isfinite(x)]
    n = int(v.size)
    if n == 0:
        return (math.nan, math.nan, math.nan, math.nan, 0)
    mean = float(v.mean())
    if n < 2:
        return (mean, math.nan, math.nan, math.nan, n)
    std = float(v.std(ddof=1))
    half = t_quantile(0.975, n - 1) * std / math.sqrt(n)
    return (mean, std, mean - half, mean + half, n)


@dataclass(frozen=True)
class Comparison:
    """Difference of means ``mean(a) - mean(b)`` with its 95 % Welch interval."""

    a: str
    b: str
    metric: str
    difference: float
    ci_low: float
    ci_high: float
    std_error: float
    dof: float
    n_a: int
    n_b: int

    @property
    def significant(self) -> bool:
        """The interval excludes zero."""
        return bool(self.ci_low > 0.0 or self.ci_high < 0.0)


def welch(a: FloatArray, b: FloatArray) -> tuple[float, float, float, float, float]:
    """(difference, ci_low, ci_high, std_error, dof) of mean(a) - mean(b), Welch's t
    (the Welch–Satterthwaite degrees of freedom)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size < 2 or b.size < 2:
        raise ValueError(
            f"compare: need at least 2 finite values in each group, got {a.size} and {b.size}"
        )
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    diff = float(a.mean() - b.mean())
    se = math.sqrt(va + vb)
    if se == 0.0:
        return (diff, diff, diff, 0.0, math.inf)
    dof = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    half = t_quantile(0.975, dof) * se
    return (diff, diff - half, diff + half, se, float(dof))


__all__ = ["Comparison", "mean_ci", "t_quantile", "welch"]
