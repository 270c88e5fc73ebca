"""Stability of the whole formation (paper §3.3, Eq. (26); docs/stability.md; errata E1,
E5 in docs/errata.md).

One UAV's closed loop is linearized about straight flight at the trim speed,
``x' = A x + B_a a + B_e e``, and the formation matrix is
``A_all = I_n ⊗ A − L ⊗ M(γ)`` with the in-degree Laplacian ``L``. Its spectrum is the
union of ``spec(A − λ_k M)`` over the Laplacian eigenvalues ``λ_k`` (Fax & Murray, IEEE
TAC 49(9), 2004), which is how ``method="decomposed"`` computes it; ``method="direct"``
is the paper's dense eigen-analysis of ``A_all``. The six rigid-motion eigenvalues (per
axis a position and a reference integrator of the λ = 0 block) are separated by
structure, never by being small. The analysis is the continuous-time linearization; the
simulator samples it with a zero-order hold at ``dt``. The difference is O(dt) but its
coefficient can be large (high velocity gain γ·λ: a case predicted stable can be unstable
at dt = 0.02 s); ``sampled=True`` analyses the sampled loop the simulator actually runs.

``γ`` may be any real number: the paper's printed Eq. (2) is ``γ → −γ`` (E1). The
derivation, the state ordering and measured numbers are in ``docs/stability.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .scenario import Scenario
from .spec import build_spec
from .topology import Topology

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]
IntArray = NDArray[np.int64]

METHODS = ("decomposed", "direct")
_METHOD = {"decomposed": _core.StabilityMethod.decomposed, "direct": _core.StabilityMethod.direct}

#: Number of rigid-motion eigenvalues (translation and uniform velocity change per axis).
RIGID_MOTION_COUNT: int = int(_core.RIGID_MOTION_COUNT)


@dataclass(frozen=True)
class StabilityReport:
    """Result of :func:`analyze_stability`.

    ``stable`` is True iff the graph has a directed spanning tree and every eigenvalue
    outside the rigid-motion set has real part below ``−tolerance``. ``max_real_part`` is
    the largest real part outside that set (the stability margin, 1/s; ``-inf`` when there
    is nothing outside it). ``eigenvalues`` holds all ``n × states_per_uav`` eigenvalues,
    the rigid-motion ones first; ``laplacian_index[k]`` is the index into
    ``laplacian_eigenvalues`` of the block eigenvalue ``k`` came from (decomposed method;
    −1 for the rigid ones and for the direct method).

    ``verdict`` says it in a word: ``"stable"``; ``"marginal"`` when the margin is within
    the tolerance of zero, or when the formation is stable but so slowly that its time
    constant ``1/|max_real_part|`` exceeds the run's ``duration`` (its errors do not decay
    within the run); ``"unstable"`` otherwise (also without a spanning tree)."""

    stable: bool
    max_real_part: float
    eigenvalues: ComplexArray
    rigid_motion_eigenvalues: ComplexArray
    laplacian_eigenvalues: ComplexArray
    has_spanning_tree: bool
    reason: str
    method: str
    gamma: float
    conversion: str
    sync_mode: str
    plant: str
    n: int
    states_per_uav: int
    spanning_tree_roots: list[int]
    marginal: bool
    spectral_radius: float
    tolerance: float
    critical_eigenvalue: complex | None
    critical_laplacian_eigenvalue: complex | None
    laplacian_index: IntArray
    course: float
    deflation_residual: float
    sampled: bool = False
    dt: float | None = None
    duration: float | None = None  # the scenario's run length [s], for the verdict
    # The radio analysed when it is not ideal (docs/stability.md, "A radio with a period and a
    # delay"): what it does in steps and the size of the lifted loop; None on the ideal radio.
    radio: str | None = None

    @property
    def time_constant(self) -> float:
        """``1/|max_real_part|`` [s]: how long the slowest mode takes to decay by e (inf at
        a zero margin, 0 when nothing lies outside the rigid motion)."""
        m = self.max_real_part
        if math.isinf(m):
            return 0.0
        return math.inf if m == 0.0 else 1.0 / abs(m)

    @property
    def verdict(self) -> str:
        """``"stable"``, ``"marginal"`` or ``"unstable"`` (see the class docstring)."""
        if not self.has_spanning_tree:
            return "unstable"
        if self.marginal:
            return "marginal"
        if not self.stable:
            return "unstable"
        if self.duration is not None and self.time_constant > self.duration:
            return "marginal"
        return "stable"

    def summary(self) -> str:
        """One line: the verdict, the margin and the time constant."""
        from .findings import duration_text

        if math.isinf(self.max_real_part):
            return f"{self.verdict} (nothing outside the rigid motion)"
        text = f"{self.verdict}, margin {self.max_real_part:.3g} 1/s"
        if self.max_real_part < 0:
            text += f" (time constant {duration_text(self.time_constant)}"
            if self.verdict == "marginal" and self.duration is not None and self.stable:
                text += f", longer than the run's {self.duration:g} s"
            text += ")"
        return text

    def __repr__(self) -> str:
        return (
            f"StabilityReport({self.summary()}; n={self.n}, gamma={self.gamma:g}, "
            f"method={self.method!r}{', sampled' if self.sampled else ''})"
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (complex numbers as ``[re, im]``; ``-inf`` as ``None``)."""

        def cplx(z: complex | None) -> list[float] | None:
            return None if z is None else [float(z.real), float(z.imag)]

        return {
            "stable": self.stable,
            "max_real_part": None if math.isinf(self.max_real_part) else self.max_real_part,
            "marginal": self.marginal,
            "reason": self.reason,
            "has_spanning_tree": self.has_spanning_tree,
            "spanning_tree_roots": list(self.spanning_tree_roots),
            "method": self.method,
            "sampled": self.sampled,
            "dt": self.dt,
            "radio": self.radio,
            "gamma": self.gamma,
            "plant": self.plant,
            "conversion": self.conversion,
            "sync_mode": self.sync_mode,
            "n": self.n,
            "states_per_uav": self.states_per_uav,
            "spectral_radius": self.spectral_radius,
            "tolerance": self.tolerance,
            "critical_eigenvalue": cplx(self.critical_eigenvalue),
            "critical_laplacian_eigenvalue": cplx(self.critical_laplacian_eigenvalue),
            "laplacian_eigenvalues": [cplx(z) for z in self.laplacian_eigenvalues],
            "rigid_motion_eigenvalues": [cplx(z) for z in self.rigid_motion_eigenvalues],
            "eigenvalues": [cplx(z) for z in self.eigenvalues],
        }

    def plot(self, ax: Any = None) -> Any:
        """The eigenvalues in the complex plane with the verdict (the ``[plot]`` extra;
        :func:`uavform.plots.stability_eigenvalues`). Returns the figure."""
        from .plots import stability_eigenvalues

        return stability_eigenvalues(self, ax=ax)


