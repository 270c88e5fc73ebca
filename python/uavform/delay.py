"""The delay margin of the formation: the smallest uniform message delay at which the
linearized loop loses its stability (docs/design.md, "The delay margin").

One UAV's closed loop, linearized as for the stability analysis (docs/stability.md), is
``x' = A x + B u`` with the coupling ``u = −Σ_j a_ij K (x_i − x_j)``: ``B K = M`` (the
guidance gain ``K = C_g + γ C_v`` into ``B_a`` and, with the estimator, ``C_g + c C_v`` into
``B_e``). With a delay τ on the messages:

* ``placement = "all"`` (the receiver's own states ride along with each message): the whole
  coupling is delayed, ``x' = (I ⊗ A) x − (L ⊗ M) x(t − τ)``, which decomposes over the
  Laplacian eigenvalues μ into ``x' = A x − μ M x(t − τ)``;
* ``"transmitted"`` (the receiver's own state now, the neighbour's as sent): ``x' = (I ⊗ A −
  D ⊗ M) x + (Adj ⊗ M_τ) x(t − τ)``, dense. Dead reckoning (``comm.extrapolate``) makes the
  received position ``ρ_j(t − τ) + τ ρ̇_j(t − τ)``: ``M_τ`` is ``M`` with ``K``'s position
  part ``C_g`` replaced by ``C_g + τ C_v``.

A root crosses the imaginary axis at ``s = jω`` for the delays τ with ``ν e^{−jωτ} = 1``,
ν an eigenvalue of ``K₁ (jωI − A₀)⁻¹ B₁`` of modulus 1 (``A₁ = B₁ K₁``; the nonzero
eigenvalues of ``(jωI − A₀)⁻¹ A₁``): τ = arg(ν)/ω, arg in [0, 2π) (the frequency sweep of
Chen, Gu & Nett, 1995). For ``all`` that matrix is ``−μ G(jω)`` with ``G = K (jωI − A)⁻¹ B``
the same for every μ, so the sweep is done once for any number of UAVs. τ* is the smallest
crossing delay; with dead reckoning, where the crossing delays depend on τ through ``M_τ``,
it is the smallest τ that is a crossing delay of the loop with ``M_τ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from .covariance import NotStableError
from .scenario import Scenario
from .scenario.comm import Comm
from .spec import build_spec
from .stability import analyze_stability, laplacian_eigenvalues

PLACEMENTS = ("transmitted", "all")
#: ``transmitted`` is dense: its matrices have n × (states per UAV) rows.
TRANSMITTED_MAX_N = 40
#: The frequency grid of the sweep [rad/s] (log-spaced) and the bisection's relative width.
OMEGA_MIN, OMEGA_MAX, OMEGA_SAMPLES = 1e-3, 1e3, 1200
_XTOL = 1e-12


@dataclass(frozen=True)
class DelayMargin:
    """:func:`delay_margin`: ``tau`` [s] the smallest uniform delay at which the loop has a
    root on the imaginary axis (inf: no delay destabilizes it), ``frequency`` [rad/s] of that
    root, ``laplacian_eigenvalue`` μ of its block (``all``; None for ``transmitted``), and
    the ``placement`` and ``extrapolate`` analysed. ``sampled``: the margin of the sampled loop
    with the delay in whole steps (``steps`` of ``dt``: the smallest delay the simulator flies
    unstably), not of the continuous one."""

    tau: float
    frequency: float | None
    laplacian_eigenvalue: complex | None
    placement: str
    extrapolate: bool
    sampled: bool = False
    steps: int | None = None

    def summary(self) -> str:
        if math.isinf(self.tau):
            return f"delay margin: none (no uniform delay destabilizes; placement {self.placement})"
        mu = (
            ""
            if self.laplacian_eigenvalue is None
            else f", mode mu = {self.laplacian_eigenvalue:.4g}"
        )
        dr = ", dead reckoning" if self.extrapolate else ""
        at = "" if self.frequency is None else f" at {self.frequency:.4g} rad/s"
        how = f", sampled: {self.steps} steps" if self.sampled else ""
        return f"delay margin tau* = {self.tau:.4g} s{at}{mu} (placement {self.placement}{dr}{how})"


def _loop(spec: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, K, K_v, M_a) of one UAV: ``M = B K``; ``K_v`` the velocity rows, C_v per block of
    K (the part dead reckoning adds to the position part, per second of delay); ``M_a = B_a
    (C_g + γ C_v)`` the guidance's part of M, the one a virtual leader's term enters."""
    m = _core.linearize_uav(spec, 0.0)
    A = np.asarray(m.A)
    Cg, Cv = np.asarray(m.C_g), np.asarray(m.C_v)
    Ba, Be = np.asarray(m.B_a), np.asarray(m.B_e)
    Ma = Ba @ (Cg + m.gamma * Cv)
    if np.any(Be != 0.0):  # the estimator: its sync error is formed from the messages too
        B = np.hstack([Ba, Be])
        K = np.vstack([Cg + m.gamma * Cv, Cg + spec.sync_c * Cv])
        Kv = np.vstack([Cv, Cv])
    else:
        B, K, Kv = Ba, Cg + m.gamma * Cv, Cv
    M = np.asarray(m.M(m.gamma))
    if not np.allclose(B @ K, M, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(M).max())):
        raise RuntimeError("delay_margin: the coupling does not factor as M = B K")
    return A, B, K, Kv, Ma


