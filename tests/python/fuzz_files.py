"""A fuzz of scenario files: random TOML files built from the shipped scenarios, each
parsed, briefly simulated and analysed in a subprocess (docs/scenarios.md, "Bad input,
fuzzed").

Case ``k`` of seed ``s`` is made by ``make_case(s, k)`` alone (its own ``random.Random``),
so any case can be rebuilt from its number. A case is one of the scenario files shipped in
``uavform/data`` with optional features switched on (a radio with per-link overrides,
events of every kind inside the first steps, a leader, synchronization, another plant, a
wind and turbulence, fewer UAVs, ...) and then one to three edits: a value replaced (out of
range, wrong sign, NaN, ±inf, huge, zero, a string, a boolean, a date, a table, an array of
the wrong length), a key removed, an unknown or misplaced key added, an event added or
edited (bad times, edges, UAV indices, offset shapes, transitions, keys of another kind), or
the file's text damaged. Every edit is written into the case's ``edits``.

The files are run by worker processes (``python fuzz_files.py --worker MANIFEST``), one
file after another; each file's outcome is a JSON line. A worker that dies (a segfault, an
abort) or that stays on one file longer than the timeout is reported with that file, and a
new worker goes on with the rest. Per file the worker runs ``STAGES`` on the scenario
``Scenario.from_toml`` returns; each stage must end in ``ConfigError`` naming its key path,
``TrimError`` naming the limit, or a valid result. UserWarnings are allowed; every other
warning is an error.

From the command line (the default: the test's 5,000 files):

    PYTHONPATH=python .venv/bin/python tests/python/fuzz_files.py --cases 20000 --seed 7
"""

from __future__ import annotations

import argparse
import copy
import datetime
import json
import math
import os
import queue
import random
import re
import subprocess
import sys
import threading
import time
import traceback
import warnings
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "python" / "uavform" / "data"
#: The scenario files shipped with the package (paper_uav.toml is an airframe).
SHIPPED = ("paper", "paper_crosswind", "paper_delay", "paper_turbulence", "paper_uav_lost")
#: Control steps a parsed scenario is simulated for.
RUN_STEPS = 8
#: Seconds a worker may spend on one file before it counts as hung.
TIMEOUT = 60.0
#: Seconds a worker may take to import uavform (and pandas) before its first file.
STARTUP = 600.0
_MARK = "@@fuzz "


def _read(name: str) -> dict[str, Any]:
    from uavform._toml import read_toml

    return read_toml(DATA / f"{name}.toml")


BASES = {name: _read(name) for name in SHIPPED}
AIRFRAME_TABLE = _read("paper_uav")


# ============================================================================ the cases
@dataclass
class Case:
    index: int
    base: str
    edits: list[str]
    text: str

    def summary(self) -> str:
        return f"case {self.index}: {self.base} + " + "; ".join(self.edits)


_ENUMS = ["linear", "nonlinear", "point_mass", "off", "estimator", "acceleration", "ground",
          "velocity", "kinematic", "integrated", "place", "lqr", "paper_uav", "bernoulli",
          "gilbert_elliott", "hold", "drop", "transmitted", "all", "link_down", "link_up",
          "uav_lost", "set_offsets", "set_gamma", "dryden", "none", "light", "moderate",
          "explicit", "frozen", "common", "independent", "white", "gauss_markov"]  # fmt: skip
_ODD_STRINGS = ["", "nope", "Linear", " linear", "linear ", "1.0", "nan", "inf", "true", "ü",
                "x" * 300, "paper_uav.toml", "../paper_uav", "/dev/null"]  # fmt: skip
_NUMBERS = [math.nan, math.inf, -math.inf, 0.0, -0.0, 0, -1, -1.0, 1, 1e308, -1e308, 1e30,
            -1e30, 5e-324, -5e-324, 1e-300, 1e-12, 0.5, 2.0, 1e6, 2**31 - 1, 2**31, -(2**31),
            -(2**31) - 1, 2**53 + 1, 2**63 - 1, -(2**63), 2**64, 10**30, 12000.0, -2000.0,
            11000.0, 1000, 1001, 3.14159, 1.5707963267948966, -1.5707963267948966]  # fmt: skip
_OTHER_TYPES: list[Any] = [True, False, {}, {"x": 1.0}, {"": {}}, [], [[]], [{}],
                           datetime.date(2024, 2, 29), datetime.time(12, 30),
                           datetime.datetime(2024, 1, 1, 0, 0),
                           datetime.datetime(2024, 1, 1, tzinfo=datetime.timezone.utc)]  # fmt: skip


def _number(rng: random.Random, current: Any = None) -> Any:
    """A number: a special value, the current one scaled or negated, or a random one."""
    r = rng.random()
    if r < 0.6 or not isinstance(current, (int, float)) or isinstance(current, bool):
        return rng.choice(_NUMBERS) if r < 0.8 else rng.uniform(-1e3, 1e3)
    factor = rng.choice([-1.0, 0.0, 1e-9, 0.5, 2.0, 10.0, 1e3, 1e9, 1e300])
    try:
        return current * factor
    except OverflowError:
        return math.inf


def _scalar(rng: random.Random) -> Any:
    r = rng.random()
    if r < 0.45:
        return _number(rng)
    if r < 0.65:
        return rng.choice(_ENUMS + _ODD_STRINGS)
    return copy.deepcopy(rng.choice(_OTHER_TYPES))


