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


def _disagreement(sc: Scenario) -> tuple[np.ndarray, list[np.ndarray], float]:
    """(Φ̄_C, [Φ_{l,C}], dt): the mean loop and each link's part on the disagreement."""
    ideal = sc.copy()
    ideal.comm = Comm()
    spec = build_spec(ideal)
    d = _core.sample_uav(spec, 0.0)
    m = _core.linearize_uav(spec, 0.0)
    F, Md = np.asarray(d.F), np.asarray(d.M(spec.gamma))
    n, nx = sc.n, F.shape[0]
    U = np.kron(np.ones((n, 1)), np.asarray(m.rigid_basis))
    Q, _ = np.linalg.qr(U, mode="complete")
    Q2 = Q[:, U.shape[1] :]
    p = float(sc.comm.loss)
    lap = sc.topology.laplacian
    mean = Q2.T @ (np.kron(np.eye(n), F) - (1.0 - p) * np.kron(lap, Md)) @ Q2
    parts = []
    for j, i, w in sc.topology.edges:
        E = np.zeros((n, n))
        E[i, i], E[i, j] = w, -w
        # Q2ᵀ (−E ⊗ M^d) Q2 through the rows and columns of UAVs i and j only.
        rows = Q2[i * nx : (i + 1) * nx]
        cols = np.vstack([Q2[i * nx : (i + 1) * nx], Q2[j * nx : (j + 1) * nx]])
        blk = np.hstack([-w * Md, w * Md])  # −a (e_i − e_j)ᵀ ⊗ M^d on [x_i; x_j]
        parts.append(rows.T @ (blk @ cols))
    return mean, parts, float(spec.dt)


class _SecondMoment:
    """T = A + W on vec(X): A = Φ̄ ⊗ Φ̄ (X ↦ Φ̄ X Φ̄ᵀ) and W = p(1 − p) Σ_l Φ_l ⊗ Φ_l, each
    Φ_l = R_l C_l of the coupling's rank r (3, or 6 with the estimator), so W = U Vᵀ of rank
    Σ r². With Φ̄ = S Λ S⁻¹, (zI − A)⁻¹ = (S ⊗ S) diag(1/(z − λ_a λ_b)) (S ⊗ S)⁻¹, and for
    z > ρ(A) the spectral radius of T is below z iff that of the small G(z) = Vᵀ (zI − A)⁻¹ U
    is below 1 (A and W map the cone of positive semidefinite X into itself)."""

    def __init__(self, mean: np.ndarray, parts: list[np.ndarray], var: float) -> None:
        lam, S = np.linalg.eig(mean)
        if np.linalg.cond(S) > 1e10:
            raise ValueError("mean_square_stability: the mean loop is not diagonalizable "
                             "to working accuracy")  # fmt: skip
        Sinv = np.linalg.inv(S)
        self.lam, self.var = lam, var
        self.P, self.Q = [], []  # C_l S and S⁻¹ R_l per link
        for Phi in parts:
            u, sv, vt = np.linalg.svd(Phi)
            r = int(np.sum(sv > 1e-12 * max(sv[0], 1e-300)))
            R, C = u[:, :r] * sv[:r], vt[:r]
            self.P.append(C @ S)
            self.Q.append(Sinv @ R)

    def radius_of_mean(self) -> float:
        return float(np.abs(self.lam).max()) ** 2

    def small(self, z: float) -> np.ndarray:
        """G(z), blocks (l, m) of size r² × r²."""
        H = 1.0 / (z - np.outer(self.lam, self.lam))
        blocks = []
        for P in self.P:
            row = []
            for Q in self.Q:
                # Σ_ab P[α1, a] P[α2, b] H[a, b] Q[a, β1] Q[b, β2]
                T1 = np.einsum("ia,ab,aj->ijb", P, H, Q)
                row.append(self.var * np.einsum("ijb,kb,bl->ikjl", T1, P, Q).reshape(
                    P.shape[0] ** 2, Q.shape[1] ** 2))  # fmt: skip
            blocks.append(row)
        return np.block(blocks)

    def below(self, z: float) -> bool:
        """Whether the spectral radius of T is below z (> ρ(A))."""
        return float(np.abs(np.linalg.eigvals(self.small(z))).max()) < 1.0

    def radius(self) -> float:
        lo = self.radius_of_mean()
        hi = max(1.0, lo) * 1.01
        while not self.below(hi):
            lo, hi = hi, hi * 1.01
        # ρ(T) ≥ ρ(A); bisected between, to 1e-12 relative.
        lo = max(lo, self.radius_of_mean())
        while hi - lo > 1e-12 * hi:
            mid = 0.5 * (lo + hi)
            if mid <= self.radius_of_mean() or not self.below(mid):
                lo = mid
            else:
                hi = mid
        return hi


def mean_square_stability(scenario: Scenario) -> MeanSquareStability:
    """The mean-square stability of ``scenario``'s sampled loop under its radio's packet
    loss (docs/design.md, "Packet loss"): ``comm.on_loss = "drop"``, Bernoulli
    ``comm.loss`` on every link, a message every step, no delay; plants and sync as
    :func:`analyze_stability`, no leader. ValueError naming the field otherwise."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    if scenario.guidance.leader is not None:
        raise ValueError("guidance.leader: mean_square_stability does not cover a leader yet")
    p = _check_radio(scenario)
    mean, parts, dt = _disagreement(scenario)
    size = mean.shape[0]
    if size > MAX_STATES:
        raise ValueError(f"the disagreement has {size} states; mean_square_stability iterates "
                         f"its second moment up to {MAX_STATES}")  # fmt: skip
    T = _SecondMoment(mean, parts, p * (1.0 - p))
    mean_r = T.radius_of_mean()
    rho = T.radius() if p > 0.0 else mean_r
    return MeanSquareStability(rho, rho < 1.0, p, mean_r, dt)


__all__ = ["MeanSquareStability", "mean_square_stability"]
