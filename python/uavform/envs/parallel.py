"""FormationParallelEnv: a PettingZoo parallel environment with one agent per UAV
(docs/envs.md, "FormationParallelEnv")."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from numpy.typing import NDArray
from pettingzoo import ParallelEnv

from ..scenario import Scenario
from . import _flight
from ._episode import (
    AGE_LIMIT,
    MAX_ACCELERATION,
    POSITION_LIMIT,
    SEPARATION_WEIGHT,
    VELOCITY_LIMIT,
    Episode,
    EpisodeViews,
    draw_seed,
)
from ._flight import (
    FLEET_LIMITS,
    LINK_FEATURES,
    LINK_LIMITS,
    OWN_FEATURES,
    OWN_LIMITS,
    LinkTable,
    RewardFn,
    Transition,
)

FloatArray = NDArray[np.float64]
ObsArray = NDArray[np.float32]


class FormationParallelEnv(EpisodeViews, ParallelEnv[str, ObsArray, FloatArray]):
    """One agent per UAV of ``scenario`` (default: the paper's), named ``"uav_0"`` …,
    all acting at once, one step of ``scenario.dt`` per :meth:`step` (docs/envs.md).

    Each agent's action: Box (3,) float64, its acceleration [m/s²] in G, each component
    within ± ``max_acceleration`` (clipped to it). Its observation: Box (10 + 9 D,) float32
    with D the topology's largest in-degree: :data:`OWN_FEATURES`, then D rows of
    :data:`LINK_FEATURES` (what its radio holds about each in-neighbour, relative to its own
    slot; padded, ``mask`` 1 where the link is in use now). Reward: per agent
    −e_i − w Σ_j max(0, R − d_ij), or ``reward(transition)`` (a float for every agent, or an
    (n,) array per UAV). An agent whose UAV is lost is terminated and removed; every agent
    is terminated when the run diverges and truncated at the scenario's duration.
    """

    metadata: dict[str, Any] = {
        "render_modes": ["rgb_array"],
        "name": "uavform_formation_v0",
        "render_fps": 50,
    }
    OWN_FEATURES = OWN_FEATURES
    LINK_FEATURES = LINK_FEATURES

    def __init__(
        self,
        scenario: Scenario | None = None,
        *,
        max_acceleration: float = MAX_ACCELERATION,
        reward: RewardFn | None = None,
        separation_radius: float | None = None,
        separation_weight: float = SEPARATION_WEIGHT,
        position_limit: float = POSITION_LIMIT,
        velocity_limit: float = VELOCITY_LIMIT,
        age_limit: float = AGE_LIMIT,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 480),
        threads: int = 1,
    ) -> None:
        self._ep = Episode(
            scenario, max_acceleration, separation_radius, separation_weight,
            position_limit, velocity_limit, render_mode, render_size, threads,
        )  # fmt: skip
        self._reward = Episode.checked_reward(reward)
        self.age_limit = _flight.check_limit(age_limit, "age_limit", "s")
        self.render_mode = render_mode
        n = self._ep.n
        self.possible_agents = [f"uav_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.degree = _flight.in_degree(self._ep.scenario)
        ep = self._ep
        limits = (ep.position_limit, ep.velocity_limit, self.age_limit)
        weight = _flight.weight_limit(ep.scenario)
        own = self._own_bound = _flight.limit_vector(OWN_LIMITS, *limits, weight)
        link = self._link_bound = _flight.limit_vector(LINK_LIMITS, *limits, weight)
        high = np.concatenate([own, np.tile(link, self.degree)]).astype(np.float32)
        link_low = -link
        link_low[LINK_FEATURES.index("age") :] = 0.0  # age, weight and mask: never negative
        own_low = -own
        own_low[OWN_FEATURES.index("leader_weight")] = 0.0
        low = np.concatenate([own_low, np.tile(link_low, self.degree)]).astype(np.float32)
        self._observation_spaces = {
            a: spaces.Box(low, high, dtype=np.float32) for a in self.possible_agents
        }
        amax = ep.max_acceleration
        self._action_spaces = {
            a: spaces.Box(-amax, amax, shape=(3,), dtype=np.float64) for a in self.possible_agents
        }
        self._state_bound = _flight.limit_vector(FLEET_LIMITS, *limits)
        state_high = np.broadcast_to(self._state_bound, (n, len(FLEET_LIMITS))).astype(np.float32)
        state_low = -state_high
        state_low[:, -1] = 0.0
        self.state_space = spaces.Box(state_low.ravel(), state_high.ravel(), dtype=np.float32)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / ep.scenario.dt)}
        self._rng: np.random.Generator | None = None
        self._links: LinkTable | None = None

    # ------------------------------------------------------------------ spaces
    def observation_space(self, agent: str) -> spaces.Box:
        self._check_agent(agent)
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        self._check_agent(agent)
        return self._action_spaces[agent]

    # ------------------------------------------------------------------ the API
    def reset(
        self, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, ObsArray], dict[str, dict[str, Any]]]:
        """A new run: with ``seed``, the Simulation of that seed (bit for bit the same
        episode); without, a seed drawn from the generator that the last ``seed`` seeded."""
        if seed is not None or self._rng is None:
            self._rng, _ = seeding.np_random(seed)
        run_seed = seed if seed is not None else draw_seed(self._rng)
        t = self._ep.start(run_seed)
        self._links = LinkTable(t.observation, self.degree)
        self.agents = [a for a in self.possible_agents if t.alive[self._index[a]]]
        obs = self._observe(t)
        infos = self._infos(t, self.agents)
        return {a: obs[self._index[a]] for a in self.agents}, infos

    def step(
        self, actions: dict[str, Any]
    ) -> tuple[
        dict[str, ObsArray],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Fly every live agent's action for one step of ``dt``; every live agent needs one
        (the actions of agents already removed are ignored)."""
        flight = self._ep.current()
        if not self.agents:
            raise RuntimeError("step: every agent is done; call reset()")
        unknown = [name for name in actions if name not in self._index]
        if unknown:
            raise ValueError(f"actions: {unknown[0]!r} is not an agent of this environment")
        live = self.agents
        missing = [name for name in live if name not in actions]
        if missing:
            raise ValueError(f"actions: no action for the live agent(s) {', '.join(missing)}")
        given = np.asarray([actions[name] for name in live], dtype=np.float64)
        if given.shape != (len(live), 3):
            raise ValueError("actions: each agent's action is 3 accelerations [m/s²] in G")
        a = np.zeros((self._ep.n, 3))
        idx = [self._index[name] for name in live]
        a[idx] = given
        t = flight.advance(self._ep.clip(a))
        diverged = t.status == "diverged"
        truncated_all = t.status == "ok"
        obs = self._observe(t)
        rewards = self._rewards(t)
        term = {name: diverged or not bool(t.alive[self._index[name]]) for name in live}
        trunc = {name: truncated_all for name in live}
        self.agents = [name for name in live if not (term[name] or trunc[name])]
        if flight.sim.finished:
            self.agents = []
        reward_list = rewards[idx].tolist()
        return (
            {name: obs[i] for name, i in zip(live, idx, strict=True)},
            dict(zip(live, reward_list, strict=True)),
            term,
            trunc,
            self._infos(t, live),
        )

    def state(self) -> ObsArray:
        """The global state for centralized training: FormationEnv's observation, flat."""
        t = self._ep.current().transition
        return _flight.fleet_features(t.observation, self._state_bound).ravel()

    def close(self) -> None:
        """Nothing to release."""

    # ------------------------------------------------------------------ internals
    def _check_agent(self, agent: str) -> None:
        if agent not in self._index:
            raise KeyError(f"{agent!r} is not an agent of this environment")

    def _observe(self, t: Transition) -> ObsArray:
        assert self._links is not None
        return _flight.agent_features(t.observation, self._links, self._own_bound, self._link_bound)

    def _rewards(self, t: Transition) -> FloatArray:
        if self._reward is None:
            return _flight.agent_rewards(t, self._ep.separation_weight, self._ep.position_limit)
        r = np.asarray(self._reward(t), dtype=np.float64)
        if r.ndim == 0:
            return np.full(self._ep.n, float(r))
        if r.shape != (self._ep.n,):
            raise ValueError(
                f"reward: expected a number or {self._ep.n} per-UAV rewards, got shape {r.shape}"
            )
        return r

    def _infos(self, t: Transition, agents: list[str]) -> dict[str, dict[str, Any]]:
        assert self._links is not None
        fleet = {
            "time": t.time,
            "step": t.step,
            "status": t.status,
            "reason": t.reason,
            "seed": self._ep.current().seed,
            "formation_error": _flight.formation_error(
                t.state.position, t.observation.offsets, t.alive
            ),
        }
        e, s = t.slot_error.tolist(), t.separation.tolist()
        heard = np.bincount(self._links.receiver[t.observation.active], minlength=self._ep.n)
        k = heard.tolist()
        out = {}
        for name in agents:
            i = self._index[name]
            out[name] = {**fleet, "slot_error": e[i], "separation": s[i], "neighbours": k[i]}
        return out
