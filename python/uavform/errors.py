"""Exception types of uavform.

Every error raised for bad input is a :class:`ValueError` (or a subclass) whose message
names the offending field. Domain failures have their own subclasses.
"""

from __future__ import annotations

from . import _core

#: Raised when a trim request has no solution inside the flight envelope; the message
#: names the limit that was hit (stall, elevator, throttle, altitude, ...). Subclass of
#: ValueError.
TrimError = _core.TrimError


class ConfigError(ValueError):
    """A scenario or parameter file has unknown, missing, mistyped or out-of-range keys.

    ``path`` is the key path of the offending field (``"scenario.uavs[3].position"``) when
    it is known; the message then starts with it. The C++ library's validation errors
    arrive as this class.
    """

    def __init__(self, message: str, path: str | None = None) -> None:
        super().__init__(message)
        self.path = path

    def within(self, where: str) -> ConfigError:
        """The same error with its key path below the table ``where``."""
        if self.path is None:
            return ConfigError(f"{where}: {self}")
        return ConfigError(f"{where}.{self}", path=f"{where}.{self.path}")

    def __reduce__(self) -> tuple[object, ...]:
        return (ConfigError, (str(self), self.path))


class GuidanceError(RuntimeError):
    """A guidance law flown from outside the loop (docs/own_law.md) raised, or returned what
    cannot be flown (not an (n, 3) array of finite accelerations). The message names the law,
    its output and the step; ``step`` and ``time`` [s] say when, and ``result`` holds the
    run's records up to that step (a :class:`~uavform.SimulationResult`, set by the
    simulation that called the law; None for a streamed run, whose file is not kept). The
    law's own exception is the ``__cause__``."""

    def __init__(self, message: str, step: int | None = None, time: float | None = None):
        super().__init__(message)
        self.step = step
        self.time = time
        self.result: object = None

    def __reduce__(self) -> tuple[object, ...]:
        return (GuidanceError, (str(self), self.step, self.time))


# The C++ validation error (SpecError) is raised as ConfigError, its key path attached.
_core._set_config_error(ConfigError)

__all__ = ["ConfigError", "GuidanceError", "TrimError"]
