"""Reinforcement-learning environments over the formation loop (docs/envs.md); the ``[rl]``
extra (gymnasium, pettingzoo).

:class:`FormationEnv` is a Gymnasium environment in which one agent commands every UAV;
:class:`FormationParallelEnv` a PettingZoo parallel environment with one agent per UAV. Both
fly a :class:`~uavform.Simulation` whose guidance law (docs/own_law.md) returns the action of
the step, so everything else — the conversion to references, the servo, the plant, the
radio, the air and the events — runs as in any other run. Importing this module registers
``"uavform/Formation-v0"`` with Gymnasium (``gymnasium.make("uavform/Formation-v0",
scenario=...)``).
"""

from __future__ import annotations

from .._extras import require

require("gymnasium", "rl", "uavform.envs needs gymnasium")
require("pettingzoo", "rl", "uavform.envs needs pettingzoo")

import gymnasium  # noqa: E402

from ._flight import Transition  # noqa: E402
from .formation import FormationEnv  # noqa: E402
from .parallel import FormationParallelEnv  # noqa: E402
from .render import render_top_view  # noqa: E402

#: The Gymnasium id of :class:`FormationEnv`.
ENV_ID = "uavform/Formation-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="uavform.envs:FormationEnv")

__all__ = ["ENV_ID", "FormationEnv", "FormationParallelEnv", "Transition", "render_top_view"]
