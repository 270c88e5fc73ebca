"""Exception types of uavform.

Every error raised for bad input is a :class:`ValueError` (or a subclass) whose message
names the offending field. Domain failures have their own subclasses.
"""

from __future__ import annotations

from . import _core

#: Raised when a trim request has no solution inside the flight envelope; the message
#: names the limit that was hit (stall, elevator, throttle, ...). Subclass of ValueError.
TrimError = _core.TrimError


class ConfigError(ValueError):
    """A configuration file or mapping has unknown, missing or mistyped keys."""


__all__ = ["ConfigError", "TrimError"]