def _reshaped(rng: random.Random, current: list[Any]) -> Any:
    """An array of the wrong length or shape, or with a bad element."""
    out = copy.deepcopy(current)
    how = rng.randrange(8)
    if how == 0 and out:
        out.pop(rng.randrange(len(out)))
    elif how == 1:
        out.append(copy.deepcopy(out[-1]) if out else _scalar(rng))
    elif how == 2 and out:
        out[rng.randrange(len(out))] = _scalar(rng)
    elif how == 3:
        out = [out]  # one level deeper
    elif how == 4:
        out = out * rng.choice([2, 3, 60])
    elif how == 5 and out and isinstance(out[0], list):
        out = [x for row in out for x in row]  # one level flatter
    elif how == 6:
        out = [math.nan] * max(1, len(out))
    else:
        out = out[: rng.randrange(len(out) + 1)]
    return out


def bad_value(rng: random.Random, current: Any) -> Any:
    """A value to put where ``current`` is: of its own type but out of range, or of
    another type."""
    r = rng.random()
    if isinstance(current, bool):
        return rng.choice([not current, 0, 1, "true", "yes", _number(rng), [True], {}])
    if isinstance(current, (int, float)):
        if r < 0.7:
            return _number(rng, current)
        return _scalar(rng)
    if isinstance(current, str):
        if r < 0.6:
            return rng.choice(_ENUMS + _ODD_STRINGS)
        return _scalar(rng)
    if isinstance(current, list):
        if r < 0.7:
            return _reshaped(rng, current)
        return _scalar(rng)
    if isinstance(current, dict):
        return _scalar(rng) if r < 0.6 else rng.choice([[current], [], {"bogus": current}])
    return _scalar(rng)


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            out += _paths(v, (*prefix, k))
    return out