class _Resolvent:
    """ω ↦ K (jωI − A0)⁻¹ B. With A0 = V Λ V⁻¹ well conditioned, (jωI − A0)⁻¹ = V
    diag(1/(jω − λ)) V⁻¹, so each ω costs one product of the thin factors; else a solve."""

    def __init__(self, A0: np.ndarray, B: np.ndarray) -> None:
        self.A0, self.B = A0, B
        lam, V = np.linalg.eig(A0)
        self.diagonal = bool(np.linalg.cond(V) < 1e8)
        if self.diagonal:
            self.lam, self.V, self.VB = lam, V, np.linalg.solve(V, B)
        self._K: np.ndarray | None = None
        self._KV = np.empty(0)

    def __call__(self, K: np.ndarray, w: float, s: complex | None = None) -> np.ndarray:
        z = 1j * w if s is None else s  # at s = jω, or at any s given
        if self.diagonal:
            if self._K is not K:  # the same gain over a sweep: its product once
                self._K, self._KV = K, K @ self.V
            return (self._KV / (z - self.lam)[None, :]) @ self.VB
        n = self.A0.shape[0]
        return K @ np.linalg.solve(z * np.eye(n) - self.A0, self.B)

    def many(self, K: np.ndarray, zs: np.ndarray) -> np.ndarray:
        """The same at each s of ``zs``: shape (len(zs), m, m)."""
        if not self.diagonal:
            return np.stack([self(K, 0.0, complex(z)) for z in zs])
        KV = K @ self.V
        out = np.empty((zs.size, K.shape[0], self.B.shape[1]), dtype=np.complex128)
        for at in range(0, zs.size, 1024):  # blocks of frequencies: bounded memory
            d = 1.0 / (zs[at : at + 1024, None] - self.lam[None, :])
            out[at : at + 1024] = np.einsum("ik,fk,kj->fij", KV, d, self.VB, optimize=True)
        return out


def _tracks(eig_at: Any, omega: np.ndarray, first: np.ndarray | None = None) -> np.ndarray:
    """The eigenvalues of ``eig_at(ω)`` along the grid, each column one eigenvalue followed
    from ω to ω (matched to the nearest of the previous ones), so that a crossing of a
    modulus is seen even where another eigenvalue crosses it the other way at once.
    ``first``: the eigenvalues at every ω already computed (rows), to be matched only."""
    from scipy.optimize import linear_sum_assignment

    raw = first if first is not None else np.stack([eig_at(w) for w in omega])
    out = np.empty_like(raw)
    out[0] = raw[0]
    for q in range(1, omega.size):
        _, col = linear_sum_assignment(np.abs(out[q - 1][:, None] - raw[q][None, :]))
        out[q] = raw[q][col]
    return out


