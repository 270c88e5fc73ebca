"""FormationEnv: a Gymnasium environment in which one agent commands every UAV of a scenario
(docs/envs.md, "FormationEnv")."""

from __future__ import annotations

from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from ..scenario import Scenario
from . import _flight
from ._episode import (
    MAX_ACCELERATION,
    POSITION_LIMIT,
    SEPARATION_WEIGHT,
    VELOCITY_LIMIT,
    Episode,
    EpisodeViews,
    draw_seed,
)
from ._flight import FLEET_FEATURES, FLEET_LIMITS, RewardFn, Transition

FloatArray = NDArray[np.float64]
ObsArray = NDArray[np.float32]


class FormationEnv(EpisodeViews, gym.Env[ObsArray, FloatArray]):
    """One agent commands every UAV of ``scenario`` (default: the paper's), one step of
    ``scenario.dt`` per :meth:`step` (docs/envs.md).

    Action: Box (n, 3) float64, the accelerations [m/s²] in G (x north, y east, z up), each
    component within ± ``max_acceleration`` (clipped to it). Observation: Box (n, 16)
    float32, per UAV the columns :data:`FEATURES` (measured state; positions clipped to
    ± ``position_limit`` [m], velocities to ± ``velocity_limit`` [m/s]); ``flatten=True``
    flattens both spaces. Reward: ``reward(transition) -> float`` (a
    :class:`~uavform.envs.Transition`), by default −mean e_i − w · mean Σ_j max(0, R − d_ij)
    with R = ``separation_radius`` (default: the scenario's avoidance radius, else its
    wing span) and w = ``separation_weight``. Terminated when the run diverges or a UAV is
    lost; truncated when it reaches the scenario's duration.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 50}
    #: The observation's columns.
    FEATURES = FLEET_FEATURES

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
        flatten: bool = False,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 480),
        threads: int = 1,
    ) -> None:
        self._ep = Episode(
            scenario, max_acceleration, separation_radius, separation_weight,
            position_limit, velocity_limit, render_mode, render_size, threads,
        )  # fmt: skip
        self._reward = Episode.checked_reward(reward)
        self._flatten = bool(flatten)
        self.render_mode = render_mode
        n = self._ep.n
        amax = self._ep.max_acceleration
        act_shape = (3 * n,) if self._flatten else (n, 3)
        self.action_space = spaces.Box(-amax, amax, shape=act_shape, dtype=np.float64)
        self._bound = _flight.limit_vector(
            FLEET_LIMITS, self._ep.position_limit, self._ep.velocity_limit
        )
        high = np.broadcast_to(self._bound, (n, self._bound.size)).astype(np.float32)
        low = -high
        low[:, -1] = 0.0  # the alive flag
        if self._flatten:
            low, high = low.ravel(), high.ravel()
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self._ep.scenario.dt)}
        self._done = False

    # ------------------------------------------------------------------ the API
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsArray, dict[str, Any]]:
        """A new run of the scenario: with ``seed``, the Simulation of that seed (the same
        seed, the same episode bit for bit); without, a seed drawn from the environment's
        generator (seeded by the last ``seed`` given)."""
        super().reset(seed=seed)
        run_seed = seed if seed is not None else draw_seed(self.np_random)
        t = self._ep.start(run_seed)
        self._done = False
        return self._observe(t), self._ep.info(t)

    def step(self, action: Any) -> tuple[ObsArray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Fly ``action`` for one step of ``dt``."""
        flight = self._ep.current()
        if self._done:
            raise RuntimeError("step: the episode has ended; call reset()")
        t = flight.advance(self._ep.clip(action))
        terminated = t.status == "diverged" or not bool(t.alive.all())
        truncated = t.status == "ok"
        self._done = terminated or truncated or flight.sim.finished
        return self._observe(t), self._score(t), terminated, truncated, self._ep.info(t)

    # ------------------------------------------------------------------ internals
    def _observe(self, t: Transition) -> ObsArray:
        x = _flight.fleet_features(t.observation, self._bound)
        return x.ravel() if self._flatten else x

    def _score(self, t: Transition) -> float:
        if self._reward is not None:
            return float(self._reward(t))
        r = _flight.agent_rewards(t, self._ep.separation_weight, self._ep.position_limit)
        alive = t.alive
        return float(r[alive].mean()) if alive.any() else 0.0
