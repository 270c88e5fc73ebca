"""Analytic steady-state covariance of the slot errors under measurement noise
(docs/synchronization.md).

The loop the simulator runs is linearized about straight flight at the trim speed and
sampled at ``dt`` with the noise held over each step (zero-order hold, as the simulator
draws one measurement per control step)::

    x⁺ = Φ x + Γ w,   Φ = I_n ⊗ F − L ⊗ M^d(γ),   Γ = I_n ⊗ E_loc − L ⊗ E_cpl,

with ``w`` each UAV's position and velocity noise (variances ``σ_p²``, ``σ_v²`` per axis).
The formation's rigid motion (a common translation and a common velocity change) random-
walks under noise but is invisible in the slot errors, so the discrete Lyapunov (Stein)
equation ``P = Φ P Φᵀ + Γ W Γᵀ`` is solved on the quotient by that motion, where it has a
unique solution whenever the sampled loop is stable. The derivation and the Monte Carlo
check are in ``docs/synchronization.md`` and ``docs/paper_reproduction.md``.

A Gauss–Markov position error (``noise.model = "gauss_markov"``) and a common part
(``noise.common_fraction``) are appended to the loop as the noise's shaping state
(docs/sensors.md); the velocity noise stays white. A constant measurement bias moves the mean
of the slot errors, not their covariance, and is ignored here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import _core
from .scenario import Scenario
from .spec import build_spec
from .stability import _check, _finite

FloatArray = NDArray[np.float64]

#: Raised when the scenario has no steady state (the sampled loop is not stable or the
#: graph has no directed spanning tree); the message gives the reason. Subclass of
#: ValueError.
NotStableError = _core.NotStableError


def consensus_state(scenario: Scenario) -> tuple[float, float, float]:
    """(airspeed [m/s], flight-path angle [rad], course [rad]) the formation is predicted
    to agree on by the linear analysis: the initial states weighted by the left null
    vector ``w`` of the Laplacian (``wᵀL = 0``, ``Σw = 1``), which the linearized loop
    conserves. Courses are averaged as wrapped deviations from the first UAV's course.
    Needs a directed spanning tree (``ValueError`` otherwise). The nonlinear kinematics
    move the actual consensus a little (paper scenario: course 54.95° predicted, 55.16°
    simulated)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    v = np.asarray(_core.consensus_state(build_spec(scenario)))
    return float(v[0]), float(v[1]), float(v[2])


METHODS = ("auto", "dense", "decomposed")


def noise_covariance(
    scenario: Scenario,
    *,
    course: float | None = None,
    joint: bool = False,
    method: str = "auto",
) -> FloatArray:
    """Steady-state covariance [m²] of the slot errors ``(ρ_i − s_i) − mean_j (ρ_j − s_j)``.

    Returns shape ``(n, 3, 3)``, UAV ``i``'s covariance in ground axes (x north, y east,
    z up); with ``joint=True`` the whole ``(3n, 3n)`` covariance (UAV-major). Its trace per
    UAV is the expected mean-square slot error that a Monte Carlo study's
    ``rms_slot_error_<i>`` estimates once the transient has died out.

    ``course`` is the course of the equilibrium [rad] (the covariance turns with it); by
    default the consensus course predicted by :func:`consensus_state`. Supported: the
    stability analysis' scenarios (plant ``linear`` or ``point_mass``, sync ``off`` or
    ``estimator``, ground-frame offsets, no leader; ``ValueError`` naming the field
    otherwise). It propagates the measurement noise only: turbulence, and the integrated
    conversion with velocity noise in moving air, are refused (``ConfigError`` naming the
    field), and so are a radio that is not ideal and events; a steady wind leaves it as in
    still air. :class:`NotStableError` when the sampled loop has no steady state.

    ``method``: ``"dense"`` solves the whole formation's equation, O((n·nx)³) with nx = 22
    (linear plant) or 6 (point mass), +6 with the estimator — any graph, a few seconds at
    n = 30. ``"decomposed"`` needs symmetric weights (``a_ij = a_ji``): the Laplacian's
    orthogonal eigenvectors decouple the dynamics and the noise into one small equation per
    eigenvalue, O(n³ + n·nx³), thousands of UAVs. ``"auto"``: decomposed when the weights
    are symmetric, else dense.
    """
    sc = _check(scenario)
    spec = build_spec(sc)
    if course is None:
        chi = float(np.asarray(_core.consensus_state(spec))[2])
    else:
        chi = _finite(course, "course")
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    if not isinstance(joint, bool):
        raise TypeError(f"joint: expected a bool, got {type(joint).__name__}")
    r = _core.noise_covariance(spec, chi, getattr(_core.NoiseCovarianceMethod, method), joint)
    out = np.asarray(r.slot if joint else r.uav, dtype=np.float64)
    if not np.all(np.isfinite(out)) or not math.isfinite(r.residual):
        raise NotStableError("noise covariance: the Stein equation produced non-finite values")
    if joint:
        return out
    # (3, 3n) → (n, 3, 3): UAV i's block is columns 3i … 3i + 2.
    return np.ascontiguousarray(out.reshape(3, sc.n, 3).transpose(1, 0, 2))


__all__ = [
    "METHODS",
    "NotStableError",
    "consensus_state",
    "noise_covariance",
]