def _crossings(
    eig_at: Any, omega: np.ndarray, tracks: np.ndarray, level: float
) -> list[tuple[float, complex]]:
    """(ω, ν) where a tracked eigenvalue ν crosses the modulus ``level``, bisected in ω
    (at each midpoint the eigenvalue nearest the bracket's is followed)."""
    out = []
    d = np.abs(tracks) - level
    for q, k in zip(*np.nonzero(d[:-1] * d[1:] <= 0.0), strict=True):
        if d[q, k] == 0.0 and d[q + 1, k] == 0.0:
            continue
        lo, hi = omega[q], omega[q + 1]
        v_lo, v_hi = tracks[q, k], tracks[q + 1, k]
        below = abs(v_lo) < level
        while hi - lo > _XTOL * hi:
            mid = math.sqrt(lo * hi)
            e = eig_at(mid)
            v = e[int(np.argmin(np.abs(e - 0.5 * (v_lo + v_hi))))]
            if (abs(v) < level) == below:
                lo, v_lo = mid, v
            else:
                hi, v_hi = mid, v
        out.append((math.sqrt(lo * hi), complex(0.5 * (v_lo + v_hi))))
    return out


def _tau(omega: float, nu: complex) -> float:
    """The smallest τ ≥ 0 with ν e^{−jωτ} = |ν|: arg ν in [0, 2π), over ω."""
    return (math.atan2(nu.imag, nu.real) % (2.0 * math.pi)) / omega


def _all(spec: Any, sc: Scenario) -> tuple[float, float | None, complex | None]:
    A, B, K, _, _ = _loop(spec)
    lap = laplacian_eigenvalues(sc.topology)
    mus = lap[np.abs(lap) > 0.0]
    omega = np.geomspace(OMEGA_MIN, OMEGA_MAX, OMEGA_SAMPLES)
    cache: dict[float, np.ndarray] = {}
    G = _Resolvent(A, B)

    def g_eigs(w: float) -> np.ndarray:
        if w not in cache:
            cache[w] = np.linalg.eigvals(G(K, w))
        return cache[w]

    tracks = _tracks(g_eigs, omega)  # (ω, m): the eigenvalues of G(jω), followed
    best: tuple[float, float | None, complex | None] = (math.inf, None, None)
    for mu in mus:  # both of a conjugate pair: their crossings have arg ±
        for w, g in _crossings(g_eigs, omega, tracks, 1.0 / abs(mu)):
            tau = _tau(w, complex(-mu * g))
            if tau < best[0]:
                best = (tau, w, complex(mu))
    return best


def _rhp_roots(R: _Resolvent, K1: np.ndarray, tau: float, sigma: float = 1e-7) -> int:
    """The number of roots of det(sI − A0 − B1 K1 e^{−sτ}) with Re s > σ, A0 stable (the
    loop's rigid-motion roots at s = 0 are left out by the small σ): by the argument
    principle, minus the winding of f(s) = det(I − K1 (sI − A0)⁻¹ B1 e^{−sτ}) along
    s = σ + jω, ω ≥ 0, in units of π (f(σ − jω) is its conjugate and f → 1 far out). The
    grid resolves the delay's turn (steps below π/(16 τ)) and the loop's own frequencies, and
    is refined where f turns by more than π/8 or |f| changes by more than a factor of 2
    between neighbours (a root close to the contour)."""
    m = K1.shape[0]

    def f(w: float) -> complex:
        z = sigma + 1j * w
        return complex(np.linalg.det(np.eye(m) - R(K1, w, z) * np.exp(-z * tau)))

    # Far out, m |T| < 1/2 keeps f within a disc about 1 that holds no zero: nothing turns.
    top = OMEGA_MAX
    far = np.geomspace(OMEGA_MAX, 1e-2, 200)
    big = np.flatnonzero(m * np.linalg.norm(R.many(K1, 1j * far), 2, axis=(1, 2)) >= 0.5)
    if big.size:
        top = float(far[big[0]])
    step = math.pi / (16.0 * max(tau, 1e-9))
    grid = np.union1d(np.geomspace(sigma / 10, top, 800), np.arange(0.0, top, step)[:200000])
    grid = np.concatenate([[0.0], grid[grid > 0.0]])
    zs = sigma + 1j * grid
    vals = np.linalg.det(np.eye(m)[None] - R.many(K1, zs) * np.exp(-zs * tau)[:, None, None])
    vals = vals.astype(complex).tolist()
    turn = 0.0
    pts = list(zip(grid.tolist(), vals, strict=True))
    stack = list(zip(pts[:-1], pts[1:], strict=True))[::-1]
    while stack:
        (w0, f0), (w1, f1) = stack.pop()
        d = math.atan2((f1 * f0.conjugate()).imag, (f1 * f0.conjugate()).real)
        # A root near the contour turns f by about π over a short span and dips |f|: a turn
        # above π/8, or |f| changing by more than half between neighbours, is refined, so that
        # a turn of nearly 2π is never read as a small one.
        ratio = abs(f1) / max(abs(f0), 1e-300)
        steep = abs(d) > math.pi / 8 or not 1 / 4.0 < ratio < 4.0
        if steep and w1 - w0 > 1e-12 * max(1.0, w1):
            wm = 0.5 * (w0 + w1)
            fm = f(wm)
            stack.append(((wm, fm), (w1, f1)))
            stack.append(((w0, f0), (wm, fm)))
            continue
        turn += d
    return int(round(-turn / math.pi))


