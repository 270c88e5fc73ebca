"""What both environments share (docs/envs.md): their options, validated, the episode's run,
the action's clipping, the info dict and the rendering."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..laws import Observation
from ..scenario import Scenario
from ..simulation import Simulation
from . import _flight
from ._flight import Flight, Transition
from .render import render_top_view

FloatArray = NDArray[np.float64]

#: The defaults of the options (docs/envs.md).
MAX_ACCELERATION = 10.0  # [m/s²] per component
POSITION_LIMIT = 1000.0  # [m]
VELOCITY_LIMIT = 100.0  # [m/s]
AGE_LIMIT = 10.0  # [s]
SEPARATION_WEIGHT = 1.0


class Episode:
    """What both environments share: the validated options, the seeding, the episode's run,
    the action's clipping and the rendering."""

    def __init__(
        self,
        scenario: Scenario | None,
        max_acceleration: float,
        separation_radius: float | None,
        separation_weight: float,
        position_limit: float,
        velocity_limit: float,
        render_mode: str | None,
        render_size: tuple[int, int],
        threads: int,
    ) -> None:
        if scenario is None:
            scenario = Scenario.paper()
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario: expected a uavform.Scenario, got {type(scenario).__name__}")
        self.scenario = scenario.copy().validate()
        self.n = self.scenario.n
        self.max_acceleration = _flight.check_limit(max_acceleration, "max_acceleration", "m/s²")
        self.separation_radius = (
            _flight.default_radius(self.scenario)
            if separation_radius is None
            else _flight.check_limit(separation_radius, "separation_radius", "m")
        )
        w = separation_weight
        if (
            isinstance(w, bool)
            or not isinstance(w, (int, float))
            or not (math.isfinite(w) and w >= 0)
        ):
            raise ValueError(f"separation_weight = {w!r} must be a finite number >= 0")
        self.separation_weight = float(w)
        self.position_limit = _flight.check_limit(position_limit, "position_limit", "m")
        self.velocity_limit = _flight.check_limit(velocity_limit, "velocity_limit", "m/s")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r} must be None or 'rgb_array'")
        self.render_mode = render_mode
        if (
            not isinstance(render_size, tuple)
            or len(render_size) != 2
            or not all(isinstance(x, int) and x >= 16 for x in render_size)
        ):
            raise ValueError(f"render_size = {render_size!r} must be (height, width), each >= 16")
        self.render_size = render_size
        self.threads = threads
        self.flight: Flight | None = None

    @staticmethod
    def checked_reward(reward: Any) -> Any:
        if reward is not None and not callable(reward):
            raise TypeError(f"reward: expected a callable reward(transition), got {reward!r}")
        return reward

    def start(self, seed: int) -> Transition:
        self.flight = Flight(self.scenario, seed, self.separation_radius, self.threads)
        return self.flight.transition

    def current(self) -> Flight:
        if self.flight is None:
            raise RuntimeError("the environment has not been reset: call reset() first")
        return self.flight

    def clip(self, action: Any) -> FloatArray:
        """The (n, 3) accelerations: the action as float64, each component clipped to
        ± max_acceleration; a ValueError for a wrong size or a non-finite entry."""
        a = np.asarray(action, dtype=np.float64)
        if a.size != 3 * self.n:
            raise ValueError(
                f"action: expected {self.n} × 3 accelerations [m/s²], got shape {a.shape}"
            )
        a = a.reshape(self.n, 3)
        if not np.isfinite(a).all():
            raise ValueError("action: every acceleration must be finite")
        return np.clip(a, -self.max_acceleration, self.max_acceleration)

    def image(self) -> NDArray[np.uint8]:
        t = self.current().transition
        alive = t.alive
        pos, offsets = t.state.position, t.observation.offsets
        q = pos - offsets
        centre = q[alive].mean(axis=0) if alive.any() else np.zeros(3)
        leader = t.observation.leader_position
        return render_top_view(pos, centre + offsets, alive, leader, self.render_size)

    def info(self, t: Transition) -> dict[str, Any]:
        alive = t.alive
        e = t.slot_error[alive]
        return {
            "time": t.time,
            "step": t.step,
            "status": t.status,
            "reason": t.reason,
            "seed": self.current().seed,
            "alive": alive.copy(),
            "slot_error": t.slot_error.copy(),
            "mean_slot_error": float(e.mean()) if e.size else math.nan,
            "formation_error": _flight.formation_error(
                t.state.position, t.observation.offsets, alive
            ),
            "min_separation": t.min_separation,
        }


def draw_seed(rng: np.random.Generator) -> int:
    """A run seed from the environment's generator (a reset without a seed)."""
    return int(rng.integers(0, 2**63, dtype=np.int64))


class EpisodeViews:
    """What both environments give a policy and a user: the observation a guidance law sees,
    the episode's run, the last transition, the scenario, and the rendering (on ``self._ep``,
    the environment's :class:`Episode`, and ``self.render_mode``)."""

    _ep: Episode
    render_mode: str | None

    def observation_for_law(self) -> Observation:
        """The observation a guidance law sees now (:class:`uavform.laws.Observation`) for
        the whole fleet: ``consensus_law(env.observation_for_law())`` is the paper law's
        command (row i for UAV i), and any law written on it takes it the same way."""
        return self._ep.current().transition.observation

    @property
    def simulation(self) -> Simulation:
        """The episode's run (read it; stepping it by hand desynchronizes the environment)."""
        return self._ep.current().sim

    @property
    def transition(self) -> Transition:
        """What the last step (or the reset) led to."""
        return self._ep.current().transition

    @property
    def scenario(self) -> Scenario:
        """A copy of the scenario the environment flies."""
        return self._ep.scenario.copy()

    def render(self) -> NDArray[np.uint8] | None:
        """With ``render_mode="rgb_array"`` the (H, W, 3) uint8 top view of the formation
        (docs/envs.md, "Rendering"); None otherwise."""
        if self.render_mode != "rgb_array":
            import gymnasium as gym

            gym.logger.warn("render: no render_mode was given (render_mode='rgb_array')")
            return None
        return self._ep.image()
