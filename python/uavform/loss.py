"""Mean-square stability of the formation under packet loss (docs/design.md, "Packet loss").

With ``comm.on_loss = "drop"``, Bernoulli loss p and a message every step, the receiver
leaves out each link whose message of the step was lost. The sampled loop (the one the
simulator runs, docs/stability.md §5) is then

    x_{k+1} = (Φ0 + Σ_l θ_{l,k} Φ_l) x_k,    θ_{l,k} ~ Bernoulli(1 − p), independent,

with Φ0 = I ⊗ F and, for the link l from UAV j to UAV i of weight a_l,
Φ_l = −a_l e_i (e_i − e_j)ᵀ ⊗ M^d (M^d the sampled coupling, docs/stability.md). Its
mean is Φ̄ = Φ0 + (1 − p) Σ_l Φ_l = I ⊗ F − (1 − p) L ⊗ M^d, and the second moment
X_k = E[x_k x_kᵀ] evolves by

    X_{k+1} = T(X_k) = Φ̄ X_k Φ̄ᵀ + p (1 − p) Σ_l Φ_l X_k Φ_lᵀ.

Every Φ(θ) maps the rigid motion 1 ⊗ U into itself, so in an orthonormal basis [Q1 Q2] with
Q1 spanning it each is block triangular, and the disagreement evolves by Q2ᵀ Φ(θ) Q2. The
formation is mean-square stable iff the spectral radius of T restricted to the
disagreement is below 1 (Costa, Fragoso & Marques, "Discrete-time Markov jump linear
systems", 2005, for the i.i.d. case). T is applied without forming its matrix and its
spectral radius is found through a small matrix of the loss terms' rank (below).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _core
from .scenario import Scenario
from .scenario.comm import Comm
from .spec import build_spec

#: Disagreement states beyond which T (their square) is not iterated: about 2.5e5 entries.
MAX_STATES = 500


@dataclass(frozen=True)
class MeanSquareStability:
    """:func:`mean_square_stability`: the spectral radius of the second-moment operator on
    the disagreement (per step of ``dt``), the verdict (``stable``: below 1), the loss
    probability, and ``mean_radius``, the spectral radius of the mean loop Φ̄ on the
    disagreement, squared (what the radius would be without the variance term)."""

    spectral_radius: float
    stable: bool
    loss: float
    mean_radius: float
    dt: float

    @property
    def rate(self) -> float:
        """The mean-square decay rate [1/s]: log(radius) / (2 dt) (negative when stable)."""
        return math.log(self.spectral_radius) / (2.0 * self.dt)

    def summary(self) -> str:
        verdict = "mean-square stable" if self.stable else "NOT mean-square stable"
        return (
            f"{verdict} at loss {self.loss:g}: spectral radius {self.spectral_radius:.6f} per "
            f"step (rate {self.rate:.4g} 1/s; the mean loop alone {self.mean_radius:.6f})"
        )


def _check_radio(sc: Scenario) -> float:
    c = sc.comm
    if c.on_loss != "drop":
        raise ValueError("comm.on_loss: mean_square_stability covers 'drop' (a lost message is "
                         "left out); with 'hold' the receiver keeps the old one")  # fmt: skip
    if c.loss_model != "bernoulli":
        raise ValueError("comm.loss_model: mean_square_stability covers 'bernoulli' loss")
    for key in ("delay", "jitter"):
        if float(getattr(c, key)) != 0.0:
            raise ValueError(f"comm.{key}: mean_square_stability covers messages that arrive "
                             "in their own step (0)")  # fmt: skip
    if float(c.period) not in (0.0, float(sc.dt)):
        raise ValueError("comm.period: mean_square_stability covers a message every step")
    if c.links:
        raise ValueError("comm.links: mean_square_stability covers one loss for every link")
    if not math.isinf(float(c.range)):
        raise ValueError("comm.range: mean_square_stability covers an unlimited range")
    p = float(c.loss)
    if not 0.0 <= p < 1.0:
        raise ValueError(f"comm.loss = {p} must lie in [0, 1)")
    return p


@dataclass(frozen=True)
class _Loop:
    """The sampled loop under Bernoulli link loss p on the reduced state z (the disagreement,
    or the whole state with a leader; with a shaped position error its states appended):
    ``z⁺ = (Ā + Σ_l (θ_l − (1 − p)) A_l) z + noise``, the noise's second moment ``noise``
    (its share through the lost links included), and ``slots`` the slot errors' map from z."""

    mean: np.ndarray
    parts: list[np.ndarray]
    noise: np.ndarray
    slots: np.ndarray
    dt: float