def _dense(spec: Any, sc: Scenario, where: str, extrapolate: bool) -> tuple[float, float | None]:
    """The dense loop ``x' = A0 x + B1 K1 x(t − τ)`` of the whole formation: ``transmitted``
    (``A0 = I ⊗ A − D ⊗ M``, ``B1 = Adj ⊗ B``) or, with a virtual leader, ``all`` (``A0 =
    I ⊗ A``, ``B1 = −L ⊗ B``); a leader adds its undelayed term ``−diag(b) ⊗ M_a`` to A0."""
    A, B, K, Kv, Ma = _loop(spec)
    adj = sc.topology.adjacency
    leader = sc.guidance.leader
    b = np.zeros(sc.n) if leader is None else np.asarray(leader.weights, dtype=np.float64)
    if leader is None:
        # A UAV that hears nobody is not moved by the messages: its states only drive the
        # others, and its own loop (the rigid motion) is the same at any delay. It is left
        # out. With a leader every UAV is kept (one that hears nobody follows the leader).
        keep = np.flatnonzero(adj.sum(axis=1) > 0.0)
    else:
        keep = np.arange(sc.n)
    deg = np.diag(adj.sum(axis=1)[keep])
    adj = adj[np.ix_(keep, keep)]
    n = keep.size
    A0 = np.kron(np.eye(n), A) - np.kron(np.diag(b[keep]), Ma)
    if where == "transmitted":
        A0 = A0 - np.kron(deg, B @ K)
        R = _Resolvent(A0, np.kron(adj, B))
    else:
        R = _Resolvent(A0, np.kron(adj - deg, B))  # −L ⊗ B
    omega = np.geomspace(OMEGA_MIN, OMEGA_MAX, OMEGA_SAMPLES)

    def gain(tau_k: float) -> np.ndarray:
        return np.kron(np.eye(n), K + tau_k * Kv if extrapolate else K)

    def crossing(K1: np.ndarray, near: float | None = None) -> tuple[float, float | None]:
        """The smallest crossing delay and its frequency; with ``near``, the crossing delay
        (τ + 2πk/ω over k ≥ 0) nearest to it."""

        def eig_at(w: float) -> np.ndarray:
            return np.linalg.eigvals(R(K1, w))

        best: tuple[float, float | None] = (math.inf, None)
        raw = np.linalg.eigvals(R.many(K1, 1j * omega))  # every ω at once
        for w, nu in _crossings(eig_at, omega, _tracks(eig_at, omega, raw), 1.0):
            tau = _tau(w, nu)
            if near is not None:
                tau += 2.0 * math.pi / w * max(0, round((near - tau) * w / (2.0 * math.pi)))
                if abs(tau - near) < abs(best[0] - near):
                    best = (tau, w)
            elif tau < best[0]:
                best = (tau, w)
        return best

    if not extrapolate:
        return crossing(gain(0.0))
    # With dead reckoning the loop itself changes with τ. The root count brackets the first τ
    # at which a root is in the right half-plane (steps of 20 % from 0.02 s, then bisection to
    # 10⁻⁴ relative). Near the boundary the root that crosses is close to the contour and the
    # count's grid can misread it, so τ* is then pinned on that root itself: found by Newton's
    # method (on the eigenvalue of I − K R B1 e^{−sτ} nearest 0) from the deepest dip of |f| on
    # the axis, followed in τ by the secant method on its real part to 10⁻¹⁰ relative in τ.
    unstable = lambda t: _rhp_roots(R, gain(t), t) > 0  # noqa: E731
    lo, hi = 0.0, 0.02
    while not unstable(hi):
        lo, hi = hi, hi * 1.2
        if hi > 1e3:
            return (math.inf, None)
    while hi - lo > 1e-4 * max(1.0, hi):
        mid = 0.5 * (lo + hi)
        if unstable(mid):
            hi = mid
        else:
            lo = mid
    try:
        root = _critical_root(R, gain, hi)
    except (np.linalg.LinAlgError, OverflowError, ZeroDivisionError):
        root = None  # Newton's or the secant's iterate left the region where they converge
    if root is not None and abs(root[0] - hi) < 0.05 * hi:
        return root
    tau_f, w = crossing(gain(hi), near=hi)
    return (hi, w if w is not None and abs(tau_f - hi) < 1e-3 * max(1.0, hi) else None)


