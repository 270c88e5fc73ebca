"""Findings of single settings: settings that nothing reads, angles in degrees given to a
radian key."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .finding import Finding, _warning

if TYPE_CHECKING:
    from ..scenario import Scenario

_TWO_PI = 2.0 * math.pi


def _differs(value: Any, default: Any) -> bool:
    try:
        return not np.array_equal(np.asarray(value, dtype=float), np.asarray(default, dtype=float))
    except (TypeError, ValueError):
        return value != default


def _no_effect(path: str, value: Any, why: str, fix: str) -> Finding:
    shown = value if isinstance(value, str) else (
        np.asarray(value, dtype=float).tolist() if np.ndim(value) else f"{float(value):g}"
    )  # fmt: skip
    if isinstance(shown, str) and isinstance(value, str):
        shown = repr(value)
    return _warning("no_effect", path, f"{path} = {shown} has no effect {why}; {fix}")


def _setting_findings(sc: Scenario) -> list[Finding]:
    from ..scenario import Comm, Noise, Turbulence

    found: list[Finding] = []
    t, t0 = sc.turbulence, Turbulence()
    if t.model == "none":
        for key in ("intensity", "sigma", "length", "correlation"):
            value = getattr(t, key)
            if _differs(value, getattr(t0, key)):
                found.append(
                    _no_effect(
                        f"turbulence.{key}",
                        value,
                        "while turbulence.model = 'none' (still air)",
                        "set turbulence.model = 'dryden' to fly the turbulence, or remove it",
                    )  # fmt: skip
                )
    y = sc.sync
    if y.mode == "off":
        for key in ("K3", "K4"):
            value = getattr(y, key)
            if value is not None:
                found.append(
                    _no_effect(
                        f"sync.{key}",
                        value,
                        "while sync.mode = 'off'",
                        "set sync.mode = 'estimator' or 'acceleration' to use it, or remove it",
                    )  # fmt: skip
                )
    c, c0 = sc.comm, Comm()
    if c.loss_model == "bernoulli":
        for key in ("p_good_to_bad", "p_bad_to_good", "loss_bad"):
            value = getattr(c, key)
            if _differs(value, getattr(c0, key)):
                found.append(
                    _no_effect(
                        f"comm.{key}",
                        value,
                        "with comm.loss_model = 'bernoulli'",
                        "set comm.loss_model = 'gilbert_elliott' to use the chain, or remove it",
                    )  # fmt: skip
                )
    else:
        why = "with comm.loss_model = 'gilbert_elliott' (the chain alone sets the losses)"
        fix = "set comm.loss_model = 'bernoulli' to use it, or remove it"
        if _differs(c.loss, c0.loss):
            found.append(_no_effect("comm.loss", c.loss, why, fix))
        for q, link in enumerate(c.links):
            if link.loss is not None:
                found.append(_no_effect(f"comm.links[{q}].loss", link.loss, why, fix))
    nz, nz0 = sc.noise, Noise()
    if nz.model == "white" and _differs(nz.correlation_time, nz0.correlation_time):
        found.append(
            _no_effect(
                "noise.correlation_time",
                nz.correlation_time,
                "with noise.model = 'white'",
                "set noise.model = 'gauss_markov' to use it, or remove it",
            )  # fmt: skip
        )
    sv = sc.servo
    if sv.K_lon is None:
        unused = ("Q_lon", "R_lon", "Q_lat", "R_lat") if sv.method == "place" else (
            "poles_lon", "poles_lat")  # fmt: skip
        other = "lqr" if sv.method == "place" else "place"
        for key in unused:
            value = getattr(sv, key)
            if value is not None:
                found.append(
                    _warning(
                        "no_effect",
                        f"servo.{key}",
                        f"servo.{key} has no effect with servo.method = {sv.method!r}; set "
                        f"servo.method = {other!r} to use it, or remove it",
                    )
                )
    g = sc.guidance
    if g.leader is not None and not np.any(np.asarray(g.leader.weights, dtype=float) > 0):
        found.append(
            _warning(
                "no_effect",
                "guidance.leader.weights",
                "the virtual leader has no effect: every weight is 0, so no UAV hears it; "
                "give a weight > 0 to the UAVs that should follow it, or remove the leader",
            )
        )
    found += _after_the_end(sc)
    return found


def _after_the_end(sc: Scenario) -> list[Finding]:
    """Events and gusts that start after the run ends never act."""
    found = []
    end = float(sc.duration)
    for k, e in enumerate(sc.events):
        if float(e.time) > end:
            found.append(
                _warning(
                    "no_effect",
                    f"events[{k}].time",
                    f"events[{k}] ({e.kind} at {e.time:g} s) has no effect: the run ends at "
                    f"{end:g} s; make duration longer or the event earlier",
                )
            )
    for k, gust in enumerate(sc.wind.gusts):
        start = float(gust.start if hasattr(gust, "start") else gust["start"])  # type: ignore[index]
        if start >= end:
            found.append(
                _warning(
                    "no_effect",
                    f"wind.gusts[{k}].start",
                    f"wind.gusts[{k}] (start {start:g} s) has no effect: the run ends at "
                    f"{end:g} s; make duration longer or the gust earlier",
                )
            )
    return found


# ---------------------------------------------------------------- angles
def angle_finding(path: str, value: float) -> Finding | None:
    """The finding of a radian key ``path`` whose ``value`` lies beyond ±2π (most likely
    degrees), or None."""
    if not math.isfinite(value) or abs(value) <= _TWO_PI:
        return None
    key, deg = path.rsplit(".", 1)[-1], f"{path}_deg"
    return _warning(
        "angle_in_degrees",
        path,
        f"{path} = {value:g} rad is beyond ±2π ({math.degrees(value):g}°): {key} takes "
        f"radians; if {value:g} is meant in degrees, write {deg.rsplit('.', 1)[-1]} = "
        f"{value:g} instead",
    )


def _angle_findings(sc: Scenario) -> list[Finding]:
    found = []
    # The other radian keys are validated: uavs[k].flight_path_angle within ±90°,
    # guidance.flight_path_max in (0, π/2]; formation.axes_heading beyond ±2π is refused
    # when the file is read (it is turned into ground-frame offsets then).
    for k, u in enumerate(sc.uavs):
        f = angle_finding(f"uavs[{k}].course", float(u.course))
        if f is not None:
            found.append(f)
    return found