def _loop(sc: Scenario, course: float, p: float, noise: bool) -> _Loop:
    """The loop of docs/design.md, "Packet loss", from one UAV's share of the sampled noise
    loop (``_core.noise_loop_parts``): per link l from j to i of weight a_l the parts
    ``Φ_l = −a_l e_i (e_i − e_j)ᵀ ⊗ M^d`` and ``Γ_l = −a_l e_i (e_i − e_j)ᵀ ⊗ E_cpl``; a
    virtual leader's term ``−b_i (M_leader x_i + E_ldr w_i)`` is not lost (it is no message)."""
    ideal = sc.copy()
    ideal.comm = Comm()
    spec = build_spec(ideal)
    q = _core.noise_loop_parts(spec, course)
    F, M, Ml = np.asarray(q.F), np.asarray(q.M), np.asarray(q.M_leader)
    loc, cpl, ldr = np.asarray(q.local), np.asarray(q.coupled), np.asarray(q.leader)
    n, nx = sc.n, F.shape[0]
    lap = sc.topology.laplacian
    leader = sc.guidance.leader
    if leader is None:
        U = np.kron(np.ones((n, 1)), np.asarray(q.rigid_basis))
        Qf, _ = np.linalg.qr(U, mode="complete")
        Q2 = Qf[:, U.shape[1] :]
        b = np.zeros(n)
    else:  # the leader pins the rigid motion: nothing to quotient
        Q2 = np.eye(n * nx)
        b = np.asarray(leader.weights, dtype=np.float64)
    mean = (
        Q2.T @ (np.kron(np.eye(n), F) - (1.0 - p) * np.kron(lap, M) - np.kron(np.diag(b), Ml)) @ Q2
    )
    gam = Q2.T @ (
        np.kron(np.eye(n), loc) - (1.0 - p) * np.kron(lap, cpl) - np.kron(np.diag(b), ldr)
    )
    parts, gparts = [], []
    for j, i, w in sc.topology.edges:
        rows = Q2[i * nx : (i + 1) * nx]  # Q2ᵀ (−E ⊗ ·) through UAV i's rows and i's, j's columns
        cols = np.vstack([Q2[i * nx : (i + 1) * nx], Q2[j * nx : (j + 1) * nx]])
        parts.append(rows.T @ (np.hstack([-w * M, w * M]) @ cols))
        g = np.zeros((Q2.shape[1], 6 * n))
        g[:, 6 * i : 6 * i + 6] = -w * (rows.T @ cpl)
        g[:, 6 * j : 6 * j + 6] = w * (rows.T @ cpl)
        gparts.append(g)
    center = np.eye(n) - 1.0 / n
    slots = np.kron(center, np.asarray(q.C_p)) @ Q2
    var = p * (1.0 - p)
    pos = np.concatenate([np.arange(6 * i, 6 * i + 3) for i in range(n)])
    vel = pos + 3
    if not noise:
        return _Loop(mean, parts, np.zeros_like(mean), slots, float(spec.dt))

    def second(cols: np.ndarray, std: float) -> np.ndarray:
        out = std**2 * gam[:, cols] @ gam[:, cols].T
        for g in gparts:
            out += var * std**2 * g[:, cols] @ g[:, cols].T
        return out

    if not q.shaped:
        Qn = second(pos, q.position_std) + second(vel, q.velocity_std)
        return _Loop(mean, parts, Qn, slots, float(spec.dt))
    # The shaped position error e⁺ = φ e + drive ξ (UAV i's √(1 − c) e_i + √c e_common)
    # appended: [z; e]⁺ = [[Ā, Γ^p S], [0, φ I]] [z; e] + [velocity noise; drive ξ].
    nq = 3 * n + (3 if q.common else 0)
    S = np.zeros((3 * n, nq))
    S[:, : 3 * n] = q.indep_weight * np.eye(3 * n)
    if q.common:
        S[:, 3 * n :] = q.common_weight * np.kron(np.ones((n, 1)), np.eye(3))
    r = mean.shape[0]

    def shaped(a: np.ndarray, g: np.ndarray, phi: float) -> np.ndarray:
        out = np.zeros((r + nq, r + nq))
        out[:r, :r], out[:r, r:] = a, g[:, pos] @ S
        out[r:, r:] = phi * np.eye(nq)
        return out

    Qn = np.zeros((r + nq, r + nq))
    Qn[:r, :r] = second(vel, q.velocity_std)
    Qn[r:, r:] = q.drive**2 * np.eye(nq)
    return _Loop(
        shaped(mean, gam, q.phi),
        [shaped(a, g, 0.0) for a, g in zip(parts, gparts, strict=True)],
        Qn,
        np.hstack([slots, np.zeros((slots.shape[0], nq))]),
        float(spec.dt),
    )