def _critical_root(R: _Resolvent, gain: Any, tau0: float) -> tuple[float, float] | None:
    """(τ, ω) where the root of det(sI − A0 − B1 K(τ) e^{−sτ}) nearest the imaginary axis at
    τ0 reaches it (Newton in s, secant in τ on Re s); None when either does not converge."""
    m = gain(tau0).shape[0]

    def mu(s: complex, t: float) -> complex:
        """The eigenvalue of I − K R(s) B1 e^{−sτ} nearest 0: a root of the loop is a zero of
        it, a simple one also where the root is a double one with two eigenvectors (as on a
        graph with a repeated Laplacian eigenvalue), where the determinant's zero is double."""
        e = np.linalg.eigvals(np.eye(m) - R(gain(t), 0.0, s) * np.exp(-s * t))
        return complex(e[int(np.argmin(np.abs(e)))])

    def newton(s: complex, t: float) -> complex | None:
        for _ in range(40):
            h = 1e-7 * max(1.0, abs(s))
            f0 = mu(s, t)
            d = (mu(s + h, t) - f0) / h
            if d == 0.0:
                return None
            step = f0 / d
            s -= step
            if not (math.isfinite(s.real) and math.isfinite(s.imag)) or abs(s) > 1e4:
                return None
            # A double root's two eigenvalues near 0 trade places at about 1e-9: the limit.
            if abs(step) < 1e-10 * max(1.0, abs(s)):
                return s
        return s if abs(mu(s, t)) < 1e-7 else None

    omega = np.geomspace(1e-3, 1e2, 4000)
    vals = np.abs(np.linalg.det(np.eye(m)[None] - R.many(gain(tau0), 1j * omega)
                                * np.exp(-1j * omega * tau0)[:, None, None]))  # fmt: skip
    # The deepest local dip of |f| (the rigid motion's roots at s = 0 make |f| small at the
    # grid's low end, which is no dip).
    dips = np.flatnonzero((vals[1:-1] < vals[:-2]) & (vals[1:-1] < vals[2:])) + 1
    if dips.size == 0:
        return None
    s = newton(1j * float(omega[dips[int(np.argmin(vals[dips]))]]), tau0)
    if s is None:
        return None
    t0, t1 = tau0, tau0 * (1.0 + 1e-3)
    s1 = newton(s, t1)
    if s1 is None:
        return None
    r0, r1 = s.real, s1.real
    for _ in range(50):
        if r1 == r0:
            return None
        t2 = t1 - r1 * (t1 - t0) / (r1 - r0)
        if not 0.5 * tau0 < t2 < 2.0 * tau0:
            return None
        s2 = newton(s1, t2)
        if s2 is None:
            return None
        t0, r0, t1, r1, s1 = t1, r1, t2, s2.real, s2
        if abs(t1 - t0) < 1e-10 * t1:
            return (t1, abs(s1.imag))
    return None


