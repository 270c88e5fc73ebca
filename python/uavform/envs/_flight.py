"""One episode of an environment (docs/envs.md): a :class:`~uavform.Simulation` that flies
the action in force through a guidance law, and what the environments read after each step.

The law the simulation is given returns the action the environment was last handed: the
environment stores it, advances the run one step of ``dt`` and reads the observation at the
new t_k (what a law would see next), the true state, and from both the slot errors, the
separation penalty and whether the episode ends.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist

from ..laws import Observation
from ..scenario import Scenario
from ..simulation import Simulation, SimulationState

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Up to this many UAVs every pairwise distance is computed for the separation (numpy over
#: the pairs' indices up to NUMPY_PAIRS_UP_TO, scipy's pdist beyond: each the faster there);
#: beyond it a k-d tree finds the pairs closer than the radius and the nearest neighbours.
NUMPY_PAIRS_UP_TO = 24
DENSE_PAIRS_UP_TO = 400

#: What a step ended in: "running", or the run's status once it has finished ("ok": the
#: scenario's duration reached; "diverged": docs/metrics.md, "Divergence").
RUNNING = "running"


@dataclass(frozen=True)
class Transition:
    """What one step of an environment led to, at the new time t_k: the argument of a
    custom ``reward`` (docs/envs.md, "Reward"). Arrays are per UAV (n rows)."""

    #: t_k [s] and k after the step.
    time: float
    step: int
    #: The accelerations [m/s²] in G flown during the step (the action, clipped).
    action: FloatArray  # (n, 3)
    #: What a guidance law sees at t_k (measured state, offsets, radio).
    observation: Observation
    #: The true state at t_k.
    state: SimulationState
    #: Whether each UAV is still in the formation.
    alive: BoolArray  # (n,)
    #: Slot error e_i [m] of each UAV in the formation (true positions; NaN for a lost UAV).
    slot_error: FloatArray  # (n,)
    #: Separation penalty of each UAV: Σ_j max(0, R − d_ij) [m] over the other UAVs in the
    #: formation (true positions; 0 for a lost UAV).
    separation: FloatArray  # (n,)
    #: The separation radius R [m] in force.
    separation_radius: float
    #: The smallest distance between two UAVs in the formation [m] (inf below two).
    min_separation: float
    #: "running", "ok" (the duration reached) or "diverged", and the run's reason.
    status: str
    reason: str


def norms(v: FloatArray) -> FloatArray:
    """The Euclidean norm of each row."""
    return np.sqrt(np.einsum("ij,ij->i", v, v))


def slot_errors(position: FloatArray, offsets: FloatArray, alive: BoolArray) -> FloatArray:
    """e_i = |q_i − mean_j q_j|, q_i = ρ_i − δ_i, the mean over the UAVs in the formation
    (docs/metrics.md, "Slot error"); NaN for a lost UAV."""
    q = (position - offsets)[alive]
    e = np.full(position.shape[0], np.nan)
    if q.shape[0]:
        e[alive] = norms(q - q.sum(axis=0) / q.shape[0])
    return e


def pair_distances(x: FloatArray) -> tuple[FloatArray, NDArray[np.intp], NDArray[np.intp]]:
    """|x_i − x_j| for every pair i < j (pdist's order), with i and j."""
    i, j = _pairs(x.shape[0])
    if x.shape[0] <= NUMPY_PAIRS_UP_TO:
        return norms(x[i] - x[j]), i, j
    return pdist(x), i, j


def separation(position: FloatArray, alive: BoolArray, radius: float) -> tuple[FloatArray, float]:
    """Per UAV Σ_j max(0, R − d_ij) over the other UAVs in the formation, and the smallest
    distance between two of them (inf below two; NaN when a position is not finite)."""
    n = position.shape[0]
    penalty = np.zeros(n)
    idx = np.flatnonzero(alive)
    p = position[idx]
    if idx.size < 2 or not np.isfinite(p).all():
        return penalty, math.inf if idx.size < 2 else math.nan
    if idx.size <= DENSE_PAIRS_UP_TO:
        d, i, j = pair_distances(p)
        closest = float(d.min())
    else:
        tree = cKDTree(p)
        closest = float(tree.query(p, k=2)[0][:, 1].min())
        ij = tree.query_pairs(radius, output_type="ndarray")
        i, j = ij[:, 0], ij[:, 1]
        d = norms(p[i] - p[j])
    close = d < radius
    if close.any():
        w = radius - d[close]
        k = idx.size
        penalty[idx] = np.bincount(i[close], w, k) + np.bincount(j[close], w, k)
    return penalty, closest


_PAIRS: dict[int, tuple[NDArray[np.intp], NDArray[np.intp]]] = {}


def _pairs(n: int) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """The (i, j), i < j, in pdist's order (kept per n up to DENSE_PAIRS_UP_TO)."""
    if n in _PAIRS:
        return _PAIRS[n]
    i, j = np.triu_indices(n, k=1)
    pairs = (i.astype(np.intp), j.astype(np.intp))
    if n <= DENSE_PAIRS_UP_TO:
        _PAIRS[n] = pairs
    return pairs


def formation_error(position: FloatArray, offsets: FloatArray, alive: BoolArray) -> float:
    """E = max_{i<j} |q_i − q_j| over the UAVs in the formation (docs/metrics.md), exactly.
    Beyond DENSE_PAIRS_UP_TO UAVs not every pair is compared: a farthest-point pass gives a
    pair at distance L; a pair farther apart than L has e_i + e_j ≥ |q_i − q_j| > L, so
    both of its UAVs have e ≥ L − max e, and only those are compared."""
    q = (position - offsets)[alive]
    if q.shape[0] < 2:
        return 0.0
    if not np.isfinite(q).all():
        return math.nan
    if q.shape[0] <= DENSE_PAIRS_UP_TO:
        return float(pair_distances(q)[0].max())
    e = norms(q - q.mean(axis=0))
    a = int(np.argmax(e))
    b = int(np.argmax(norms(q - q[a])))
    lower = float(np.max(norms(q - q[b])))
    # The slack covers the rounding of e against the pairs' distances.
    rim = q[e >= lower - e.max() - 1e-9 * (1.0 + lower)]
    return max(lower, float(pair_distances(rim)[0].max())) if rim.shape[0] >= 2 else lower


class _Command:
    """The guidance law an episode flies: the action in force, whatever it observes."""

    def __init__(self, action: FloatArray) -> None:
        self.action = action
        self.__name__ = "the environment's action"

    def __call__(self, obs: Observation) -> FloatArray:
        return self.action


class Flight:
    """One episode: the run, the action in force and what the last step led to."""

    def __init__(
        self,
        scenario: Scenario,
        seed: int,
        separation_radius: float,
        threads: int = 1,
    ) -> None:
        self.n = scenario.n
        self.radius = separation_radius
        # The action in force, in a holder of its own: the law the C++ run keeps refers to it,
        # not to this Flight (a law that referred back to its own Simulation would make a
        # cycle through C++ that the garbage collector cannot see).
        self._command = _Command(np.zeros((self.n, 3)))
        self.sim = Simulation(scenario, seed, threads=threads, guidance=self._command)
        self.seed = seed
        self.transition = self._read(self.action)

    @property
    def action(self) -> FloatArray:
        return self._command.action

    def advance(self, action: FloatArray) -> Transition:
        """Fly ``action`` ((n, 3) finite accelerations [m/s²] in G) for one step."""
        self._command.action = action
        self.sim.step(1)
        self.transition = self._read(action)
        return self.transition

    def _read(self, action: FloatArray) -> Transition:
        sim = self.sim
        obs = sim.observation()
        state = sim.state
        alive = obs.alive.copy()
        status, reason = RUNNING, ""
        if sim.finished:
            result = sim.result()
            status, reason = result.status, result.reason
        penalty, closest = separation(state.position, alive, self.radius)
        return Transition(
            time=obs.time,
            step=obs.step,
            action=action,
            observation=obs,
            state=state,
            alive=alive,
            slot_error=slot_errors(state.position, obs.offsets, alive),
            separation=penalty,
            separation_radius=self.radius,
            min_separation=closest,
            status=status,
            reason=reason,
        )


def agent_rewards(t: Transition, weight: float, cap: float = math.inf) -> FloatArray:
    """Per UAV r_i = −e_i − w Σ_j max(0, R − d_ij); a slot error that is not finite (a
    vehicle that diverged) counts as ``cap``; 0 for a lost UAV."""
    e = np.where(np.isfinite(t.slot_error), t.slot_error, cap)
    r = -e - weight * t.separation
    return np.where(t.alive, r, 0.0)


def fleet_features(obs: Observation, bound: FloatArray) -> NDArray[np.float32]:
    """The (n, 16) centralized observation (docs/envs.md, "FormationEnv"), float32, each
    column clipped to ± its ``bound`` (:func:`limit_vector` of FLEET_LIMITS): the slot
    position and velocity relative to the formation's mean (6), the measured velocity (3),
    the slot position and velocity relative to the virtual leader (6; zeros without one),
    and whether the UAV is in the formation (1). A lost UAV's row is zeros."""
    alive = obs.alive
    q = obs.position - obs.offsets
    u = obs.velocity - obs.offset_velocity
    out = np.zeros((obs.n, len(FLEET_FEATURES)))
    count = np.count_nonzero(alive)
    if count:
        out[:, 0:3] = q - q[alive].sum(axis=0) / count
        out[:, 3:6] = u - u[alive].sum(axis=0) / count
    out[:, 6:9] = obs.velocity
    if obs.leader_position is not None and obs.leader_velocity is not None:
        out[:, 9:12] = q - obs.leader_position
        out[:, 12:15] = u - obs.leader_velocity
    out[:, 15] = alive
    out[~alive] = 0.0
    return clip_features(out, bound)


#: The columns of :func:`fleet_features`.
FLEET_FEATURES = (
    "slot_x", "slot_y", "slot_z", "slot_vx", "slot_vy", "slot_vz",
    "vx", "vy", "vz",
    "leader_x", "leader_y", "leader_z", "leader_vx", "leader_vy", "leader_vz",
    "alive",
)  # fmt: skip
#: Which limit bounds each column: p (position), v (velocity), a (age), 1 (a flag or weight).
FLEET_LIMITS = "pppvvvvvvpppvvv1"

#: The own part of an agent's observation (:func:`agent_features`) and each link's part.
OWN_FEATURES = (
    "vx", "vy", "vz",
    "leader_x", "leader_y", "leader_z", "leader_vx", "leader_vy", "leader_vz", "leader_weight",
)  # fmt: skip
OWN_LIMITS = "vvvpppvvvw"
LINK_FEATURES = ("dx", "dy", "dz", "dvx", "dvy", "dvz", "age", "weight", "mask")
LINK_LIMITS = "pppvvvaw1"


def clip_features(x: FloatArray, bound: FloatArray) -> NDArray[np.float32]:
    """``x`` (rows of features) as float32, non-finite entries zeroed and each column
    clipped to ± its ``bound``."""
    if not np.isfinite(x).all():
        x = np.nan_to_num(x, nan=0.0, posinf=0.0, neginf=0.0)
    np.minimum(x, bound, out=x)
    np.maximum(x, -bound, out=x)
    return x.astype(np.float32)


def limit_vector(
    limits: str, position: float, velocity: float, age: float = 1.0, weight: float = 1.0
) -> FloatArray:
    """The bound of each column: ``limits`` has one letter per column, p (a position [m]),
    v (a velocity [m/s]), a (an age [s]), w (a link weight or a leader gain) or 1 (a flag)."""
    values = {"p": position, "v": velocity, "a": age, "w": weight, "1": 1.0}
    return np.array([values[c] for c in limits])


def weight_limit(scenario: Scenario) -> float:
    """The largest link weight a_ij or leader gain b_i of the scenario, at least 1."""
    w = [1.0, *(abs(x) for _, _, x in scenario.topology.edges)]
    leader = scenario.guidance.leader
    if leader is not None:
        w.extend(np.abs(np.asarray(leader.weights, dtype=np.float64)).tolist())
    return float(max(w))


def in_degree(scenario: Scenario) -> int:
    """The largest number of UAVs one UAV hears (the topology's largest in-degree)."""
    receivers = [i for _, i, _ in scenario.topology.edges]
    return int(np.bincount(receivers, minlength=scenario.n).max()) if receivers else 0


class LinkTable:
    """Where each in-link goes in its receiver's padded table of ``degree`` rows: receiver
    i's links (its CSR row of the observation) fill rows 0.. in the topology's order."""

    def __init__(self, obs: Observation, degree: int) -> None:
        counts = np.diff(obs.indptr)
        if counts.size and int(counts.max()) > degree:
            raise RuntimeError(f"a UAV hears {int(counts.max())} others, more than {degree}")
        self.degree = degree
        self.receiver = np.repeat(np.arange(obs.n), counts)
        self.slot = np.arange(self.receiver.size) - np.repeat(obs.indptr[:-1], counts)


def agent_features(
    obs: Observation, links: LinkTable, own_bound: FloatArray, link_bound: FloatArray
) -> NDArray[np.float32]:
    """Every agent's observation (docs/envs.md, "FormationParallelEnv") as an
    (n, 10 + 9 D) float32 array: its own part (measured velocity; slot position and
    velocity relative to the virtual leader and the leader gain b_i, zeros without one),
    then per in-neighbour row (D of them, padded): the neighbour's slot position and
    velocity relative to its own, as its radio holds them, the age of that data, the link
    weight and a mask (1: the link is in use now). Rows of links not in use are zeros."""
    n, d = obs.n, links.degree
    q = obs.position - obs.offsets
    u = obs.velocity - obs.offset_velocity
    own = np.zeros((n, len(OWN_FEATURES)))
    own[:, 0:3] = obs.velocity
    if obs.leader_position is not None and obs.leader_velocity is not None:
        assert obs.leader_weights is not None
        own[:, 3:6] = q - obs.leader_position
        own[:, 6:9] = u - obs.leader_velocity
        own[:, 9] = obs.leader_weights
    table = np.zeros((n, d, len(LINK_FEATURES)))
    on = obs.active
    r, s = links.receiver[on], links.slot[on]
    table[r, s, 0:3] = (obs.received_position - obs.received_offsets)[on] - q[r]
    table[r, s, 3:6] = (obs.received_velocity - obs.received_offset_velocity)[on] - u[r]
    table[r, s, 6] = obs.age[on]
    table[r, s, 7] = obs.weights[on]
    table[r, s, 8] = 1.0
    own32 = clip_features(own, own_bound)
    table32 = clip_features(table.reshape(n * d, -1), link_bound)
    return np.concatenate([own32, table32.reshape(n, d * len(LINK_FEATURES))], axis=1)


def check_limit(value: Any, name: str, unit: str) -> float:
    """A positive finite number, or a ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name}: expected a number [{unit}], got {type(value).__name__}")
    v = float(value)
    if not (math.isfinite(v) and v > 0.0):
        raise ValueError(f"{name} = {v!r} must be finite and > 0 [{unit}]")
    return v


def default_radius(scenario: Scenario) -> float:
    """The scenario's avoidance radius when it has one, else its airframe's wing span."""
    r = float(scenario.avoidance.radius)
    return r if r > 0.0 else float(scenario.airframe.b)


RewardFn = Callable[[Transition], Any]
