"""Scenarios: a mutable dataclass tree that maps one-to-one onto TOML.

``Scenario.paper()`` is the paper's scenario (docs/scenarios.md; shipped as
``uavform/data/paper.toml``). Angles are radians; a TOML file may say ``course_deg`` /
``flight_path_angle_deg`` instead (never both). Unknown keys and wrong types are errors
naming the key path; ranges and consistency are checked by the C++ library, its errors
naming the key path too. One module per section: ``uavs``, ``formation`` (and the
topology), ``guidance`` (and the leader), ``noise``, ``sync``, ``servo``, ``wind`` and
``turbulence`` (the air, docs/wind.md), ``run``, the root in ``root``; the enum names and
defaults in ``names``. The radio is ``comm`` (``[comm]``, ``[[comm.links]]``) and the
mission's schedule ``events`` (``[[events]]``), docs/network.md.
"""

from __future__ import annotations

from .avoidance import Avoidance
from .comm import LOSS_MODELS, ON_LOSSES, PLACEMENTS, Comm, Link
from .events import EVENT_KINDS, Event
from .formation import Formation
from .guidance import Guidance, Leader, Segment
from .names import (
    CONVERSIONS,
    FRAMES,
    PLANTS,
    SERVO_METHODS,
    SYNC_DEFAULT_GAINS,
    SYNC_MODES,
    sync_default_gains,
)
from .noise import Noise
from .root import SECTIONS, Scenario
from .servo import ServoSpec
from .sync import Sync
from .turbulence import Turbulence
from .uavs import UavInitial
from .wind import Gust, Wind

__all__ = [
    "CONVERSIONS", "FRAMES", "Formation", "Guidance", "Gust", "Leader", "Noise", "PLANTS",
    "SECTIONS", "SERVO_METHODS", "SYNC_DEFAULT_GAINS", "SYNC_MODES", "Scenario", "ServoSpec",
    "Sync", "Turbulence", "UavInitial", "Wind", "sync_default_gains",
    "Comm", "EVENT_KINDS", "Event", "LOSS_MODELS", "Link", "ON_LOSSES", "PLACEMENTS",
    "Avoidance", "Segment",
]  # fmt: skip