def delay_margin(
    scenario: Scenario, placement: str | None = None, *, sampled: bool = False
) -> DelayMargin:
    """The delay margin τ* [s] of ``scenario``'s linearized formation: the smallest uniform
    message delay at which it has a root on the imaginary axis (docs/design.md).

    ``placement`` (``"transmitted"`` or ``"all"``; None: the scenario's
    ``comm.placement``) says what is delayed; ``comm.extrapolate`` (dead reckoning) is
    honoured for ``transmitted`` (``all`` carries the receiver's own states along and is not
    extrapolated). The scenario's own ``comm`` settings otherwise do not enter: the loop is
    that of the ideal radio with the delay added. Plants ``linear`` and ``point_mass``, sync
    ``off`` and ``estimator`` (as :func:`analyze_stability`). ``all`` is decomposed over the
    Laplacian (any number of UAVs); ``transmitted`` is dense, up to
    :data:`TRANSMITTED_MAX_N` UAVs. A virtual leader's term (the UAV's own state against the
    planned path) is not delayed; with one the loop is dense for both placements.
    :class:`NotStableError` when the formation is not stable without delay.

    ``sampled=True``: the loop the simulator runs, with the delay in whole steps of ``dt``
    (the exact sampled loop lifted with the messages in flight, docs/stability.md, "A radio
    with a period and a delay"): the smallest number of steps at which it is not stable,
    searched from the continuous margin outwards. Exact for the simulator, and slower (the
    lifted state grows with the delay: about 7 s per step count near the paper's 3.9 s)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    where = placement if placement is not None else scenario.comm.placement
    if where not in PLACEMENTS:
        raise ValueError(f"placement: expected one of {', '.join(PLACEMENTS)}, got {where!r}")
    extrapolate = bool(scenario.comm.extrapolate) and where == "transmitted"
    leader = scenario.guidance.leader is not None
    ideal = scenario.copy()
    ideal.comm = Comm(placement=scenario.comm.placement, extrapolate=scenario.comm.extrapolate)
    rep = analyze_stability(ideal)
    if not rep.stable:
        raise NotStableError(f"delay_margin: not stable without delay: {rep.reason}")
    spec = build_spec(ideal)
    if where == "all" and not leader:
        tau, w, mu = _all(spec, ideal)
        if sampled:
            return _sampled(ideal, where, False, tau)
        return DelayMargin(tau, w, mu, where, False)
    if scenario.n > TRANSMITTED_MAX_N:
        what = "with a virtual leader" if leader else "'transmitted'"
        raise ValueError(
            f"placement: {what} the loop is analysed densely, up to {TRANSMITTED_MAX_N} UAVs "
            f"(this scenario has {scenario.n}); 'all' without a leader is decomposed for any "
            "number"
        )
    tau, w = _dense(spec, ideal, where, extrapolate)
    if sampled:
        return _sampled(ideal, where, extrapolate, tau)
    return DelayMargin(tau, w, None, where, extrapolate)


def _sampled(sc: Scenario, where: str, extrapolate: bool, tau: float) -> DelayMargin:
    """The sampled loop's margin in whole steps, from the continuous margin ``tau`` outwards."""
    if math.isinf(tau):
        return DelayMargin(math.inf, None, None, where, extrapolate, True, None)
    dt = float(sc.dt)

    def report(steps: int) -> Any:
        s = sc.copy()
        s.comm = Comm(placement=where, extrapolate=sc.comm.extrapolate, delay=steps * dt,
                      max_age=math.inf)  # fmt: skip
        return analyze_stability(s)

    steps = max(1, round(tau / dt))
    rep = report(steps)
    if rep.stable:
        while rep.stable:
            steps += 1
            rep = report(steps)
    else:
        while steps > 1:
            below = report(steps - 1)
            if below.stable:
                break
            steps, rep = steps - 1, below
    z = rep.critical_eigenvalue
    w = None if z is None else abs(float(np.imag(z)))
    return DelayMargin(steps * dt, w, None, where, extrapolate, True, steps)


__all__ = ["PLACEMENTS", "TRANSMITTED_MAX_N", "DelayMargin", "delay_margin"]
