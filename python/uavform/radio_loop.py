"""Stability of the formation over a deterministic radio: a message period and delays
(docs/stability.md, "A radio with a period and a delay").

The simulator's radio (docs/network.md) with no loss, no jitter and an unlimited range is a
fixed, periodic linear loop. UAV j broadcasts its guidance position and measured velocity
``y_j = C_y x_j = [C_g x_j; C_v x_j]`` at the steps k with k mod P = 0 (P = period/dt); the
link j → i delivers it D_l = ⌈d_l/dt⌉ steps later, and at step k receiver i uses the newest
message delivered, sent at ``k_s = P ⌊(k − D_l)/P⌋``, of age a = k − k_s (``on_loss =
"hold"``), or only at the step it was delivered (``"drop"``). On the sampled loop
(docs/stability.md §5) one step of UAV i is

    x_i⁺ = F x_i + B^d u_i,    u_i = −Σ_j a_ij (K x̂_i − K_y ŷ_j) − b_i K_L x_i,

with ``B^d = [B_a^d  B_e^d]``, ``K = K_y C_y = [C_g + γ C_v; C_g + c C_v]`` (the second
row block with the estimator only), so that ``B^d K = M^d(γ)``, and

* ``placement = "transmitted"``: ``K x̂_i = K x_i(k)`` (the receiver's own state now) and
  ``ŷ_j = E(a) y_j(k_s)``, ``E(a) = [[I, a·dt·I], [0, I]]`` with dead reckoning
  (``extrapolate``), I without;
* ``"all"``: ``K x̂_i = K_y y_i(k_s)`` (its own broadcast of the same step), ``ŷ_j =
  y_j(k_s)``;
* a virtual leader: ``K_L = [C_g + γ C_v; 0]``, the UAV's own current state (undelayed).

The lifted state at step k is ``z_k = [x_k; h]``, h the broadcasts of the last broadcast steps
before k that a receiver still reads, per UAV (each compressed to the part of the message
that is read: a receiver without dead reckoning reads only ``K_y y``). One step is a linear
map ``z_{k+1} = S_φ z_k`` that depends only on the phase φ = k mod P; the monodromy
``Ψ = S_{P−1} ⋯ S_0`` maps one period start to the next. The rigid motion (the formation
translated, or all velocities changed alike) is exactly invariant — lifted into the
messages as ``h_r = C_y U R^{−rP} c`` with ``F U = U R`` — and is deflated by an orthogonal
similarity; without dead reckoning (``transmitted``, data of nonzero age) only the
translation is: the velocity change leaves a lag v·a in the data, a mode of the loop like
any other. The eigenvalues z of the rest are reported as rates ``log(z)/(P dt)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from .errors import ConfigError
from .scenario import Scenario
from .scenario.comm import Comm
from .spec import build_spec

FloatArray = np.ndarray

#: The lifted loop is analysed densely; beyond this many states it is refused (an
#: eigen-analysis of 6,000 states takes about two minutes on one core).
MAX_LIFTED_STATES = 6000

# A period or delay that is a whole number of steps up to rounding (docs/network.md).
_ROUNDING = 1e-9


# --------------------------------------------------------------------------- the radio
def radio_setting(comm: Comm, dt: float) -> tuple[str, str] | None:
    """The first field of ``comm`` that makes the radio not ideal, and its value (None: the
    ideal network, every message at once, every step). The simulator's rule
    (docs/network.md, "When the ideal network runs"): a period below 1.5 dt rounds to every
    step; the automatic ``max_age`` is not a radio setting, a finite one set by hand is."""
    period = float(comm.period)
    if period > 0.0 and not period / dt < 1.5:
        return ("comm.period", f"{period:g} s")
    for key, unit in (("delay", " s"), ("jitter", " s"), ("loss", "")):
        if float(getattr(comm, key)) > 0.0:
            return (f"comm.{key}", f"{float(getattr(comm, key)):g}{unit}")
    if comm.loss_model != "bernoulli":
        return ("comm.loss_model", repr(comm.loss_model))
    if math.isfinite(float(comm.range)):
        return ("comm.range", f"{float(comm.range):g} m")
    if comm.max_age is not None and math.isfinite(float(comm.max_age)):
        return ("comm.max_age", f"{float(comm.max_age):g} s")
    if comm.links:
        return ("comm.links", "a per-link override")
    return None


def _steps_at_or_after(seconds: float, dt: float) -> int:
    """The first step at or after ``seconds`` (network.cpp's rule: a multiple of dt up to
    rounding counts as that multiple)."""
    return max(0, int(math.ceil(seconds / dt - _ROUNDING)))


@dataclass(frozen=True)
class Radio:
    """A deterministic radio in steps: the period ``P``, each link's delay (keyed by the
    edge (j, i): i hears j), ``drop`` (``on_loss = "drop"``), ``placement_all`` and
    ``extrapolate``."""

    period: int
    delays: dict[tuple[int, int], int]
    drop: bool
    placement_all: bool
    extrapolate: bool

    def reads(self, phase: int, delay: int) -> tuple[int, int] | None:
        """At a step of phase φ = k mod P, a link of delay D: (lag, age) of the message the
        receiver uses, or None when it uses none (``drop`` between deliveries). ``lag`` counts
        the broadcast steps before the step's own (0: the message sent at this very step; at
        φ = 0 the one of P·lag steps ago, at φ ≥ 1 the newest is lag 1, sent φ steps ago)
        in the state before the step; ``age`` = k − k_s in steps."""
        P = self.period
        if self.drop and (phase - delay) % P != 0:
            return None
        ks = P * math.floor((phase - delay) / P)  # k_s − (the period's first step)
        age = phase - ks
        lag = -ks // P if phase == 0 else -ks // P + 1
        return lag, age

    def largest_age(self) -> int:
        ages = [
            r[1]
            for d in set(self.delays.values())
            for phase in range(self.period)
            if (r := self.reads(phase, d)) is not None
        ]
        return max(ages, default=0)

    def describe(self) -> str:
        ds = sorted(set(self.delays.values()))
        if not ds:
            delay = "no links"
        elif len(ds) == 1:
            delay = f"delay {ds[0]} steps"
        else:
            delay = f"delays {ds[0]}–{ds[-1]} steps"
        where = (
            "placement all"
            if self.placement_all
            else "transmitted"
            + (" with dead reckoning" if self.extrapolate else ", not extrapolated")
        )
        every = "every step" if self.period == 1 else f"every {self.period} steps"
        return f"a message {every}, {delay}, {'drop' if self.drop else 'hold'}, {where}"


def _refuse(path: str, value: str, why: str) -> ConfigError:
    return ConfigError(f"{path}: {value} is not supported by the analysis: {why}", path=path)


def deterministic_radio(scenario: Scenario) -> Radio:
    """The scenario's radio in steps, or a ConfigError (a ValueError) whose ``path`` names
    the field that makes it random or not one fixed loop: loss (``comm.loss``, a link's
    ``loss``, the Gilbert–Elliott model: see :func:`uavform.mean_square_stability`),
    ``comm.jitter``, a finite ``comm.range``, a period that is not a whole number of steps,
    a ``comm.max_age`` below the largest age the radio reaches; also ``events``."""
    sc = scenario
    c, dt = sc.comm, float(sc.dt)
    if sc.events:
        raise _refuse("events", "an event list", "it changes the loop during the run; its "
                      "effect needs a simulation (docs/network.md)")  # fmt: skip
    random = "lost messages make the loop random; uavform.mean_square_stability covers "
    random += "Bernoulli loss with on_loss = 'drop' (docs/design.md, \"Packet loss\")"
    if float(c.loss) > 0.0:
        raise _refuse("comm.loss", f"{float(c.loss):g}", random)
    for q, link in enumerate(c.links):
        if link.loss is not None and float(link.loss) > 0.0:
            raise _refuse(f"comm.links[{q}].loss", f"{float(link.loss):g}", random)
    if c.loss_model != "bernoulli":
        raise _refuse("comm.loss_model", repr(c.loss_model), "its channel loses messages at "
                      "random (uavform.mean_square_stability covers independent Bernoulli "
                      "loss)")  # fmt: skip
    if float(c.jitter) > 0.0:
        raise _refuse("comm.jitter", f"{float(c.jitter):g} s",
                      "random arrival times make the loop random")  # fmt: skip
    if math.isfinite(float(c.range)):
        raise _refuse("comm.range", f"{float(c.range):g} m", "a range limit makes the graph "
                      "depend on where the UAVs fly")  # fmt: skip
    period = float(c.period)
    ratio = period / dt
    if period > 0.0 and ratio >= 1.5:
        P = max(1, round(ratio))
        if abs(ratio - P) > _ROUNDING * P:
            raise _refuse("comm.period", f"{period:g} s", f"it is not a whole number of "
                          f"steps of dt = {dt:g} s ({ratio:.6g})")  # fmt: skip
    else:
        P = 1
    adj = sc.topology.adjacency
    delays = {
        (j, i): _steps_at_or_after(float(c.delay), dt)
        for i in range(sc.n)
        for j in range(sc.n)
        if adj[i, j] != 0.0
    }
    for q, link in enumerate(c.links):
        j, i = (int(v) for v in link.edge)
        if (j, i) not in delays:
            raise ConfigError(f"comm.links[{q}].edge: {link.edge} is not an edge of the "
                              "topology", path=f"comm.links[{q}].edge")  # fmt: skip
        if link.delay is not None:
            delays[(j, i)] = _steps_at_or_after(float(link.delay), dt)
    radio = Radio(P, delays, c.on_loss == "drop", c.placement == "all", bool(c.extrapolate))
    max_age = c.effective_max_age(dt)
    if delays and math.isfinite(max_age):
        limit = math.floor(max_age / dt + _ROUNDING)  # network.cpp: ages counted in steps
        if radio.largest_age() > limit:
            raise _refuse("comm.max_age", f"{max_age:g} s", "it is below the largest age "
                          f"the radio reaches, {radio.largest_age() * dt:g} s, so the "
                          "receivers forget links that still work (a loop that switches); "
                          "set it to at least that, or leave it automatic")  # fmt: skip
    return radio


# --------------------------------------------------------------------------- the loop
@dataclass(frozen=True)
class RadioLoop:
    """The lifted sampled loop of :func:`radio_loop`.

    ``steps[φ]`` maps the lifted state before step φ of a period to the one after it (the
    in-period layout, ``size`` states); ``monodromy`` Ψ maps one period start to the next
    (``states`` states: ``x`` of every UAV, UAV-major, then the held messages); ``rigid``
    the lifted rigid-motion basis (columns, in the period-start layout; empty with a leader);
    ``F``, ``B``, ``K`` the sampled factors (``B K = M^d``)."""

    radio: Radio
    monodromy: FloatArray
    steps: list[FloatArray]
    keep: FloatArray  # indices of the period-start states in the in-period layout
    rigid: FloatArray
    rigid_kind: str
    F: FloatArray
    B: FloatArray
    K: FloatArray
    n: int
    states_per_uav: int
    dt: float

    @property
    def states(self) -> int:
        return int(self.monodromy.shape[0])

    @property
    def period_time(self) -> float:
        return self.radio.period * self.dt


def _sampled_factors(
    spec: Any, course: float
) -> tuple[Any, FloatArray, FloatArray, FloatArray, FloatArray]:
    """(m, F, B^d, K_y, C_y) of one UAV, with ``B^d K_y C_y = M^d(γ)`` asserted."""
    m = _core.linearize_uav(spec, course)
    d = _core.sample_uav(spec, course)
    F = np.asarray(d.F)
    Cg, Cv = np.asarray(m.C_g), np.asarray(m.C_v)
    Cy = np.vstack([Cg, Cv])
    eye = np.eye(3)
    gamma = float(spec.gamma)
    if np.any(np.asarray(m.B_e) != 0.0):  # the estimator: its sync error is formed from messages
        B = np.hstack([np.asarray(d.B_a), np.asarray(d.B_e)])
        Ky = np.block([[eye, gamma * eye], [eye, float(spec.sync_c) * eye]])
    else:
        B = np.asarray(d.B_a)
        Ky = np.hstack([eye, gamma * eye])
    Md = np.asarray(d.M(gamma))
    if not np.allclose(B @ Ky @ Cy, Md, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(Md).max())):
        raise RuntimeError("radio_loop: the sampled coupling does not factor as M^d = B^d K")
    return m, F, B, Ky, Cy


def _dead_reckoning(age: int, dt: float, on: bool) -> FloatArray:
    E = np.eye(6)
    if on:
        E[:3, 3:] = age * dt * np.eye(3)
    return E


def radio_loop(
    scenario: Scenario,
    *,
    gamma: float | None = None,
    course: float = 0.0,
    weights_scale: float = 1.0,
    leader_scale: float = 1.0,
) -> RadioLoop:
    """The per-step maps and the monodromy of ``scenario``'s sampled loop over its
    deterministic radio (module docstring; :func:`deterministic_radio` says what is
    covered). ``gamma`` overrides the scenario's; ``weights_scale`` multiplies every weight
    a_ij, ``leader_scale`` the leader's pinning gains. Plants, sync and the rest as
    :func:`uavform.analyze_stability` (its C++ checks name the field)."""
    sc = scenario.copy()
    if gamma is not None:
        sc.guidance.gamma = float(gamma)
    sc.to_spec().validate()  # every field, the radio's too (the loop below is built without it)
    radio = deterministic_radio(sc)
    ideal = sc.copy()
    ideal.comm = Comm(placement=sc.comm.placement, extrapolate=sc.comm.extrapolate)
    spec = build_spec(ideal)
    m, F, B, Ky, Cy = _sampled_factors(spec, course)
    n, nx, dt, P = sc.n, F.shape[0], float(spec.dt), radio.period
    adj = np.asarray(sc.topology.adjacency, dtype=np.float64) * float(weights_scale)
    K = Ky @ Cy
    leader = sc.guidance.leader
    pin = np.zeros(n) if leader is None else np.asarray(leader.weights) * float(leader_scale)
    KL = np.zeros_like(K)
    KL[:3] = np.asarray(m.C_g) + float(spec.gamma) * np.asarray(m.C_v)

    # The reads of every phase: (phase, receiver, sender, weight, lag, age), and per UAV the
    # rows of the message that are read (the message compressed to their span).
    reads = []
    rows: list[list[FloatArray]] = [[] for _ in range(n)]
    for (j, i), D in radio.delays.items():
        for phase in range(P):
            r = radio.reads(phase, D)
            if r is None:
                continue
            lag, age = r
            reads.append((phase, i, j, float(adj[i, j]), lag, age))
            if radio.placement_all:
                rows[j].append(Ky)
                rows[i].append(Ky)
            else:
                rows[j].append(Ky @ _dead_reckoning(age, dt, radio.extrapolate))
    W: list[FloatArray] = []
    for j in range(n):
        if not rows[j]:
            W.append(np.zeros((0, 6)))
            continue
        _, sv, vt = np.linalg.svd(np.vstack(rows[j]))
        W.append(vt[: int(np.sum(sv > 1e-10 * sv[0]))])
    # Depth of each UAV's history: in the period (the lags read at any phase) and at its
    # start (the lags still read later: a lag-ℓ read at phase φ ≥ 1 was lag ℓ − 1 then).
    depth = [0] * n
    depth0 = [0] * n
    for phase, i, j, _, lag, _ in reads:
        for u in (j, i) if radio.placement_all else (j,):
            depth[u] = max(depth[u], lag)
            depth0[u] = max(depth0[u], lag if phase == 0 else lag - 1)
    q = [w.shape[0] for w in W]
    base = n * nx
    offset = []
    at = base
    for j in range(n):
        offset.append(at)
        at += depth[j] * q[j]
    size = at
    keep = list(range(base))
    for j in range(n):
        keep += list(range(offset[j], offset[j] + depth0[j] * q[j]))
    keep_idx = np.asarray(keep, dtype=np.int64)
    if keep_idx.size > MAX_LIFTED_STATES:
        raise _refuse("comm.delay", f"{float(sc.comm.delay):g} s", f"the loop lifted with "
                      f"the held messages has {keep_idx.size} states ({n} UAVs of {nx} "
                      f"states and {max(depth0)} messages held per UAV), more than the "
                      f"{MAX_LIFTED_STATES} analysed densely")  # fmt: skip

    def xs(i: int) -> slice:
        return slice(i * nx, (i + 1) * nx)

    def hs(j: int, lag: int) -> slice:
        s = offset[j] + (lag - 1) * q[j]
        return slice(s, s + q[j])

    by_phase: list[list[tuple[int, int, float, int, int]]] = [[] for _ in range(P)]
    for phase, i, j, w, lag, age in reads:
        by_phase[phase].append((i, j, w, lag, age))
    steps = []
    for phase in range(P):
        S = np.zeros((size, size))
        for i in range(n):
            S[xs(i), xs(i)] = F
            if pin[i] != 0.0:
                S[xs(i), xs(i)] -= pin[i] * (B @ KL)
        for i, j, w, lag, age in by_phase[phase]:
            BK = w * B @ Ky
            if radio.placement_all:
                # −a K_y (y_i − y_j), both of the send step.
                for u, sign in ((i, -1.0), (j, 1.0)):
                    if lag == 0:
                        S[xs(i), xs(u)] += sign * BK @ Cy
                    else:
                        S[xs(i), hs(u, lag)] += sign * BK @ W[u].T
            else:
                S[xs(i), xs(i)] -= BK @ Cy
                G = BK @ _dead_reckoning(age, dt, radio.extrapolate)
                if lag == 0:
                    S[xs(i), xs(j)] += G @ Cy
                else:
                    S[xs(i), hs(j, lag)] += G @ W[j].T
        for j in range(n):
            if depth[j] == 0:
                continue
            if phase == 0:  # the step's broadcast enters the history, the rest moves down
                S[hs(j, 1), xs(j)] = W[j] @ Cy
                for lag in range(2, depth[j] + 1):
                    S[hs(j, lag), hs(j, lag - 1)] = np.eye(q[j])
            else:
                for lag in range(1, depth[j] + 1):
                    S[hs(j, lag), hs(j, lag)] = np.eye(q[j])
        steps.append(S)
    big = steps[0]
    for S in steps[1:]:
        big = S @ big
    dropped = np.setdiff1d(np.arange(size), keep_idx)
    if dropped.size and np.any(big[:, dropped] != 0.0):
        raise RuntimeError("radio_loop: a message dropped at the period's start is still read")
    Psi = big[np.ix_(keep_idx, keep_idx)]

    # The rigid motion lifted into the messages: x = 1 ⊗ U c, a lag-ℓ message of UAV j is
    # W_j C_y U R^{−ℓP} c (F U = U R: the motion ℓP steps back). Without dead reckoning a
    # velocity change leaves a lag in the data: only the translation is rigid then.
    if leader is not None:
        rigid = np.zeros((Psi.shape[0], 0))
        kind = "none (the virtual leader pins the formation)"
    else:
        U = np.asarray(m.rigid_basis)
        stale = (
            not radio.placement_all and not radio.extrapolate and any(age > 0 for *_, age in reads)
        )
        if stale:
            # The translations: the combinations of U that move no velocity.
            _, sv, vt = np.linalg.svd(np.asarray(m.C_v) @ U)
            U = U @ vt[int(np.sum(sv > 1e-10 * sv[0])) :].T
            kind = "translation"
        else:
            kind = "translation and velocity"
        R = np.linalg.lstsq(U, F @ U, rcond=None)[0]
        back = np.linalg.matrix_power(np.linalg.inv(R), P)
        parts = [np.kron(np.ones((n, 1)), U)]
        for j in range(n):
            past = U
            for _lag in range(depth0[j]):
                past = past @ back
                parts.append(W[j] @ Cy @ past)
        rigid = np.vstack(parts)
    return RadioLoop(
        radio=radio,
        monodromy=Psi,
        steps=steps,
        keep=keep_idx,
        rigid=rigid,
        rigid_kind=kind,
        F=F,
        B=B,
        K=K,
        n=n,
        states_per_uav=nx,
        dt=dt,
    )


# --------------------------------------------------------------------------- the analysis
@dataclass(frozen=True)
class _Spectrum:
    rates: np.ndarray  # outside the rigid motion, log(z)/(P dt)
    rigid_count: int
    residual: float


def _rates(z: np.ndarray, period_time: float) -> np.ndarray:
    tiny = np.finfo(np.float64).tiny  # as the sampled analysis: |z| = 0 counts as the smallest
    return (np.log(np.maximum(np.abs(z), tiny)) + 1j * np.angle(z)) / period_time


def _spectrum(loop: RadioLoop) -> _Spectrum:
    Psi, Wr = loop.monodromy, loop.rigid
    k = Wr.shape[1]
    if k == 0:
        return _Spectrum(_rates(np.linalg.eigvals(Psi), loop.period_time), 0, 0.0)
    Q, _ = np.linalg.qr(Wr, mode="complete")
    T = Q.T @ Psi @ Q
    residual = float(np.linalg.norm(T[k:, :k])) / max(float(np.linalg.norm(Psi)), 1e-300)
    if residual > 1e-9:
        raise RuntimeError(
            f"radio_loop: the lifted rigid motion is not invariant (residual {residual:.2g})"
        )
    return _Spectrum(_rates(np.linalg.eigvals(T[k:, k:]), loop.period_time), k, residual)


def margin(
    scenario: Scenario,
    *,
    gamma: float | None = None,
    weights_scale: float = 1.0,
    leader_scale: float = 1.0,
) -> float:
    """The largest real part [1/s] outside the rigid motion of the radio loop (0 at the
    least when the graph has no spanning tree, or some UAV hears neither the leader nor
    anyone who does: a motion nothing corrects)."""
    loop = radio_loop(scenario, gamma=gamma, weights_scale=weights_scale, leader_scale=leader_scale)
    s = _spectrum(loop)
    top = float(s.rates.real.max()) if s.rates.size else -math.inf
    leader = scenario.guidance.leader
    if leader is None:
        reached = scenario.topology.has_spanning_tree()
    else:
        pinned = [i for i, b in enumerate(leader.weights) if b > 0.0]
        reached = len(scenario.topology.reached_from(pinned)) == scenario.n
    return top if reached else max(top, 0.0)


def _stable(
    scenario: Scenario,
    gamma: float | None,
    tolerance: float,
    *,
    weights_scale: float = 1.0,
    leader_scale: float = 1.0,
) -> bool:
    """The verdict of :func:`radio_stability` at one point (the graph's spanning tree, or
    every UAV hearing the leader, checked by the caller)."""
    loop = radio_loop(scenario, gamma=gamma, weights_scale=weights_scale, leader_scale=leader_scale)
    rates = _spectrum(loop).rates
    if not rates.size:
        return True
    radius = float(np.abs(rates).max())
    return float(rates.real.max()) < -tolerance * max(1.0, radius)


def critical_gamma_over_radio(
    scenario: Scenario, low: float, high: float, samples: int, xtol: float,
    tolerance: float = 1e-9,
) -> float | None:  # fmt: skip
    """:func:`uavform.critical_gamma` on the lifted loop: ``samples`` values of γ scanned over
    [low, high], the first unstable → stable change bisected to ``xtol · max(1, high −
    low)`` (the C++ analysis' scan, point by point)."""
    from .stability import analyze_stability

    ideal = scenario.copy()
    ideal.comm = Comm()
    if not analyze_stability(ideal, sampled=True).has_spanning_tree:
        return None
    deterministic_radio(scenario)  # refuse a random radio before the scan

    def stable_at(g: float) -> bool:
        return _stable(scenario, g, tolerance)

    grid = [high if k + 1 == samples else low + (high - low) * k / (samples - 1)
            for k in range(samples)]  # fmt: skip
    change = _first_change(stable_at, grid, True, xtol * max(1.0, high - low))
    return None if change is None else change[1]  # the smallest stable γ found


def _first_change(
    stable_at: Any, grid: list[float], to_stable: bool, tol: float
) -> tuple[float, float] | None:
    """The first point of ``grid`` where the verdict becomes ``to_stable``, bisected with the
    point before it to ``tol``: (the last point without it, the first with it); (x, x) when
    the grid's first point x already has it; None when no point does."""
    for k, x in enumerate(grid):
        if stable_at(x) != to_stable:
            continue
        if k == 0:
            return x, x
        before, at = grid[k - 1], x  # the verdict changes in between
        while abs(at - before) > tol:
            mid = 0.5 * (before + at)
            if stable_at(mid) == to_stable:
                at = mid
            else:
                before = mid
        return before, at
    return None


def critical_leader_gain_over_radio(
    scenario: Scenario, high: float, samples: int, xtol: float, tolerance: float = 1e-9
) -> float | None:
    """:func:`uavform.critical_leader_gain` on the lifted loop: the leader's weights scaled
    so that the largest is b, ``samples`` gains over (0, high], the first stable → unstable
    change bisected to ``xtol · max(1, high)``."""
    from .stability import analyze_stability

    leader = scenario.guidance.leader
    if leader is None:
        raise ValueError("guidance.leader: critical_leader_gain needs a virtual leader")
    largest = float(np.max(leader.weights))
    if not largest > 0.0:
        raise ValueError("guidance.leader.weights: critical_leader_gain needs a weight > 0")
    ideal = scenario.copy()
    ideal.comm = Comm()
    if not analyze_stability(ideal, sampled=True).has_spanning_tree:
        return 0.0  # some UAV hears neither the leader nor anyone who does
    deterministic_radio(scenario)

    def stable_at(b: float) -> bool:
        return _stable(scenario, None, tolerance, leader_scale=b / largest)

    grid = [high * k / samples for k in range(1, samples + 1)]
    change = _first_change(stable_at, grid, False, xtol * max(1.0, high))
    if change is None:
        return None
    before, at = change
    return 0.0 if before == at else before  # the largest stable gain found


def radio_stability(
    scenario: Scenario,
    *,
    gamma: float | None = None,
    course: float = 0.0,
    tolerance: float = 1e-9,
) -> Any:
    """A :class:`~uavform.stability.StabilityReport` of ``scenario``'s sampled loop over its
    deterministic radio (module docstring): the eigenvalues of the monodromy Ψ over one
    period, outside the lifted rigid motion, as rates ``log(z)/(P dt)`` (``sampled``;
    ``method = "lifted"``). Also the ideal radio (Ψ is then the sampled one-step map)."""
    from .stability import StabilityReport, analyze_stability

    sc = scenario.copy()
    if gamma is not None:
        sc.guidance.gamma = float(gamma)
    loop = radio_loop(sc, course=course)
    ideal = sc.copy()
    ideal.comm = Comm(placement=sc.comm.placement, extrapolate=sc.comm.extrapolate)
    base = analyze_stability(ideal, sampled=True, course=course, tolerance=tolerance)
    s = _spectrum(loop)
    rates = s.rates
    rigid = np.zeros(s.rigid_count, dtype=np.complex128)
    eig = np.concatenate([rigid, rates])
    radius = float(np.abs(eig).max()) if eig.size else 0.0
    tol = tolerance * max(1.0, radius)
    crit: complex | None = None
    top = -math.inf
    if rates.size:
        order = np.lexsort((-rates.imag, -rates.real))  # the largest real part, Im >= 0 first
        crit = complex(rates[order[0]])
        top = crit.real
    if not base.has_spanning_tree:
        top = max(top, 0.0)  # each extra group's own rigid motion: at 0, nothing corrects it
    marginal = crit is not None and abs(top) <= tol
    stable = base.has_spanning_tree and top < -tol
    where = (
        f"{loop.radio.describe()}: the sampled loop at dt = {loop.dt:g} s lifted with the held "
        f"messages to {loop.states} states, its map over one period of {loop.period_time:g} s; "
        f"eigenvalues as rates log(z)/(P dt)"
    )
    rigid_text = (
        "eigenvalues (the virtual leader leaves no rigid motion)"
        if s.rigid_count == 0
        else f"eigenvalues outside the {s.rigid_count} rigid-motion ones ({loop.rigid_kind})"
    )
    if not base.has_spanning_tree:
        reason = base.reason.split(" (Sampled")[0]
    elif crit is None:
        reason = "Stable: a single UAV with an ideal inner loop has only its rigid motion."
    elif marginal:
        reason = (
            f"Not asymptotically stable: the largest real part of the {rigid_text}, "
            f"{top:.3g} at {crit:.4g}, is zero within the numerical tolerance {tol:.2g}."
        )
    elif stable:
        reason = (
            f"Stable: all {rates.size} {rigid_text} have negative real part; the slowest, "
            f"{crit:.4g}, decays at {-top:.4g} 1/s."
        )
    else:
        reason = (
            f"Not stable: eigenvalue {crit:.4g} has positive real part {top:.4g} 1/s, so the "
            "relative motion of the UAVs grows."
        )
    if not loop.radio.placement_all and not loop.radio.extrapolate and s.rigid_count == 3:
        reason += (
            " Without dead reckoning the neighbours' data lag v·τ behind: a uniform velocity "
            "change is no longer rigid, and the trim speed's own lag is a forcing this linear "
            "analysis leaves out (the simulated formation brakes, docs/network.md)."
        )
    reason += f" ({where}.)"
    return StabilityReport(
        stable=bool(stable),
        max_real_part=float(top),
        eigenvalues=eig,
        rigid_motion_eigenvalues=rigid,
        laplacian_eigenvalues=base.laplacian_eigenvalues,
        has_spanning_tree=base.has_spanning_tree,
        reason=reason,
        method="lifted",
        gamma=base.gamma,
        conversion=base.conversion,
        sync_mode=base.sync_mode,
        plant=base.plant,
        n=base.n,
        states_per_uav=loop.states_per_uav,
        spanning_tree_roots=base.spanning_tree_roots,
        marginal=bool(marginal),
        spectral_radius=radius,
        tolerance=tol,
        critical_eigenvalue=crit,
        critical_laplacian_eigenvalue=None,
        laplacian_index=np.full(eig.size, -1, dtype=np.int64),
        course=float(course),
        deflation_residual=s.residual,
        sampled=True,
        dt=loop.dt,
        duration=base.duration,
        radio=f"{loop.radio.describe()}; {loop.states} lifted states over a period of "
        f"{loop.period_time:g} s",
    )


__all__ = [
    "MAX_LIFTED_STATES",
    "critical_gamma_over_radio",
    "critical_leader_gain_over_radio",
    "Radio",
    "RadioLoop",
    "deterministic_radio",
    "margin",
    "radio_loop",
    "radio_setting",
    "radio_stability",
]