@dataclass(frozen=True)
class UavClosedLoop:
    """One UAV's linearized closed loop (``x' = A x + B_a a + B_e e``; see the module
    docstring). ``M(γ) = M0 + γ M1``; ``H`` is the paper's H^a (Eq. 24), ``G = H⁻¹``;
    ``rigid_basis`` spans the rigid-motion subspace (6 columns)."""

    A: FloatArray
    B_a: FloatArray
    B_e: FloatArray
    C_p: FloatArray
    C_g: FloatArray
    C_v: FloatArray
    M0: FloatArray
    M1: FloatArray
    H: FloatArray
    G: FloatArray
    rigid_basis: FloatArray
    state_names: list[str]
    course: float

    def M(self, gamma: float) -> FloatArray:
        return self.M0 + float(gamma) * self.M1


@dataclass(frozen=True)
class FormationModel:
    """The formation's linearized closed loop as an input-output system (see
    :func:`formation_model`): ``x' = A x + B d``, ``y = C x`` with ``A = A_all``.

    State: the ``n`` UAVs' closed-loop states, UAV-major (``states_per_uav`` each, names
    ``U<i>_<state>``). Inputs ``d``: an acceleration command added to each UAV's guidance
    output ``a_i`` (3 per UAV, ground axes x north, y east, z up, m/s²; ``B = I_n ⊗ B_a``).
    Outputs ``y``: each UAV's position deviation from its trim path, ``Δρ_i`` (3 per UAV,
    m; ``C = I_n ⊗ C_p``). The rigid motion makes the loop marginally stable: a common
    input moves the whole formation without bound."""

    A: FloatArray
    B: FloatArray
    C: FloatArray
    n: int
    states_per_uav: int
    state_names: list[str]
    input_names: list[str]
    output_names: list[str]

    @property
    def D(self) -> FloatArray:
        return np.zeros((self.C.shape[0], self.B.shape[1]))

    def to_control(self) -> Any:
        """``control.StateSpace`` of the loop with named signals (the ``[control]``
        extra)."""
        from ._extras import require

        ct = require("control", "control", "to_control needs python-control")
        return ct.ss(self.A, self.B, self.C, self.D, states=self.state_names,
                     inputs=self.input_names, outputs=self.output_names,
                     name="formation")  # fmt: skip


