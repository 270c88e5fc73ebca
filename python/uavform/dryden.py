"""The Dryden turbulence spectra in time, for plots and for checking a realization
(docs/wind.md).

With spatial frequency Ω [rad/m] the one-sided spatial spectra are
Φ_u(Ω) = σ_u² (2 L_u/π) / (1 + (L_u Ω)²) and
Φ_v(Ω) = σ_v² (L_v/π) (1 + 3 (L_v Ω)²) / (1 + (L_v Ω)²)², Φ_w alike with (σ_w, L_w);
each integrates to σ² over Ω ∈ [0, ∞). A UAV at airspeed V meets them at the temporal
frequency ω = V Ω [rad/s], with Φ(ω) = Φ(Ω)/V, so ∫₀^∞ Φ(ω) dω = σ² too.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import ConfigError

FloatArray = NDArray[np.float64]


def _numbers(value: Any, name: str) -> FloatArray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}: expected numbers, got {value!r}", path=name) from None
    return a


def _triple(value: Any, name: str, positive: bool) -> FloatArray:
    a = _numbers(value, name)
    if a.shape != (3,):
        raise ConfigError(f"{name}: expected 3 numbers (u, v, w), got shape {a.shape}", path=name)
    for k, x in enumerate(a):
        ok = math.isfinite(x) and (x > 0.0 if positive else x >= 0.0)
        if not ok:
            rule = "finite and > 0" if positive else "finite and >= 0"
            raise ConfigError(f"{name}[{k}]: {x!r} must be {rule}", path=f"{name}[{k}]")
    return a


def dryden_psd(omega: Any, airspeed: float, sigma: Any, length: Any) -> FloatArray:
    """One-sided temporal spectra [(m/s)² / (rad/s)] of the Dryden turbulence met at
    ``airspeed`` [m/s]: rows Φ_u, Φ_v, Φ_w at the angular frequencies ``omega`` [rad/s].

    ``omega``: a number or a 1-D array of finite values >= 0; ``sigma`` (σ_u, σ_v, σ_w)
    [m/s] >= 0; ``length`` (L_u, L_v, L_w) [m] > 0. Returns an array of shape
    (3, len(omega)) whose rows each integrate over ω ∈ [0, ∞) to σ² (docs/wind.md).
    Raises :class:`~uavform.ConfigError` (a ValueError) naming the argument.
    """
    w = _numbers(omega, "omega")
    if w.ndim > 1:
        raise ConfigError(f"omega: expected a number or a 1-D array, got shape {w.shape}", "omega")
    w = np.atleast_1d(w)
    bad = ~(np.isfinite(w) & (w >= 0.0))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ConfigError(f"omega[{k}]: {w[k]!r} must be finite and >= 0", path=f"omega[{k}]")
    if isinstance(airspeed, bool) or not isinstance(
        airspeed, (int, float, np.integer, np.floating)
    ):
        raise ConfigError(f"airspeed: expected a number, got {airspeed!r}", path="airspeed")
    v = float(airspeed)
    if not (math.isfinite(v) and v > 0.0):
        raise ConfigError(f"airspeed: {v!r} must be finite and > 0", path="airspeed")
    s = _triple(sigma, "sigma", positive=False)
    L = _triple(length, "length", positive=True)

    x = (L[:, None] / v) * w[None, :]  # L Ω at Ω = ω / V
    x2 = x * x
    out = np.empty((3, w.size), dtype=np.float64)
    out[0] = s[0] ** 2 * (2.0 * L[0] / (math.pi * v)) / (1.0 + x2[0])
    for k in (1, 2):
        out[k] = s[k] ** 2 * (L[k] / (math.pi * v)) * (1.0 + 3.0 * x2[k]) / (1.0 + x2[k]) ** 2
    return out


__all__ = ["dryden_psd"]