class _Stein:
    """Solves z X − Ā X Āᵀ = Q for any z with z ≠ λ_a λ_b (Bartels–Stewart): multiplied by
    Ā⁻¹ it is the Sylvester equation (z Ā⁻¹) X + X (−Āᵀ) = Ā⁻¹ Q, whose two matrices are
    brought to real Schur form once (z only scales the first), and each right-hand side is one
    quasi-triangular solve (LAPACK's trsyl). Backward stable: unlike the eigenbasis, it does
    not lose the accuracy of a nearly defective loop (the linear plant's, whose eigenvector
    matrix has a condition number near 10⁹)."""

    def __init__(self, A: np.ndarray) -> None:
        from scipy.linalg import schur

        self.Ainv = np.linalg.inv(A)
        self.T1, self.U1 = schur(self.Ainv, output="real")
        self.T2, self.U2 = schur(-A.T, output="real")

    def __call__(self, Q: np.ndarray, z: float = 1.0) -> np.ndarray:
        from scipy.linalg.lapack import dtrsyl

        F = self.U1.T @ (self.Ainv @ Q) @ self.U2
        Y, scale, info = dtrsyl(z * self.T1, self.T2, F)
        if info < 0:
            raise RuntimeError(f"trsyl: argument {-info} is invalid")
        return self.U1 @ (Y / scale) @ self.U2.T


class _SecondMoment:
    """T = A + W on vec(X): A = Φ̄ ⊗ Φ̄ (X ↦ Φ̄ X Φ̄ᵀ) and W = p(1 − p) Σ_l Φ_l ⊗ Φ_l, each
    Φ_l = R_l C_l of the coupling's rank r (3, or 6 with the estimator), so W = U Vᵀ of rank
    Σ r². For z > ρ(A) the spectral radius of T is below z iff that of the small
    G(z) = Vᵀ (zI − A)⁻¹ U is below 1 (A and W map the cone of positive semidefinite X into
    itself); (zI − A)⁻¹ vec(Q) is the solution of z X − Φ̄ X Φ̄ᵀ = Q (:class:`_Stein`)."""

    def __init__(self, mean: np.ndarray, parts: list[np.ndarray], var: float) -> None:
        self.lam = np.linalg.eigvals(mean)
        self.var = var
        self.stein = _Stein(mean)
        self.R, self.C = [], []  # Φ_l = R_l C_l
        for Phi in parts:
            u, sv, vt = np.linalg.svd(Phi)
            r = int(np.sum(sv > 1e-12 * max(sv[0], 1e-300)))
            self.R.append(u[:, :r] * sv[:r])
            self.C.append(vt[:r])

    def radius_of_mean(self) -> float:
        return float(np.abs(self.lam).max()) ** 2

    def _images(self, X: np.ndarray) -> np.ndarray:
        """vec(C_l X C_lᵀ) over the links, row-major per link."""
        return np.concatenate([(C @ X @ C.T).ravel() for C in self.C])

    def small(self, z: float) -> np.ndarray:
        """G(z): column (m, a, b) the images of var · (zI − A)⁻¹ vec(R_m e_a e_bᵀ R_mᵀ)."""
        cols = []
        for R in self.R:
            r = R.shape[1]
            for a in range(r):
                for b in range(r):
                    X = self.stein(self.var * np.outer(R[:, a], R[:, b]), z)
                    cols.append(self._images(X))
        return np.array(cols).T

    def steady(self, Q: np.ndarray, G: np.ndarray | None = None) -> np.ndarray:
        """The fixed point X = T(X) + Q (the radius below 1): X = X0 + Σ_m var · S(R_m Y_m
        R_mᵀ), X0 = S(Q), S the Stein solution of the mean loop, with the loss terms' images
        Y_l = C_l X C_lᵀ from (I − G(1)) y = vec(C_l X0 C_lᵀ) (Woodbury on vec X)."""
        X = self.stein(Q)
        if self.R:
            y0 = self._images(X)
            G = self.small(1.0) if G is None else G
            y = np.linalg.solve(np.eye(y0.size) - G, y0)
            acc = np.zeros_like(X)
            at = 0
            for R in self.R:
                r = R.shape[1]
                acc += self.var * (R @ y[at : at + r * r].reshape(r, r) @ R.T)
                at += r * r
            X = X + self.stein(acc)
        return 0.5 * (X + X.T)

    def below(self, z: float) -> bool:
        """Whether the spectral radius of T is below z (> ρ(A))."""
        return float(np.abs(np.linalg.eigvals(self.small(z))).max()) < 1.0

    def radius(self) -> float:
        """ρ(T): the z at which ρ(G(z)) = 1. Near z = ρ(A), G grows like 1/(z − ρ(A)), so
        log ρ(G) is nearly linear in u = log(z − ρ(A)): Brent's method on u, to 10⁻¹²
        relative in z."""
        from scipy.optimize import brentq

        base = self.radius_of_mean()
        floor = 1e-14 * max(base, 1e-300)

        def f(u: float) -> float:
            return math.log(float(np.abs(np.linalg.eigvals(self.small(base + math.exp(u)))).max()))

        span = max(1.0, base) * 0.01
        while f(math.log(span)) > 0.0:
            span *= 2.0
        if f(math.log(floor)) <= 0.0:
            return base + floor
        u = brentq(f, math.log(floor), math.log(span), xtol=1e-13, rtol=1e-12)
        return base + math.exp(u)