def _tables(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if isinstance(node, dict) else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += _tables(v, (*prefix, k))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            out += _tables(v, (*prefix, k))
    return out


def _get(d: Any, path: Sequence[Any]) -> Any:
    for key in path:
        d = d[key]
    return d


def _dotted(path: Sequence[Any]) -> str:
    return "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in path).lstrip(".")


# ---------------------------------------------------------------------------- features
def _n(d: dict[str, Any]) -> int:
    return len(d["uavs"])


def _edges_of(d: dict[str, Any]) -> list[list[int]]:
    """The topology's [j, i] pairs that are still pairs of integers (after other edits)."""
    out = []
    for e in d["topology"]["edges"]:
        if isinstance(e, list) and len(e) >= 2 and all(type(x) is int for x in e[:2]):
            out.append([e[0], e[1]])
    return out


def _window(d: dict[str, Any]) -> float:
    """The time the brief simulation covers."""
    return RUN_STEPS * float(d.get("dt", 0.02))


def _good_event(rng: random.Random, d: dict[str, Any], kind: str, t: float) -> dict[str, Any]:
    e: dict[str, Any] = {"time": t, "kind": kind}
    edges = _edges_of(d)
    if kind in ("link_down", "link_up"):
        e["edges"] = rng.sample(edges, rng.randint(1, min(3, len(edges)))) if edges else [[0, 1]]
    elif kind == "uav_lost":
        e["uav"] = rng.randrange(_n(d))
    elif kind == "set_offsets":
        scale = rng.choice([1.0, 2.0, 0.5, -1.0])
        e["offsets"] = [[x * scale for x in row] for row in d["formation"]["offsets"]]
        if rng.random() < 0.7:
            e["transition"] = rng.choice([0.0, 0.02, 0.05, 1.0, 100.0])
    else:
        e["gamma"] = rng.choice([5.0, 3.0, 6.0, -6.0, 0.0, 20.0])
    return e


KINDS = ("link_down", "link_up", "uav_lost", "set_offsets", "set_gamma")


def _add_events(rng: random.Random, d: dict[str, Any]) -> str:
    w = _window(d)
    times = sorted(rng.choice([0.0, w * rng.random(), w / 2, w]) for _ in range(rng.randint(1, 5)))
    events = d.setdefault("events", [])
    lost: set[int] = {e.get("uav") for e in events if e.get("kind") == "uav_lost"}
    for t in times:
        kind = rng.choice(KINDS)
        e = _good_event(rng, d, kind, t)
        if kind == "uav_lost":
            if e["uav"] in lost:
                continue
            lost.add(e["uav"])
        events.append(e)
    events.sort(key=lambda e: e["time"])
    return "+events " + ",".join(e["kind"] for e in events)


def _retime_events(rng: random.Random, d: dict[str, Any]) -> str:
    w = _window(d)
    for e in d.get("events", []):
        e["time"] = rng.choice([0.0, w / 3, w / 2])
    d.get("events", []).sort(key=lambda e: e["time"])
    return "+events moved into the first steps"


def _add_comm(rng: random.Random, d: dict[str, Any]) -> str:
    dt = float(d.get("dt", 0.02))
    comm: dict[str, Any] = d.setdefault("comm", {})
    options = {
        "period": rng.choice([0.0, dt, 2 * dt, 5 * dt]),
        "delay": rng.choice([0.0, dt, 0.05, 0.3]),
        "jitter": rng.choice([0.0, 0.01, 0.1]),
        "loss": rng.choice([0.0, 0.1, 0.5, 1.0]),
        "loss_model": rng.choice(["bernoulli", "gilbert_elliott"]),
        "p_good_to_bad": rng.choice([0.0, 0.05, 1.0]),
        "p_bad_to_good": rng.choice([0.5, 1.0]),
        "loss_bad": rng.choice([0.0, 0.9, 1.0]),
        "range": rng.choice([math.inf, 2000.0, 5.0]),
        "on_loss": rng.choice(["hold", "drop"]),
        "max_age": rng.choice([math.inf, 2.0, dt]),
        "extrapolate": rng.choice([True, False]),
        "placement": rng.choice(["transmitted", "all"]),
    }
    for k in rng.sample(sorted(options), rng.randint(1, len(options))):
        comm[k] = options[k]
    edges = _edges_of(d)
    if edges and rng.random() < 0.6:
        links = []
        for e in rng.sample(edges, rng.randint(1, min(3, len(edges)))):
            link: dict[str, Any] = {"edge": e}
            if rng.random() < 0.6:
                link["delay"] = rng.choice([0.0, 0.1, 0.5])
            if rng.random() < 0.6:
                link["loss"] = rng.choice([0.0, 0.2, 1.0])
            links.append(link)
        comm["links"] = links
    return "+comm " + ",".join(sorted(comm))


def _shrink_uavs(rng: random.Random, d: dict[str, Any]) -> str:
    """Keep m of the UAVs, with their offsets and the edges between them (renumbered)."""
    n = _n(d)
    m = rng.randint(1, n - 1)
    keep = sorted(rng.sample(range(n), m))
    index = {u: q for q, u in enumerate(keep)}
    d["uavs"] = [d["uavs"][u] for u in keep]
    d["formation"]["offsets"] = [d["formation"]["offsets"][u] for u in keep]
    topo = d["topology"]
    topo["n"] = m
    topo["edges"] = [[index[e[0]], index[e[1]], *e[2:]] for e in topo["edges"]
                     if e[0] in index and e[1] in index]  # fmt: skip
    for key in ("bias",):
        if key in d.get("noise", {}):
            d["noise"][key] = [d["noise"][key][u] for u in keep]
    d.pop("events", None)  # their UAV indices and edges no longer apply
    d.get("comm", {}).pop("links", None)
    return f"+uavs {keep} kept"


def _add_leader(rng: random.Random, d: dict[str, Any]) -> str:
    n = _n(d)
    d.setdefault("guidance", {})["leader"] = {
        "position": [20.0, 0.0, 500.0],
        "velocity": [21.7, 31.2, 0.0],
        "weights": [rng.choice([0.0, 0.1, 1.0]) for _ in range(n)],
    }
    return "+leader"


def _add_sync(rng: random.Random, d: dict[str, Any]) -> str:
    sync = d.setdefault("sync", {})
    sync["mode"] = rng.choice(["estimator", "acceleration"])
    if rng.random() < 0.5:
        sync["K3"], sync["K4"] = rng.choice([(0.2, 0.01), (0.01, 0.001), (0.0, 0.0)])
    return f"+sync {sync['mode']}"


def _add_plant(rng: random.Random, d: dict[str, Any]) -> str:
    d["plant"] = rng.choice(["nonlinear", "point_mass"])
    if rng.random() < 0.3:
        d["substeps"] = rng.choice([1, 2, 5])
    return f"+plant {d['plant']}"


def _add_air(rng: random.Random, d: dict[str, Any]) -> str:
    if rng.random() < 0.6:
        d["wind"] = {"steady": [rng.uniform(-10, 10), rng.uniform(-10, 10), 0.0]}
        if rng.random() < 0.6:
            d["wind"]["gusts"] = [{"start": 0.0, "length": rng.choice([1.0, 30.0]),
                                   "amplitude": [0.0, 5.0, -1.0]}]  # fmt: skip
    if rng.random() < 0.6:
        if rng.random() < 0.5:
            d["turbulence"] = {"model": "dryden", "intensity": rng.choice(["light", "moderate"])}
        else:
            d["turbulence"] = {"model": "dryden", "sigma": [1.0, 1.0, 0.7],
                               "length": [200.0, 200.0, 50.0]}  # fmt: skip
        d["turbulence"]["correlation"] = rng.choice(["independent", "common", "frozen"])
    return "+air " + ",".join(k for k in ("wind", "turbulence") if k in d)


def _add_noise(rng: random.Random, d: dict[str, Any]) -> str:
    noise = d.setdefault("noise", {})
    noise["model"] = rng.choice(["white", "gauss_markov"])
    noise["correlation_time"] = rng.choice([1.0, 60.0])
    noise["common_fraction"] = rng.choice([0.0, 0.5, 1.0])
    noise["velocity_std"] = rng.choice([0.0, 0.1])
    if rng.random() < 0.5:
        noise["bias"] = [[0.5, -0.5, 0.0] for _ in range(_n(d))]
    return "+noise"


def _add_guidance(rng: random.Random, d: dict[str, Any]) -> str:
    g = d.setdefault("guidance", {})
    g["conversion"] = rng.choice(["kinematic", "integrated"])
    if rng.random() < 0.5:
        g["flight_path_max_deg"] = rng.choice([5.0, 90.0])
    if rng.random() < 0.5:
        g["reference_anti_windup"] = rng.choice([True, False])
    return "+guidance"


def _add_servo(rng: random.Random, d: dict[str, Any]) -> str:
    s = d.setdefault("servo", {})
    if rng.random() < 0.5:
        s["method"] = "lqr"
        eye8 = [[1.0 if i == j else 0.0 for j in range(8)] for i in range(8)]
        s["Q_lon"], s["R_lat"] = eye8, [[1.0, 0.0], [0.0, 1.0]]
    else:
        pairs = [[-1.0, 0.5], [-1.0, -0.5], [-1.5, 0.8], [-1.5, -0.8]]
        s["poles_lon"] = [*pairs, -2.0, -2.5, -3.0, -3.5]  # conjugate pairs and reals
    s["saturation"] = rng.choice([True, False])
    return f"+servo {s.get('method', 'place')}"


def _add_frame(rng: random.Random, d: dict[str, Any]) -> str:
    f = d["formation"]
    f.pop("axes_heading_deg", None)
    f["frame"] = "velocity"
    return "+frame velocity"


def _add_airframe(rng: random.Random, d: dict[str, Any]) -> str:
    d["airframe"] = copy.deepcopy(AIRFRAME_TABLE)
    return "+airframe table"


FEATURES: list[Callable[[random.Random, dict[str, Any]], str]] = [
    _add_events, _add_comm, _shrink_uavs, _add_leader, _add_sync, _add_plant, _add_air,
    _add_noise, _add_guidance, _add_servo, _add_frame, _add_airframe,
]  # fmt: skip


# ---------------------------------------------------------------------------- edits
_KEYS = ["bogus", "K3", "gamma", "leader", "bias", "weight", "course", "course_deg",
         "axes_heading", "axes_heading_deg", "airframe", "", " ", "n", "delay", "edges", "uav",
         "offsets", "transition", "links", "gusts", "intensity", "sigma", "length",
         "common_fraction", "flight_path_max", "flight_path_max_deg", "time", "kind", "edge",
         "loss", "period", "plant", "mode", "uavs", "events", "comm", "duration", "position",
         "airspeed", "frame", "steady", "model", "method", "K_lon", "K_lat", "poles_lat",
         "ü", "a.b", "flight_path_angle_deg"]  # fmt: skip


def _replace(rng: random.Random, d: dict[str, Any]) -> str:
    path = rng.choice(_paths(d))
    parent, key = _get(d, path[:-1]), path[-1]
    parent[key] = bad_value(rng, parent[key])
    return f"{_dotted(path)} = {_short(parent[key])}"


def _remove(rng: random.Random, d: dict[str, Any]) -> str:
    path = rng.choice(_paths(d))
    parent = _get(d, path[:-1])
    parent.pop(path[-1])
    return f"removed {_dotted(path)}"


def _add_key(rng: random.Random, d: dict[str, Any]) -> str:
    path = rng.choice(_tables(d))
    table = _get(d, path)
    key = rng.choice(_KEYS)
    table[key] = _scalar(rng) if rng.random() < 0.7 else copy.deepcopy(rng.choice(
        [d["uavs"][0], d["formation"]["offsets"], [1.0, 2.0, 3.0], {"uav": 0}]))  # fmt: skip
    return f"added {_dotted((*path, key))} = {_short(table[key])}"


def _bad_edge(rng: random.Random, d: dict[str, Any]) -> Any:
    n = _n(d)
    edges = _edges_of(d)
    j = rng.randrange(n)
    choices: list[Any] = [
        [j, j], [j, n], [n, j], [-1, j], [j, -1], [0, 2**31], [2**63 - 1, 0], [0, 1, 2], [0],
        [], [1.5, 0], [0, 1.0], ["0", 1], [True, 0], [[0, 1]], {"j": 0, "i": 1}, "0,1",
        [j, (j + 1) % n],  # maybe not an edge of the topology
    ]  # fmt: skip
    if edges:
        e = rng.choice(edges)
        choices += [[e[1], e[0]], list(e)]
    return copy.deepcopy(rng.choice(choices))


def _bad_time(rng: random.Random, d: dict[str, Any], previous: float) -> Any:
    w = _window(d)
    return rng.choice([
        -1.0, -0.0, -1e-300, math.nan, math.inf, -math.inf, 1e308, 2**63, 10**30, previous - 1.0,
        previous - 1e-9, w * 0.37, w * 1000.0, float(d.get("duration", 200.0)),
        float(d.get("duration", 200.0)) + 1.0, 5e-324, "0.1", True, [0.1], {},
        datetime.time(0, 0, 1),
    ])  # fmt: skip


def _bad_offsets(rng: random.Random, d: dict[str, Any]) -> Any:
    n = _n(d)
    row = [1.0, 2.0, 3.0]
    return copy.deepcopy(rng.choice([
        [row] * (n - 1), [row] * (n + 1), [row] * 300, [[1.0, 2.0]] * n, [[1.0, 2.0, 3.0, 4.0]] * n,
        [[math.nan, 0.0, 0.0]] + [row] * (n - 1), [[math.inf, 0.0, 0.0]] * n, [[1e308] * 3] * n,
        [[1e300, -1e300, 1e300]] * n, [], [[]], row, [[row]] * n, "rows", 3.0, [[True] * 3] * n,
        [["1", "2", "3"]] * n, [{}] * n,
    ]))  # fmt: skip


def _bad_event_field(rng: random.Random, d: dict[str, Any], e: dict[str, Any], key: str) -> Any:
    n = _n(d)
    if key == "time":
        return _bad_time(rng, d, float(e["time"]) if isinstance(e.get("time"), float) else 0.0)
    if key == "edges":
        how = rng.randrange(4)
        if how == 0:
            return copy.deepcopy(rng.choice([[], "edges", 0, {}, [0, 1], [[[0, 1]]]]))
        out = [_bad_edge(rng, d) for _ in range(rng.randint(1, 3))]
        if how == 1 and isinstance(e.get("edges"), list):
            out = list(e["edges"]) + out
        if how == 2 and out:
            out = out + out  # duplicates
        return out
    if key == "uav":
        return copy.deepcopy(
            rng.choice(
                [
                    -1,
                    n,
                    n + 1,
                    99,
                    2**31,
                    2**31 - 1,
                    -(2**31) - 1,
                    2**63,
                    10**30,
                    1.0,
                    0.5,
                    math.nan,
                    True,
                    "1",
                    [0],
                    {},
                ]
            )
        )
    if key == "offsets":
        return _bad_offsets(rng, d)
    if key == "transition":
        return rng.choice(
            [
                -1.0,
                -1e-300,
                math.nan,
                math.inf,
                -math.inf,
                1e308,
                5e-324,
                2**63,
                "1",
                True,
                [1.0],
                0,
            ]
        )
    if key == "gamma":
        return rng.choice(
            [math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -6.0, 1e6, "6", True, [6.0], 2**64]
        )
    if key == "kind":
        return rng.choice([*KINDS, "link_sideways", "", "LINK_DOWN", 3, True, ["uav_lost"]])
    return _scalar(rng)


_EVENT_KEYS = ("time", "kind", "edges", "uav", "offsets", "transition", "gamma")


def _event_edit(rng: random.Random, d: dict[str, Any]) -> str:
    """An event added with bad fields, or an existing one edited."""
    events = d.setdefault("events", [])
    how = rng.randrange(8)
    if how <= 2 or not events:
        kind = rng.choice(KINDS)
        w = _window(d)
        e = _good_event(rng, d, kind, rng.choice([0.0, w / 2]))
        key = rng.choice([k for k in _EVENT_KEYS if k in e] + ["time"])
        e[key] = _bad_event_field(rng, d, e, key)
        events.insert(rng.randint(0, len(events)), e)
        return f"event {kind} with {key} = {_short(e[key])}"
    k = rng.randrange(len(events))
    e = events[k]
    if how == 3:  # a field of another kind, or one removed
        key = rng.choice(_EVENT_KEYS)
        if key in e and rng.random() < 0.5:
            e.pop(key)
            return f"removed events[{k}].{key}"
        other = _good_event(rng, d, rng.choice(KINDS), 0.0)
        value = other.get(key, _bad_event_field(rng, d, e, key))
        e[key] = value
        return f"events[{k}].{key} = {_short(value)}"
    if how == 4:  # the kind changed, the fields kept
        e["kind"] = rng.choice([x for x in KINDS if x != e.get("kind")])
        return f"events[{k}].kind = {e['kind']}"
    if how == 5:  # the order
        if len(events) > 1:
            events.reverse()
            return "events reversed"
        events.append(copy.deepcopy(e))
        return f"events[{k}] twice"
    key = rng.choice([x for x in _EVENT_KEYS if x in e] or ["time"])
    e[key] = _bad_event_field(rng, d, e, key)
    return f"events[{k}].{key} = {_short(e[key])}"


def _link_edit(rng: random.Random, d: dict[str, Any]) -> str:
    links = d.setdefault("comm", {}).setdefault("links", [])
    link: dict[str, Any] = {"edge": _bad_edge(rng, d)}
    if rng.random() < 0.5:
        link["delay"] = rng.choice([-1.0, math.nan, math.inf, 1e308, 0.0, 0.1])
    if rng.random() < 0.5:
        link["loss"] = rng.choice([-0.1, 1.5, math.nan, 1.0, 0.0])
    if links and rng.random() < 0.3:
        link = copy.deepcopy(links[0])  # the same edge twice
    links.append(link)
    return f"comm.links += {_short(link)}"


EDITS: list[tuple[float, Callable[[random.Random, dict[str, Any]], str]]] = [
    (0.38, _replace), (0.1, _remove), (0.1, _add_key), (0.32, _event_edit), (0.1, _link_edit),
]  # fmt: skip


def _short(value: Any, width: int = 60) -> str:
    s = repr(value)
    return s if len(s) <= width else s[: width - 3] + "..."


def _damage(rng: random.Random, text: str) -> tuple[str, str]:
    """The file's text damaged: TOML that does not parse, or parses to something else."""
    lines = text.splitlines(keepends=True)
    how = rng.randrange(8)
    if how == 0:
        cut = rng.randrange(len(text))
        return text[:cut], f"text cut at {cut}"
    k = rng.randrange(len(lines))
    if how == 1:
        return "".join(lines[: k + 1] + lines[k:]), f"line {k + 1} twice"
    if how == 2:
        return "".join(lines[:k] + lines[k + 1 :]), f"line {k + 1} removed"
    if how == 3:
        return text + "\n[[uavs]]\n", "an empty [[uavs]] appended"
    if how == 4:
        return text.replace(" = ", " := ", 1), "'=' replaced"
    if how == 6:
        depth = rng.choice([50, 3000])
        nest = rng.choice([("[" * depth, "]" * depth), ("{a = " * depth + "1", "}" * depth)])
        return f"deep = {nest[0]}{nest[1]}\n" + text, f"a {depth}-deep nesting"
    if how == 5:  # written as the byte 0xff (surrogateescape): not UTF-8
        cut = rng.randrange(len(text))
        return text[:cut] + "\udcff" + text[cut:], f"byte 0xff at {cut}"
    return text + "\n[formation]\n", "[formation] defined twice"


# ---------------------------------------------------------------------------- TOML
_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _key(k: str) -> str:
    return k if _BARE.fullmatch(k) else json.dumps(k)


def _value(v: Any) -> str:
    """A TOML value on one line (arrays and inline tables), so that files stay small."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return (
            "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
        )
    if isinstance(v, str):
        return json.dumps(v)  # a TOML basic string (\uXXXX escapes)
    if isinstance(v, (datetime.date, datetime.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"no TOML for {v!r}")


def dumps(d: dict[str, Any]) -> str:
    """The scenario as TOML: top-level values, then a ``[table]`` per table and an
    ``[[array]]`` entry per table of a non-empty array of tables; below those, inline."""
    head, body = [], []
    for k, v in d.items():
        if isinstance(v, dict):
            body.append(f"\n[{_key(k)}]\n" + "".join(f"{_key(a)} = {_value(b)}\n"
                                                  for a, b in v.items()))  # fmt: skip
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for x in v:
                body.append(f"\n[[{_key(k)}]]\n" + "".join(f"{_key(a)} = {_value(b)}\n"
                                                        for a, b in x.items()))  # fmt: skip
        else:
            head.append(f"{_key(k)} = {_value(v)}\n")
    return "".join(head + body)


def make_case(seed: int, index: int) -> Case:
    """Case ``index`` of ``seed`` (deterministic: its own generator)."""
    rng = random.Random(f"uavform-fuzz-{seed}-{index}")
    base = rng.choice(SHIPPED)
    d = copy.deepcopy(BASES[base])
    edits: list[str] = []
    if "events" in d:
        edits.append(_retime_events(rng, d))
    for feature in FEATURES:
        if rng.random() < (0.4 if feature is _add_events else 0.15):
            edits.append(feature(rng, d))
    weights = [w for w, _ in EDITS]
    for _ in range(rng.choice([0, 0, 1, 1, 1, 2, 3])):
        (edit,) = rng.choices([f for _, f in EDITS], weights)
        try:
            edits.append(edit(rng, d))
        except (KeyError, IndexError, TypeError, ValueError, AttributeError, OverflowError):
            edits.append(f"({edit.__name__} skipped: an earlier edit changed the layout)")
    text = dumps(d)
    if rng.random() < 0.04:
        text, what = _damage(rng, text)
        edits.append(what)
    return Case(index, base, edits, text)


# ============================================================================ the worker
def _check_config_error(exc: Any) -> None:
    """A ConfigError must start with the key path it names."""
    path = exc.path
    msg = str(exc)
    if path is None:
        path = msg.split(": ", 1)[0]
    assert path and msg.startswith(path) and len(msg) > len(path), f"no key path: {msg!r}"


def _check_trim_error(exc: Any) -> None:
    msg = str(exc)
    ok = msg.startswith("trim") and ("limit" in msg or "no force/moment balance" in msg)
    assert ok, f"TrimError without the limit: {msg!r}"


def _finite(name: str, a: Any, allowed: Any = None) -> None:
    import numpy as np

    a = np.asarray(a, dtype=float)
    bad = ~np.isfinite(a)
    if allowed is not None:
        bad &= ~allowed
    assert not bad.any(), f"{name}: {int(bad.sum())} non-finite values {a[bad][:3]}"


def simulate_briefly(sc: Any) -> str:
    """The first RUN_STEPS control steps of ``sc``; the series must be finite except where
    docs/metrics.md and docs/network.md say NaN (a lost UAV, no neighbour data)."""
    import numpy as np
    import uavform

    short = sc.copy()
    steps = round(sc.duration / sc.dt)
    short.duration = sc.dt * min(steps, RUN_STEPS)
    r = uavform.simulate(short, 0)
    assert r.status in ("ok", "diverged"), r.status
    assert len(r.time) >= 1, "no record"
    lost = ~np.asarray(r.active, dtype=bool)
    for name in ("time", "position", "airspeed", "flight_path_angle", "course", "pitch",
                 "heading", "bank", "wind", "ground_speed"):  # fmt: skip
        _finite(name, getattr(r, name))
    _finite("slot_error", r.slot_error, lost)
    _finite("cross_coupled_error", r.cross_coupled_error, lost[..., None])
    _finite("message_age", r.message_age, np.ones_like(lost))  # NaN: no data used
    if np.any(~lost, axis=1).all():
        _finite("formation_error", r.formation_error)
    for v in (r.settling_time, r.steady_state_error, r.diverged_at):
        assert v is None or math.isfinite(v), (r.settling_time, r.steady_state_error)
    return r.status


def stability(sc: Any, index: int = 0) -> str:
    """``analyze_stability`` by one of its methods; a stability claim needs finite numbers."""
    import numpy as np
    import uavform

    method = "direct" if index % 16 == 0 else "decomposed"  # the dense one is slower
    try:
        rep = uavform.analyze_stability(sc, method, sampled=index % 3 == 0)
    except ValueError as exc:
        # What the analysis does not cover (docs/stability.md: the nonlinear plant, a
        # leader, a radio, events, ...) is a ValueError naming the field.
        msg = str(exc)
        if isinstance(exc, uavform.ConfigError) or not (
            msg.startswith("stability: ") and " is not supported" in msg
        ):
            raise
        return "not supported"
    assert not math.isnan(rep.max_real_part), rep.max_real_part
    assert np.all(np.isfinite(rep.eigenvalues)), rep.eigenvalues
    assert not rep.stable or rep.max_real_part < 0, (rep.stable, rep.max_real_part)
    return "stable" if rep.stable else "unstable"


def findings(sc: Any, k: int) -> str:
    """``uavform.check``: its findings are well formed; the codes it found."""
    import uavform
    from uavform.findings import CODES, SEVERITIES

    found = uavform.check(sc)
    for f in found:
        assert f.code in CODES and f.severity in SEVERITIES and f.message, f
    return "+".join(sorted({f.code for f in found})) or "none"


#: What is done with each parsed scenario, in order: (name, function of the scenario and
#: the case's number).
STAGES: list[tuple[str, Callable[[Any, int], str]]] = [
    ("check", findings),
    ("simulate", lambda sc, k: simulate_briefly(sc)),
    ("stability", stability),
]


def _run_stage(fn: Callable[[], Any]) -> tuple[str, str]:
    """(outcome, detail): "config", "trim", "ok:<what>" or "FAIL" with the traceback."""
    import uavform

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            warnings.simplefilter("ignore", UserWarning)
            out = fn()
    except uavform.ConfigError as exc:
        try:
            _check_config_error(exc)
        except AssertionError as bad:
            return "FAIL", f"{bad}\n{traceback.format_exc()}"
        return "config", str(exc)[:200]
    except uavform.TrimError as exc:
        try:
            _check_trim_error(exc)
        except AssertionError as bad:
            return "FAIL", f"{bad}\n{traceback.format_exc()}"
        return "trim", str(exc)[:200]
    except BaseException:  # noqa: BLE001 - every other exception is what the fuzz looks for
        return "FAIL", traceback.format_exc()
    return f"ok:{out}" if isinstance(out, str) else "ok", ""


def run_file(path: str, index: int) -> dict[str, Any]:
    """Parse, then each of STAGES; the outcome of each."""
    import uavform

    box: dict[str, Any] = {}

    def parse() -> str:
        box["sc"] = uavform.Scenario.from_toml(path)
        sc = box["sc"]
        kinds = sorted({e.kind for e in sc.events})
        return f"{sc.plant},n={sc.n},events={'+'.join(kinds) or '-'}"

    result: dict[str, Any] = {"index": index, "stages": {}}
    outcome, detail = _run_stage(parse)
    result["stages"]["parse"] = [outcome, detail]
    if "sc" in box and outcome.startswith("ok"):
        for name, fn in STAGES:
            outcome, detail = _run_stage(lambda fn=fn: fn(box["sc"], index))
            result["stages"][name] = [outcome, detail]
    return result


def worker(manifest: str) -> None:
    """Run the files listed in ``manifest`` (one ``index path`` a line), printing a start
    line before each and its outcome after it, both flushed."""
    import uavform  # noqa: F401

    selftest = os.environ.get("UAVFORM_FUZZ_SELFTEST") == "1"
    if not selftest:
        import pandas  # noqa: F401 - imported by link_stats_table: before the first file's timer
    print(f"{_MARK}ready", flush=True)
    for line in Path(manifest).read_text().splitlines():
        index, path = line.split(" ", 1)
        print(f"{_MARK}start {index}", flush=True)
        if selftest:
            _selftest(path)
        print(_MARK + json.dumps(run_file(path, int(index))), flush=True)


def _selftest(path: str) -> None:
    """For the harness's own test: a file starting ``# selftest: abort`` (or ``segfault``,
    ``hang``, ``exit``) makes the worker do that, as a defect in the library would."""
    first = Path(path).read_text(errors="replace").partition("\n")[0]
    what = first.removeprefix("# selftest: ") if first.startswith("# selftest: ") else None
    if what == "abort":
        os.abort()
    elif what == "segfault":
        import ctypes

        ctypes.string_at(0)
    elif what == "hang":
        time.sleep(3600)
    elif what == "exit":
        os._exit(3)


# ============================================================================ the parent
@dataclass
class Outcome:
    case: Case
    stages: dict[str, list[str]] = field(default_factory=dict)
    crash: str | None = None  # a worker died or hung on this file

    @property
    def failed(self) -> bool:
        return self.crash is not None or any(o == "FAIL" for o, _ in self.stages.values())

    def report(self, path: Path) -> str:
        why = self.crash or "\n".join(
            f"[{name}] {detail}" for name, (o, detail) in self.stages.items() if o == "FAIL"
        )
        text = self.case.text.encode("utf-8", "backslashreplace").decode()
        return (f"--- {self.case.summary()}\n--- file {path}:\n{text}\n"
                f"--- what went wrong:\n{why}")  # fmt: skip


def _python() -> tuple[list[str], dict[str, str]]:
    """This interpreter with the same import path (installed or not)."""
    cmd = [sys.executable] + (["-S"] if sys.flags.no_site else [])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    return cmd, env


def _run_chunk(items: list[tuple[int, Path]], workdir: Path, tag: str, timeout: float,
               out: dict[int, dict[str, Any]], crashes: dict[int, str]) -> None:  # fmt: skip
    """Run ``items`` through workers, one at a time, restarting after a death or a hang."""
    cmd, env = _python()
    todo = list(items)
    restart = 0
    while todo:
        manifest = workdir / f"manifest-{tag}-{restart}.txt"
        manifest.write_text("".join(f"{k} {p}\n" for k, p in todo))
        stderr_path = workdir / f"stderr-{tag}-{restart}.txt"
        with stderr_path.open("w") as err:
            proc = subprocess.Popen(
                [*cmd, str(Path(__file__).resolve()), "--worker", str(manifest)],
                stdout=subprocess.PIPE, stderr=err, env=env, text=True,
            )  # fmt: skip
            lines: queue.Queue[str | None] = queue.Queue()

            def pump(p: subprocess.Popen[str] = proc, q: queue.Queue[str | None] = lines) -> None:
                assert p.stdout is not None
                for line in p.stdout:
                    q.put(line)
                q.put(None)

            threading.Thread(target=pump, daemon=True).start()
            current: int | None = None
            ready = False
            done = set()
            while True:
                try:
                    # The imports may take long on a busy machine; each file has `timeout`.
                    line = lines.get(timeout=timeout if ready else max(timeout, STARTUP))
                except queue.Empty:
                    proc.kill()
                    proc.wait()
                    crashes[current if current is not None else todo[0][0]] = (
                        f"the worker spent more than {timeout:g} s on this file (killed)"
                        if ready
                        else "the worker did not start (killed)"
                    )
                    break
                if line is None:
                    rc = proc.wait()
                    if current is not None:
                        tail = stderr_path.read_text()[-3000:]
                        crashes[current] = f"the worker died (exit status {rc}):\n{tail}"
                    elif rc != 0 or len(done) < len(todo):
                        tail = stderr_path.read_text()[-3000:]
                        crashes[todo[0][0]] = f"the worker failed to start ({rc}):\n{tail}"
                    break
                if not line.startswith(_MARK):
                    continue
                body = line[len(_MARK) :]
                if body.startswith("ready"):
                    ready = True
                elif body.startswith("start "):
                    current = int(body.split()[1])
                else:
                    res = json.loads(body)
                    with (workdir / f"results-{tag}.jsonl").open("a") as log:
                        log.write(body)
                    out[res["index"]] = res
                    done.add(res["index"])
                    current = None
        # Go on after the file that killed or hung the worker.
        seen = set(out) | set(crashes)
        todo = [(k, p) for k, p in todo if k not in seen]
        restart += 1


def run_cases(cases: Sequence[Case], workdir: Path, jobs: int = 2,
              timeout: float = TIMEOUT) -> list[Outcome]:  # fmt: skip
    """Write the cases as files in ``workdir`` and run them on ``jobs`` workers."""
    workdir.mkdir(parents=True, exist_ok=True)
    items = []
    for c in cases:
        p = workdir / f"case-{c.index:05d}.toml"
        p.write_bytes(c.text.encode("utf-8", "surrogateescape"))
        items.append((c.index, p))
    out: dict[int, dict[str, Any]] = {}
    crashes: dict[int, str] = {}
    threads = [
        threading.Thread(target=_run_chunk,
                         args=(items[j::jobs], workdir, str(j), timeout, out, crashes))
        for j in range(jobs)
    ]  # fmt: skip
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return [Outcome(c, out.get(c.index, {}).get("stages", {}), crashes.get(c.index)) for c in cases]


def tally(outcomes: Iterable[Outcome]) -> Counter[str]:
    """Counts of ``stage:outcome`` (the detail after "ok:" kept for the parse stage's
    scenario kinds only as far as the plant and the event kinds)."""
    c: Counter[str] = Counter()
    for o in outcomes:
        if o.crash:
            c["crash"] += 1
        for name, (outcome, _) in o.stages.items():
            c[f"{name}:{outcome.split(':', 1)[0]}"] += 1
            if name == "parse" and outcome.startswith("ok:"):
                plant, _, events = outcome[3:].split(",")
                c[f"parsed:{plant}"] += 1
                for kind in events.removeprefix("events=").split("+"):
                    if kind != "-":
                        c[f"parsed:event:{kind}"] += 1
            if name in ("simulate", "stability") and outcome.startswith("ok:"):
                c[f"{name}:ok:{outcome[3:]}"] += 1
    return c


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    ap.add_argument("--cases", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--first", type=int, default=0, help="number of the first case")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--dir", default=None, help="where the files are written (kept)")
    ap.add_argument("--print", type=int, default=None, help="print case N's file and stop")
    a = ap.parse_args(argv)
    if a.worker:
        worker(a.worker)
        return 0
    if a.print is not None:
        c = make_case(a.seed, a.print)
        print(f"# {c.summary()}\n{c.text}")
        return 0
    import tempfile

    workdir = Path(a.dir or tempfile.mkdtemp(prefix="uavform-fuzz-"))
    cases = [make_case(a.seed, k) for k in range(a.first, a.first + a.cases)]
    t0 = time.monotonic()
    outcomes = run_cases(cases, workdir, a.jobs)
    elapsed = time.monotonic() - t0
    for o in outcomes:
        if o.failed:
            print(o.report(workdir / f"case-{o.case.index:05d}.toml"))
    counts = tally(outcomes)
    print(json.dumps(dict(sorted(counts.items())), indent=1))
    failed = sum(o.failed for o in outcomes)
    print(f"{len(outcomes)} files in {elapsed:.1f} s ({workdir}); {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        sys.path.insert(0, str(Path(__file__).resolve().parent))
    sys.exit(main())