# --------------------------------------------------------------------------- inputs
def _check(scenario: Any) -> Scenario:
    """The type only: what the analysis supports (plant, sync mode, frame, leader, speed
    band) is checked once, by the C++ analysis, whose messages name the field."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    return scenario


def _over_radio(scenario: Any) -> bool:
    """Whether the scenario's radio is not ideal: the analyses then run on the lifted loop
    over it (:mod:`uavform.radio_loop`), which refuses what it does not cover."""
    from .radio_loop import radio_setting

    sc = _check(scenario)
    try:
        return radio_setting(sc.comm, float(sc.dt)) is not None
    except (TypeError, ValueError, ZeroDivisionError):
        return False  # not a valid scenario: the C++ checks say which field


def _finite(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a real number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} = {v} must be finite")
    return v


def _spec(scenario: Scenario, gamma: float | None) -> Any:
    sc = _check(scenario)
    if gamma is not None:
        sc = sc.copy()
        sc.guidance.gamma = _finite(gamma, "gamma")
    return build_spec(sc)


def _weights_scale(values: Any, name: str) -> FloatArray:
    arr = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D sequence of numbers")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: entries must be finite")
    return arr


# --------------------------------------------------------------------------- API
def analyze_stability(
    scenario: Scenario,
    method: str = "decomposed",
    *,
    gamma: float | None = None,
    course: float = 0.0,
    tolerance: float = 1e-9,
    sampled: bool = False,
) -> StabilityReport:
    """Eigen-analysis of the linearized formation (docs/stability.md).

    ``method``: ``"decomposed"`` (per Laplacian eigenvalue; scales to thousands of UAVs)
    or ``"direct"`` (dense eigenvalues of ``A_all``, the paper's Eq. (26)). ``gamma``
    overrides ``scenario.guidance.gamma`` (any real number; negative is the paper's printed
    sign, E1). ``course`` is the course of the equilibrium [rad]; the eigenvalues do not
    depend on it. A real part within ``±tolerance · max(1, spectral radius)`` of zero counts
    as marginal, i.e. not stable. Noise and saturation are not part of the linearization.

    ``sampled=True`` analyses the loop the simulator runs at ``scenario.dt`` (zero-order
    hold, Euler integrators); its eigenvalues ``z`` are reported as rates ``log(z)/dt``, so
    ``max_real_part`` keeps its meaning (1/s).

    A radio that is not ideal but deterministic — ``comm.period`` a whole number of steps,
    ``comm.delay`` and the links' delays, ``on_loss`` hold or drop, either ``placement``,
    dead reckoning on or off; no loss, jitter, range limit or events — is answered from
    the exact sampled loop over it (:func:`uavform.radio_loop.radio_stability`: the state
    lifted with the held messages, its map over one period; docs/stability.md, "A radio with
    a period and a delay"), whatever ``method`` and ``sampled`` say: the report has
    ``sampled=True``, ``method="lifted"``, ``radio`` set, and the eigenvalues as rates
    ``log(z)/(P dt)``. A random radio (loss, jitter, Gilbert–Elliott) is a ValueError naming
    the field (:func:`uavform.mean_square_stability` covers Bernoulli loss with ``drop``).
    """
    if method not in METHODS:
        raise ValueError(f"method: expected one of {', '.join(METHODS)}, got {method!r}")
    course = _finite(course, "course")
    tolerance = _finite(tolerance, "tolerance")
    if tolerance < 0:
        raise ValueError(f"tolerance = {tolerance} must be >= 0")
    if _over_radio(scenario):
        from .radio_loop import radio_stability

        g = None if gamma is None else _finite(gamma, "gamma")
        return radio_stability(scenario, gamma=g, course=course, tolerance=tolerance)
    spec = _spec(scenario, gamma)
    r = _core.analyze_stability(spec, _METHOD[method], course, tolerance, bool(sampled))
    lap = np.asarray(r.laplacian_eigenvalues, dtype=np.complex128)
    has_crit = r.critical_laplacian_index >= 0
    has_any = not math.isinf(r.max_real_part)
    return StabilityReport(
        stable=bool(r.stable),
        max_real_part=float(r.max_real_part),
        eigenvalues=np.asarray(r.eigenvalues, dtype=np.complex128),
        rigid_motion_eigenvalues=np.asarray(r.rigid_motion_eigenvalues, dtype=np.complex128),
        laplacian_eigenvalues=lap,
        has_spanning_tree=bool(r.has_spanning_tree),
        reason=str(r.reason),
        method=method,
        gamma=float(spec.gamma),
        conversion=scenario.guidance.conversion,
        sync_mode=scenario.sync.mode,
        plant=scenario.plant,
        n=scenario.n,
        states_per_uav=int(r.states_per_uav),
        spanning_tree_roots=[int(i) for i in r.spanning_tree_roots],
        marginal=bool(r.marginal),
        spectral_radius=float(r.spectral_radius),
        tolerance=float(r.tolerance),
        critical_eigenvalue=complex(r.critical_eigenvalue) if has_any else None,
        critical_laplacian_eigenvalue=complex(lap[r.critical_laplacian_index])
        if has_crit
        else None,
        laplacian_index=np.asarray(r.laplacian_index, dtype=np.int64),
        course=course,
        deflation_residual=float(r.deflation_residual),
        sampled=bool(r.sampled),
        dt=float(r.dt) if r.sampled else None,
        duration=float(spec.duration),
    )


def critical_gamma(
    scenario: Scenario,
    low: float = 0.0,
    high: float = 100.0,
    *,
    samples: int = 201,
    xtol: float = 1e-6,
    sampled: bool = False,
) -> float | None:
    """The smallest γ in ``[low, high]`` for which the formation is stable, or None.

    The margin need not be monotone in γ (too much velocity gain reaches the inner loop's
    bandwidth), so ``samples`` points are scanned and the first unstable→stable change is
    bisected to ``xtol · max(1, high − low)``; a stable window narrower than the scan step
    can be missed. Returns ``low`` itself when the formation is already stable there.
    ``sampled=True``: for the sampled loop at ``scenario.dt`` (see :func:`analyze_stability`).
    Over a radio that is not ideal, the lifted loop over it at every γ scanned (always
    sampled; each point costs one eigen-analysis of the lifted loop)."""
    low, high = _finite(low, "low"), _finite(high, "high")
    if not low < high:
        raise ValueError(f"critical_gamma: need low < high, got low = {low}, high = {high}")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise ValueError(f"samples = {samples!r} must be an integer >= 2")
    xtol = _finite(xtol, "xtol")
    if xtol <= 0:
        raise ValueError(f"xtol = {xtol} must be > 0")
    if _over_radio(scenario):
        from .radio_loop import critical_gamma_over_radio

        return critical_gamma_over_radio(scenario, low, high, int(samples), xtol)
    spec = _spec(scenario, None)
    out = _core.critical_gamma(spec, low, high, int(samples), xtol, 0.0, 1e-9, bool(sampled))
    return None if out is None else float(out)


def critical_leader_gain(
    scenario: Scenario,
    high: float = 2.0,
    *,
    samples: int = 201,
    xtol: float = 1e-6,
    sampled: bool = False,
) -> float | None:
    """The largest pinning gain of the virtual leader for which the formation is stable
    (docs/stability.md, "A virtual leader"): the leader's weights scaled so that the largest
    is b, ``samples`` gains scanned over (0, ``high``] and the first stable→unstable change
    bisected to ``xtol · max(1, high)``. None: stable up to ``high`` (the point mass is
    never limited); 0: not stable at the smallest gain scanned, or some UAV hears neither
    the leader nor anyone who does. The linear plant's limit is its inner loop's: the
    leader's velocity gain γ b asks for more than the loop can follow. ValueError without a
    leader. Over a radio that is not ideal, the lifted loop over it at every gain scanned
    (always sampled)."""
    high = _finite(high, "high")
    if not high > 0:
        raise ValueError(f"critical_leader_gain: high = {high} must be > 0")
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)) or samples < 2:
        raise ValueError(f"samples = {samples!r} must be an integer >= 2")
    xtol = _finite(xtol, "xtol")
    if xtol <= 0:
        raise ValueError(f"xtol = {xtol} must be > 0")
    if scenario.guidance.leader is None:
        raise ValueError("guidance.leader: critical_leader_gain needs a virtual leader")
    if _over_radio(scenario):
        from .radio_loop import critical_leader_gain_over_radio

        return critical_leader_gain_over_radio(scenario, high, int(samples), xtol)
    spec = _spec(scenario, None)
    out = _core.critical_leader_gain(spec, high, int(samples), xtol, 1e-9, bool(sampled))
    return None if out is None else float(out)


def consensus_condition(topology: Topology) -> float:
    """Yu, Chen & Cao (2010): double integrators ``ρ'' = a`` under the guidance law reach
    consensus iff the graph has a directed spanning tree, ``γ > 0`` and
    ``γ² > max_k Im(λ_k)² / (Re(λ_k) |λ_k|²)`` over the non-zero Laplacian eigenvalues.
    Returns that bound on γ² (0 for a real spectrum, e.g. undirected graphs), ``inf``
    without a spanning tree."""
    if not isinstance(topology, Topology):
        raise TypeError(f"topology: expected uavform.Topology, got {type(topology).__name__}")
    return float(_core.consensus_condition(topology._core))


def laplacian_eigenvalues(topology: Topology) -> ComplexArray:
    """Laplacian eigenvalues, computed per strongly connected component with the zeros
    (one per group that hears nobody outside it) exact and first."""
    if not isinstance(topology, Topology):
        raise TypeError(f"topology: expected uavform.Topology, got {type(topology).__name__}")
    return np.asarray(_core.laplacian_spectrum(topology._core).eigenvalues, dtype=np.complex128)


def stability_margins(
    scenario: Scenario,
    gammas: Sequence[float] | FloatArray,
    weights_scale: Any,
    *,
    sampled: bool = False,
) -> FloatArray:
    """Stability margin (largest real part outside the rigid motion, 1/s) for every pair of
    ``gammas`` (rows) and ``weights_scale`` (columns; factors on all weights ``a_ij``).
    Over a radio that is not ideal, the lifted loop's (always sampled)."""
    g = _weights_scale(gammas, "gammas")
    s = _weights_scale(weights_scale, "weights_scale")
    if np.any(s <= 0):
        raise ValueError("weights_scale: entries must be > 0")
    if _over_radio(scenario):
        from .radio_loop import margin

        return np.array([[margin(scenario, gamma=float(a), weights_scale=float(b)) for b in s]
                         for a in g])  # fmt: skip
    spec = _spec(scenario, None)
    return np.asarray(_core.stability_margins(spec, g, s, 0.0, 1e-9, bool(sampled)))


def closed_loop_model(scenario: Scenario, course: float = 0.0) -> UavClosedLoop:
    """The per-UAV linearization the analysis uses (matrices as numpy arrays)."""
    spec = _spec(scenario, None)
    m = _core.linearize_uav(spec, _finite(course, "course"))
    return UavClosedLoop(
        A=np.asarray(m.A), B_a=np.asarray(m.B_a), B_e=np.asarray(m.B_e),
        C_p=np.asarray(m.C_p), C_g=np.asarray(m.C_g), C_v=np.asarray(m.C_v),
        M0=np.asarray(m.M0), M1=np.asarray(m.M1), H=np.asarray(m.H), G=np.asarray(m.G),
        rigid_basis=np.asarray(m.rigid_basis), state_names=list(m.state_names),
        course=float(m.course),
    )  # fmt: skip


def formation_matrix(scenario: Scenario, course: float = 0.0) -> FloatArray:
    """``A_all = I_n ⊗ A − L ⊗ M(γ)`` (dense, ``n·states_per_uav`` square)."""
    spec = _spec(scenario, None)
    return np.asarray(_core.formation_matrix(spec, _finite(course, "course")))


def formation_model(scenario: Scenario, course: float = 0.0) -> FormationModel:
    """The formation's closed loop linearized about straight flight at ``course`` [rad],
    with acceleration inputs and position outputs per UAV (:class:`FormationModel`;
    ``.to_control()`` gives a ``control.StateSpace``). Same support as
    :func:`analyze_stability`; its eigenvalues are those of :func:`formation_matrix`."""
    m = closed_loop_model(scenario, course)
    A = formation_matrix(scenario, course)
    n, nx = scenario.n, m.A.shape[0]
    eye = np.eye(n)
    axes = ("x", "y", "z")
    return FormationModel(
        A=A,
        B=np.asarray(np.kron(eye, m.B_a), dtype=np.float64),
        C=np.asarray(np.kron(eye, m.C_p), dtype=np.float64),
        n=n,
        states_per_uav=nx,
        state_names=[f"U{i + 1}_{s}" for i in range(n) for s in m.state_names],
        input_names=[f"U{i + 1}_a_{k}" for i in range(n) for k in axes],
        output_names=[f"U{i + 1}_rho_{k}" for i in range(n) for k in axes],
    )


__all__ = [
    "METHODS",
    "FormationModel",
    "RIGID_MOTION_COUNT",
    "critical_leader_gain",
    "StabilityReport",
    "UavClosedLoop",
    "analyze_stability",
    "closed_loop_model",
    "consensus_condition",
    "critical_gamma",
    "formation_matrix",
    "formation_model",
    "laplacian_eigenvalues",
    "stability_margins",
]
