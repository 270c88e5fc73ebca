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

A virtual leader's term pins the rigid motion: the equation is then solved on the whole state
(dense). Under a radio that drops lost messages (``comm.on_loss = "drop"``, Bernoulli
``comm.loss``, a message every step) the second moment of the randomly switched loop is solved
instead (docs/design.md, "The covariance under loss").

The result is the covariance array with the steady-state metrics a Monte Carlo study reports
beside it: the RMS slot error per UAV and the expected formation error (docs/metrics.md).
"""

from __future__ import annotations

import math
from typing import Any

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
#: Samples of the Gaussian steady state behind :attr:`SlotCovariance.formation_error`.
FORMATION_ERROR_SAMPLES = 40_000


class SlotCovariance(np.ndarray):
    """The slot errors' steady-state covariance [m²] (an ndarray of shape ``(n, 3, 3)``, or
    ``(3n, 3n)`` with ``joint=True``) with the steady-state metrics of docs/metrics.md:

    * ``slot_error`` (n,): each UAV's RMS slot error, √trace of its block;
    * ``formation_error``: the expected RMS formation error, √E[max_{i<j} |y_i − y_j|²]
      over the Gaussian steady state (sampled, :data:`FORMATION_ERROR_SAMPLES` draws of a
      fixed seed; ``formation_error_stderr`` its standard error) — the quantity a Monte Carlo
      study's ``steady_state_error`` estimates once the transient has died out;
    * ``loss``: the Bernoulli loss the covariance was solved under (0: none).
    """

    loss: float
    _blocks: FloatArray  # (n, 3, 3)
    _joint: Any  # the (3n, 3n) covariance, or a callable that computes it

    def __array_finalize__(self, obj: object) -> None:
        for key in ("loss", "_blocks", "_joint"):
            if obj is not None and hasattr(obj, key):
                setattr(self, key, getattr(obj, key))

    @property
    def joint_covariance(self) -> FloatArray:
        """The (3n, 3n) joint covariance (computed on first use when not requested)."""
        if callable(self._joint):
            self._joint = self._joint()
        return np.asarray(self._joint)

    @property
    def slot_error(self) -> FloatArray:
        return np.sqrt(np.maximum(np.trace(self._blocks, axis1=1, axis2=2), 0.0))

    def _formation(self) -> tuple[float, float]:
        cached = getattr(self, "_formation_cache", None)
        if cached is None:
            cached = expected_formation_error(self.joint_covariance)
            self._formation_cache = cached
        return cached

    @property
    def formation_error(self) -> float:
        return self._formation()[0]

    @property
    def formation_error_stderr(self) -> float:
        return self._formation()[1]


def expected_formation_error(
    joint: FloatArray, samples: int = FORMATION_ERROR_SAMPLES, seed: int = 0
) -> tuple[float, float]:
    """(√E[E²], its standard error) for Gaussian slot errors y ~ N(0, joint) (3n × 3n,
    UAV-major), E = max_{i<j} |y_i − y_j| the formation error of docs/metrics.md. Sampled with
    a fixed seed; two UAVs are exact (E² = |y_1 − y_2|², its mean a trace)."""
    J = np.asarray(joint, dtype=np.float64)
    n = J.shape[0] // 3
    if n < 2:
        return 0.0, 0.0
    if n == 2:
        D = np.hstack([np.eye(3), -np.eye(3)])
        return math.sqrt(max(float(np.trace(D @ J @ D.T)), 0.0)), 0.0
    w, V = np.linalg.eigh(0.5 * (J + J.T))
    root = V * np.sqrt(np.maximum(w, 0.0))
    rng = np.random.default_rng(seed)
    iu, ju = np.triu_indices(n, 1)
    sq = np.empty(0)
    chunk = max(1, 2_000_000 // (iu.size * 3))  # samples per block of the pair distances
    for at in range(0, samples, chunk):
        k = min(chunk, samples - at)
        y = (rng.standard_normal((k, 3 * n)) @ root.T).reshape(k, n, 3)
        d2 = ((y[:, iu] - y[:, ju]) ** 2).sum(axis=2)
        sq = np.concatenate([sq, d2.max(axis=1)])
    m2 = float(sq.mean())
    se_m2 = float(sq.std(ddof=1)) / math.sqrt(sq.size)
    rms = math.sqrt(m2)
    return rms, se_m2 / (2.0 * rms) if rms > 0.0 else 0.0


def noise_covariance(
    scenario: Scenario,
    *,
    course: float | None = None,
    joint: bool = False,
    method: str = "auto",
) -> SlotCovariance:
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
    n = 30. ``"decomposed"`` needs symmetric weights (``a_ij = a_ji``) and no leader: the
    Laplacian's orthogonal eigenvectors decouple the dynamics and the noise into one small
    equation per eigenvalue, O(n³ + n·nx³), thousands of UAVs. ``"auto"``: decomposed when
    the weights are symmetric and there is no leader, else dense.

    A virtual leader is covered (dense). A radio with ``comm.on_loss = "drop"``, Bernoulli
    ``comm.loss`` and a message every step is honoured: the steady second moment of the
    randomly switched loop (docs/design.md, "The covariance under loss"; dense, ``method``
    not used), :class:`NotStableError` when it is not mean-square stable.

    Returns a :class:`SlotCovariance`: the array, with ``slot_error``, ``formation_error``
    and ``loss``.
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
    n = sc.n
    loss = 0.0
    J: Any
    if _lossy(sc):
        from .loss import loss_covariance

        J = loss_covariance(sc, chi)
        blocks = np.stack([J[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] for i in range(n)])
        loss = float(sc.comm.loss)
    else:
        m = getattr(_core.NoiseCovarianceMethod, method)
        r = _core.noise_covariance(spec, chi, m, joint)
        if not math.isfinite(r.residual):
            raise NotStableError("noise covariance: the Stein equation produced non-finite values")
        # (3, 3n) → (n, 3, 3): UAV i's block is columns 3i … 3i + 2.
        blocks = np.asarray(r.uav, dtype=np.float64).reshape(3, n, 3).transpose(1, 0, 2)
        if joint:
            J = np.asarray(r.slot, dtype=np.float64)
        else:  # computed when the formation error asks for it
            J = lambda: np.asarray(_core.noise_covariance(spec, chi, m, True).slot)  # noqa: E731
    if not np.all(np.isfinite(blocks)) or (joint and not np.all(np.isfinite(J))):
        raise NotStableError("noise covariance: the steady state has non-finite values")
    out = np.array(J, dtype=np.float64) if joint else np.ascontiguousarray(blocks)
    res = out.view(SlotCovariance)
    res.loss, res._blocks, res._joint = loss, np.ascontiguousarray(blocks), J
    return res


def _lossy(sc: Scenario) -> bool:
    """Whether the radio drops lost messages at a Bernoulli rate above 0 (the one non-ideal
    radio the covariance covers; any other is refused by the analysis, naming the field)."""
    c = sc.comm
    return c.on_loss == "drop" and c.loss_model == "bernoulli" and float(c.loss) > 0.0


__all__ = [
    "FORMATION_ERROR_SAMPLES",
    "METHODS",
    "NotStableError",
    "SlotCovariance",
    "expected_formation_error",
    "consensus_state",
    "noise_covariance",
]
