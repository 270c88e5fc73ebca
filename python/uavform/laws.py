"""Guidance laws flown from outside the loop (docs/own_law.md).

``simulate(scenario, seed, guidance=law)`` and ``Simulation(scenario, seed, guidance=law)``
call ``law(obs)`` once per step with the :class:`Observation` at t_k and fly the (n, 3)
accelerations it returns, in the ground frame G, in place of the built-in law's output
(Eq. 2 with the leader's, the feed-forward, the sync and the avoidance terms): the conversion
to references, the servo, the plant, the radio, the air and the events run as before.

Two laws are written here on the observation: :func:`consensus_law`, the paper's law as
the built-in loop flies it (it reproduces the built-in run), and :func:`saturated_pd_law`,
a law of another kind (a saturated proportional–derivative law on the consensus errors with
the leader's acceleration fed forward).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import GuidanceError

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Observation:
    """What a guidance law sees at ``time`` = t_k (step ``step``), in G (x north, y east,
    z up); copies, so a law may keep them. Rows are UAVs (n) or in-links (m), the links in
    compressed sparse rows: receiver i's links are ``indptr[i]:indptr[i + 1]``, their
    senders ``indices[...]`` (the topology's order)."""

    time: float
    step: int
    #: The velocity gain γ of Eq. (2) in force.
    gamma: float
    #: Each UAV's own position and velocity as the built-in law uses them: measured (the
    #: estimator's state ξ as the position with sync "estimator").
    position: FloatArray  # (n, 3) [m]
    velocity: FloatArray  # (n, 3) [m/s]
    #: Its slot offset in force, turned into G by its formation axes, and the slot's
    #: velocity and acceleration during a set_offsets transition (zeros otherwise).
    offsets: FloatArray  # (n, 3) [m]
    offset_velocity: FloatArray  # (n, 3) [m/s]
    offset_acceleration: FloatArray  # (n, 3) [m/s²]
    indptr: NDArray[np.int32]  # (n + 1,)
    indices: NDArray[np.int32]  # (m,)
    weights: FloatArray  # (m,): the link weights a_ij
    #: Per in-link, what the receiver holds about the sender and the built-in law uses now
    #: (extrapolated by the age where the radio extrapolates), the sender's slot offset and
    #: its velocity as the receiver turns them; zeros where the link is not used now.
    received_position: FloatArray  # (m, 3)
    received_velocity: FloatArray  # (m, 3)
    received_offsets: FloatArray  # (m, 3)
    received_offset_velocity: FloatArray  # (m, 3)
    age: FloatArray  # (m,): of the data used [s]; inf where the link is not used now
    active: NDArray[np.bool_]  # (m,): the built-in law uses the link now
    alive: NDArray[np.bool_]  # (n,): the UAV is in the formation
    #: The built-in law's terms of state the observation does not carry otherwise: the
    #: acceleration sync's −K3 e* − K4 ∫e* and the avoidance term (zeros when off).
    sync_acceleration: FloatArray  # (n, 3)
    avoidance: FloatArray  # (n, 3)
    #: The virtual leader (None without one): reference point, velocity, planned
    #: acceleration, each UAV's gain b_i; and whether the scenario feeds the leader's
    #: acceleration forward.
    leader_position: FloatArray | None
    leader_velocity: FloatArray | None
    leader_acceleration: FloatArray | None
    leader_weights: FloatArray | None
    leader_feedforward: bool

    @property
    def n(self) -> int:
        return int(self.position.shape[0])

    @cached_property
    def receivers(self) -> NDArray[np.intp]:
        """Per in-link, its receiver (the row of ``indptr`` it belongs to)."""
        return np.repeat(np.arange(self.n), np.diff(self.indptr))


#: A guidance law: the observation → the (n, 3) commanded accelerations [m/s²] in G.
GuidanceLaw = Callable[[Observation], Any]


def _sum_per_receiver(obs: Observation, terms: FloatArray) -> FloatArray:
    """Σ over each receiver's links of the (m, 3) ``terms`` → (n, 3)."""
    n = obs.n
    slots = (obs.receivers[:, None] * 3 + np.arange(3)).ravel()  # (receiver, axis) per entry
    sums = np.bincount(slots, weights=terms.ravel(), minlength=3 * n)
    return np.asarray(sums, dtype=np.float64).reshape(n, 3)


def formation_errors(obs: Observation) -> tuple[FloatArray, FloatArray]:
    """Per UAV the weighted sums over the links in use of the formation-coordinate
    differences, Σ a_l [(ρ_i − δ_i) − (ρ_l − δ_l)] and the same of the velocities relative to
    the slots' motion, with the leader's −b_i terms added: the consensus errors of Eq. (2)."""
    r = obs.receivers
    p = obs.position - obs.offsets
    v = obs.velocity - obs.offset_velocity
    q = obs.received_position - obs.received_offsets
    u = obs.received_velocity - obs.received_offset_velocity
    w = np.where(obs.active, obs.weights, 0.0)[:, None]
    ep = _sum_per_receiver(obs, w * (p[r] - q))
    ev = _sum_per_receiver(obs, w * (v[r] - u))
    if obs.leader_position is not None and obs.leader_weights is not None:
        assert obs.leader_velocity is not None
        b = obs.leader_weights[:, None]
        ep = ep + b * (p - obs.leader_position)
        ev = ev + b * (v - obs.leader_velocity)
    return ep, ev


def _feedforward(obs: Observation) -> FloatArray:
    """The slots' accelerations, the leader's planned one when the scenario feeds it forward."""
    a = obs.offset_acceleration.copy()
    if obs.leader_feedforward and obs.leader_acceleration is not None:
        a += obs.leader_acceleration
    return a


def consensus_law(obs: Observation) -> FloatArray:
    """The paper's law as the built-in loop flies it: Eq. (2) with +γ over the links in use,
    the virtual leader's term −b_i [(ρ_i − δ_i − ρ_L) + γ (v_i − δ̇_i − v_L)], the slots' and
    the leader's accelerations fed forward, and the sync and avoidance terms."""
    ep, ev = formation_errors(obs)
    return -(ep + obs.gamma * ev) + obs.sync_acceleration + _feedforward(obs) + obs.avoidance


def saturated_pd_law(kp: float, kd: float, max_acceleration: float) -> GuidanceLaw:
    """A law of another kind: a_i = a_ff − sat(kp e_i + kd ė_i), where e_i and ė_i are the
    consensus errors of :func:`formation_errors`, sat scales a vector down to the norm
    ``max_acceleration`` [m/s²], and a_ff is the slots' and the leader's planned acceleration.
    A proportional–derivative consensus law with bounded control, as in Ren and Beard,
    *Distributed Consensus in Multi-vehicle Cooperative Control* (Springer 2008), ch. 4."""
    for name, value in (("kp", kp), ("kd", kd), ("max_acceleration", max_acceleration)):
        if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
            raise ValueError(f"{name} = {value!r} must be a finite number > 0")

    def law(obs: Observation) -> FloatArray:
        ep, ev = formation_errors(obs)
        u = kp * ep + kd * ev
        norm = np.linalg.norm(u, axis=1, keepdims=True)
        scale = np.minimum(1.0, max_acceleration / np.maximum(norm, 1e-300))
        return _feedforward(obs) - scale * u

    law.__name__ = f"saturated_pd_law(kp={kp:g}, kd={kd:g}, max_acceleration={max_acceleration:g})"
    return law


def _name(law: Any) -> str:
    return str(getattr(law, "__name__", None) or type(law).__name__)


class FlownLaw:
    """A law as the loop calls it: the observation built, the law's output checked (an
    (n, 3) array of finite numbers) and handed to C++; anything else stops the run with a
    :class:`~uavform.GuidanceError` naming the law, its output and the step."""

    def __init__(self, law: GuidanceLaw, n: int) -> None:
        if not callable(law):
            raise TypeError(
                f"guidance: expected a callable law(obs) -> (n, 3) accelerations, "
                f"got {type(law).__name__}"
            )
        self.law, self.n, self.name = law, n, _name(law)

    def __call__(self, raw: dict[str, Any]) -> FloatArray:
        obs = Observation(**raw)
        when = f"at step {obs.step} (t = {obs.time:g} s)"
        try:
            out = self.law(obs)
        except Exception as exc:
            raise GuidanceError(
                f"guidance law {self.name} raised {type(exc).__name__} {when}: {exc}",
                obs.step,
                obs.time,
            ) from exc
        try:
            a = np.asarray(out, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise GuidanceError(
                f"guidance law {self.name}: its output {when} is not an array of numbers "
                f"({type(out).__name__})",
                obs.step,
                obs.time,
            ) from exc
        if a.shape != (self.n, 3):
            raise GuidanceError(
                f"guidance law {self.name}: its output {when} has shape {a.shape}, expected "
                f"({self.n}, 3): one acceleration [m/s²] in G per UAV",
                obs.step,
                obs.time,
            )
        bad = ~np.isfinite(a).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise GuidanceError(
                f"guidance law {self.name}: its output {when} for UAV {i} is {a[i].tolist()}, "
                f"not finite ({int(bad.sum())} UAVs)",
                obs.step,
                obs.time,
            )
        return np.ascontiguousarray(a)


__all__ = [
    "FlownLaw",
    "GuidanceLaw",
    "Observation",
    "consensus_law",
    "formation_errors",
    "saturated_pd_law",
]