def loss_covariance(scenario: Scenario, course: float) -> np.ndarray:
    """The steady joint covariance (3n × 3n) of the slot errors under the scenario's
    measurement noise and Bernoulli loss (docs/design.md, "The covariance under loss"):
    X = T(X) + Q̄ on the reduced state, Q̄ the noise's second moment with its share through the
    lost links. NotStableError when not mean-square stable."""
    from .covariance import NotStableError

    p = _check_radio(scenario)
    lp = _loop(scenario, course, p, noise=True)
    if lp.mean.shape[0] > MAX_STATES:
        raise ValueError(f"the loop under loss has {lp.mean.shape[0]} states; its covariance "
                         f"is solved densely up to {MAX_STATES}")  # fmt: skip
    T = _SecondMoment(lp.mean, lp.parts, p * (1.0 - p))
    # Mean-square stable iff ρ(Φ̄)² < 1 and ρ(G(1)) < 1; G(1) is the steady solve's too.
    G = T.small(1.0) if T.radius_of_mean() < 1.0 and p > 0.0 else None
    if not T.radius_of_mean() < 1.0 or (
        G is not None and not float(np.abs(np.linalg.eigvals(G)).max()) < 1.0
    ):
        rho = T.radius() if p > 0.0 else T.radius_of_mean()
        raise NotStableError(
            f"no steady-state covariance: not mean-square stable at loss {p:g} (spectral "
            f"radius {rho:.6f} per step of the second moment)"
        )
    X = T.steady(lp.noise, G)
    Y = lp.slots @ X @ lp.slots.T
    return 0.5 * (Y + Y.T)


def mean_square_stability(scenario: Scenario) -> MeanSquareStability:
    """The mean-square stability of ``scenario``'s sampled loop under its radio's packet
    loss (docs/design.md, "Packet loss"): ``comm.on_loss = "drop"``, Bernoulli
    ``comm.loss`` on every link, a message every step, no delay; plants and sync as
    :func:`analyze_stability`; a virtual leader's term is not a message and is never lost.
    ValueError naming the field otherwise."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    p = _check_radio(scenario)
    lp = _loop(scenario, 0.0, p, noise=False)
    mean, parts, dt = lp.mean, lp.parts, lp.dt
    size = mean.shape[0]
    if size > MAX_STATES:
        raise ValueError(f"the disagreement has {size} states; mean_square_stability iterates "
                         f"its second moment up to {MAX_STATES}")  # fmt: skip
    T = _SecondMoment(mean, parts, p * (1.0 - p))
    mean_r = T.radius_of_mean()
    rho = T.radius() if p > 0.0 else mean_r
    return MeanSquareStability(rho, rho < 1.0, p, mean_r, dt)


__all__ = ["MeanSquareStability", "loss_covariance", "mean_square_stability"]
