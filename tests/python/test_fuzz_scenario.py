"""Fuzzing the scenario loader: mutated paper scenarios, wrong types, NaN and inf, empty and
huge arrays, negative and huge sizes, deep nesting.

Every case must end in a ConfigError whose message starts with its key path, in a
TrimError naming the envelope limit (or, for an airframe no Newton iteration balances,
saying so), or in a valid (short) run; never another exception
type, never a crash. The default run tries ``UAVFORM_FUZZ_EXAMPLES`` = 2000 cases per test
with a fixed seed; a longer run (docs/scenarios.md):

    UAVFORM_FUZZ_EXAMPLES=20000 .venv/bin/python -m pytest -q tests/python/test_fuzz_scenario.py
"""

from __future__ import annotations

import copy
import math
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from fuzz_files import _paths
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from uavform._toml import read_toml

REPO = Path(__file__).resolve().parents[2]
PAPER = read_toml(REPO / "python/uavform/data/paper.toml")
EXAMPLES = int(os.environ.get("UAVFORM_FUZZ_EXAMPLES", "2000"))
RUN_STEPS = 20
#: A key path: dotted names with optional [index] parts, below "scenario" or a file name.
_KEY_PATH = re.compile(r"[\w\-/.]*?(\.?[A-Za-z_]\w*(\[-?\d+\])*)+")

FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# ---------------------------------------------------------------------------- values
_FLOATS = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e30, -1e30, 0.0, -0.0,
                     5e-324, 1e-12, -1.0, 1.0, 0.5, 2.0, 38.0, 500.0, 11000.0, 12000.0]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e3, 1e3),
)  # fmt: skip
_INTS = st.one_of(
    st.sampled_from([0, -1, 1, 2, 5, 1000, 1001, 2**31 - 1, 2**31, -(2**31) - 1, 2**63, 10**400]),
    st.integers(-10, 10),
    st.integers(),
)
_SCALARS = st.one_of(
    _FLOATS, _INTS, st.booleans(), st.none(), st.text(max_size=8),
    st.sampled_from(["linear", "nonlinear", "point_mass", "off", "estimator", "acceleration",
                     "ground", "velocity", "kinematic", "integrated", "place", "lqr", "paper_uav",
                     "", "nope", "bernoulli", "gilbert_elliott", "hold", "drop", "transmitted",
                     "all", "link_down", "link_up", "uav_lost", "set_offsets", "set_gamma",
                     "dryden", "none", "light", "moderate", "explicit", "frozen", "common",
                     "independent", "white", "gauss_markov"]),
)  # fmt: skip


def _deep(depth: int) -> Any:
    out: Any = {"x": 1.0}
    for k in range(depth):
        out = {"a": out} if k % 2 else [out]
    return out


_ODD = st.one_of(
    st.just([]), st.just({}), st.just([[]]), st.just([{}]),
    st.integers(1, 60).map(_deep),
    st.sampled_from([1000, 100_000]).map(lambda n: [0.0] * n),
    st.sampled_from([2, 4, 6, 300]).map(lambda n: [[0.0, 0.0, 0.0]] * n),
    st.lists(_FLOATS, max_size=10),
    st.lists(st.lists(_FLOATS, max_size=4), max_size=8),
    st.dictionaries(st.text(max_size=4), _SCALARS, max_size=3),
)  # fmt: skip
VALUES = st.one_of(_SCALARS, _ODD)


#: The paper scenario with a radio, per-link overrides and one event of every kind
#: (docs/network.md).
NETWORK = {
    **PAPER,
    "comm": {"period": 0.04, "delay": 0.3, "jitter": 0.02, "loss": 0.1,
             "loss_model": "gilbert_elliott", "p_good_to_bad": 0.05, "p_bad_to_good": 0.5,
             "loss_bad": 0.9, "range": 2000.0, "on_loss": "drop", "max_age": 2.0,
             "extrapolate": False, "placement": "all",
             "links": [{"edge": [0, 1], "delay": 0.1, "loss": 0.2}, {"edge": [4, 3]}]},
    "events": [{"time": 0.1, "kind": "link_down", "edges": [[4, 3]]},
               {"time": 0.2, "kind": "link_up", "edges": [[4, 3]]},
               {"time": 0.2, "kind": "set_gamma", "gamma": 5.0},
               {"time": 0.3, "kind": "set_offsets", "offsets": PAPER["formation"]["offsets"],
                "transition": 0.1},
               {"time": 0.3, "kind": "uav_lost", "uav": 4}],
}  # fmt: skip
#: The air and the position-error model (docs/wind.md, docs/sensors.md) on the paper scenario.
CONDITIONS = {
    "wind": {
        "steady": [0.0, 10.0, 0.0],
        "gusts": [{"start": 1.0, "length": 30.0, "amplitude": [0.0, 5.0, -1.0]}],
    },
    "turbulence": {"model": "dryden", "sigma": [1.0, 1.0, 0.7], "length": [200.0, 200.0, 50.0]},
    "noise": {**PAPER["noise"], "model": "gauss_markov", "correlation_time": 30.0,
              "common_fraction": 0.5},
}  # fmt: skip
#: The paper scenario, the same with its airframe written out as a table, with a radio, and
#: with the conditions.
BASES = [
    PAPER,
    {**PAPER, "airframe": uavform.Airframe.paper_uav().to_dict()},
    NETWORK,
    {**PAPER, **CONDITIONS},
]
BASE_PATHS = [_paths(b) for b in BASES]


def _parent(d: Any, path: tuple[Any, ...]) -> Any:
    for key in path[:-1]:
        d = d[key]
    return d


@st.composite
def mutated(draw: st.DrawFn) -> dict[str, Any]:
    """The paper scenario with 1–3 edits: a value replaced, a key removed, a key added, a
    number scaled, or a whole table replaced by something odd."""
    base = draw(st.sampled_from(range(len(BASES))))
    d = copy.deepcopy(BASES[base])
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(BASE_PATHS[base]))
        try:
            parent = _parent(d, path)
            key = path[-1]
            current = parent[key]
        except (KeyError, IndexError, TypeError):
            continue  # an earlier edit removed or replaced this part
        action = draw(st.sampled_from(["replace", "remove", "add", "scale", "replace"]))
        if action == "replace":
            parent[key] = draw(VALUES)
        elif action == "remove":
            parent.pop(key)
        elif action == "add":
            names = [
                "bogus",
                "K3",
                "K4",
                "leader",
                "bias",
                "weight",
                "course",
                "axes_heading",
                "airframe",
                "",
                "n",
                "delay",
                "edges",
                "uav",
                "gamma",
                "offsets",
                "transition",
                "links",
                "gusts",
                "intensity",
                "common_fraction",
                "correlation_time",
            ]
            name = draw(st.sampled_from(names))
            target = current if isinstance(current, dict) else parent
            if isinstance(target, dict):
                target[name] = draw(VALUES)
            elif isinstance(target, list):
                target.append(draw(VALUES))
        elif isinstance(current, (int, float)) and not isinstance(current, bool):
            factor = draw(st.sampled_from([-1.0, 0.0, 0.5, 2.0, 10.0, 1e6, 1e-6, 1e300]))
            try:
                parent[key] = current * factor
            except OverflowError:  # an earlier edit put a huge integer here
                parent[key] = math.inf
    return d


# ---------------------------------------------------------------------------- outcomes
def _short_run(sc: uavform.Scenario) -> None:
    simulation = getattr(uavform, "Simulation", None)
    if simulation is not None:
        sim = simulation(sc, 0)
        sim.step(RUN_STEPS)
        return
    # Without the step API: validate the whole scenario, then run its first steps.
    sc.validate()
    steps = round(sc.duration / sc.dt)
    short = sc.copy()
    short.duration = sc.dt * min(steps, RUN_STEPS)
    r = uavform.simulate(short, 0)
    assert r.status in ("ok", "diverged")
    assert np.all(np.isfinite(r.position))


def _check_outcome(call: Any) -> str:
    try:
        call()
    except uavform.ConfigError as exc:
        # A ConfigError raised with a message only ("record_every: ...") names its key first.
        path = exc.path
        if path is None:
            path = str(exc).split(": ", 1)[0]
            assert _KEY_PATH.fullmatch(path), f"ConfigError without a key path: {exc}"
        assert path and str(exc).startswith(path), (path, str(exc))
        return "config"
    except uavform.TrimError as exc:
        # The limit that was hit, or (an airframe the Newton iteration cannot balance, e.g.
        # an inertia of 1e154 kg m^2) that no balance exists near the envelope.
        msg = str(exc)
        assert msg.startswith("trim") and ("limit" in msg or "no force/moment balance" in msg), msg
        return "trim"
    return "ok"


def _load_and_run(d: dict[str, Any]) -> None:
    sc = uavform.Scenario.from_dict(d)
    _short_run(sc)


@FUZZ
@given(mutated())
def test_mutated_paper_scenarios_fail_cleanly_or_run(d: dict[str, Any]) -> None:
    event(_check_outcome(lambda: _load_and_run(d)))


# Python-side edits of a loaded scenario reach the same checks through simulate.
_FIELDS = [
    ("duration",), ("dt",), ("record_every",), ("substeps",), ("trim_airspeed",),
    ("trim_altitude",), ("settle_threshold",), ("max_slot_error",), ("plant",),
    ("guidance", "gamma"), ("guidance", "speed_min"), ("guidance", "speed_max"),
    ("guidance", "conversion"), ("noise", "position_std"), ("noise", "velocity_std"),
    ("noise", "bias"), ("sync", "mode"), ("sync", "c"), ("sync", "d"), ("sync", "K3"),
    ("formation", "offsets"), ("formation", "frame"), ("servo", "poles_lon"),
    ("servo", "K_lon"), ("servo", "saturation"), ("uavs", 0, "airspeed"),
    ("uavs", 1, "position"), ("uavs", 2, "flight_path_angle"),
]  # fmt: skip
BASE = uavform.Scenario.paper()


@FUZZ
@given(st.sampled_from(_FIELDS), VALUES)
def test_edited_scenarios_fail_cleanly_or_run(path: tuple[Any, ...], value: Any) -> None:
    sc = BASE.copy()
    obj: Any = sc
    for key in path[:-1]:
        obj = obj[key] if isinstance(key, int) else getattr(obj, key)
    setattr(obj, path[-1], value)
    event(_check_outcome(lambda: _short_run(sc)))


def test_known_leaks_are_closed() -> None:
    d = copy.deepcopy(PAPER)
    d["trim_altitude"] = 1e30
    try:
        _load_and_run(d)
    except uavform.TrimError as exc:
        assert "altitude" in str(exc) and "limit" in str(exc)
    else:
        raise AssertionError("trim_altitude = 1e30 must be a TrimError")
    d = copy.deepcopy(PAPER)
    d["duration"] = 1e308
    try:
        _load_and_run(d)
    except uavform.ConfigError as exc:
        assert exc.path == "scenario.duration" and "steps" in str(exc)
    else:
        raise AssertionError("duration = 1e308 must be a ConfigError")


# The same for the radio and the events (docs/network.md): edits of a loaded scenario with
# a [comm] table and one event of every kind.
_NETWORK_FIELDS = [
    ("comm", "period"), ("comm", "delay"), ("comm", "jitter"), ("comm", "loss"),
    ("comm", "loss_model"), ("comm", "p_bad_to_good"), ("comm", "range"), ("comm", "on_loss"),
    ("comm", "max_age"), ("comm", "extrapolate"), ("comm", "placement"), ("comm", "links"),
    ("comm", "links", 0, "edge"), ("comm", "links", 1, "loss"), ("events",),
    ("events", 0, "time"), ("events", 0, "edges"), ("events", 1, "kind"),
    ("events", 2, "gamma"), ("events", 3, "offsets"), ("events", 3, "transition"),
    ("events", 4, "uav"), ("events", 4, "gamma"),
]  # fmt: skip
NETWORK_BASE = uavform.Scenario.from_dict(NETWORK)


@FUZZ
@given(st.sampled_from(_NETWORK_FIELDS), VALUES)
def test_edited_network_scenarios_fail_cleanly_or_run(path: tuple[Any, ...], value: Any) -> None:
    sc = NETWORK_BASE.copy()
    obj: Any = sc
    for key in path[:-1]:
        obj = obj[key] if isinstance(key, int) else getattr(obj, key)
    setattr(obj, path[-1], value)
    event(_check_outcome(lambda: _short_run(sc)))


# The same for the air and the position-error model (docs/wind.md, docs/sensors.md): edits of
# a loaded scenario with a wind, a gust, Dryden turbulence and a common Gauss–Markov error.
_CONDITION_FIELDS = [
    ("wind", "steady"), ("wind", "gusts"), ("wind", "gusts", 0, "start"),
    ("wind", "gusts", 0, "length"), ("wind", "gusts", 0, "amplitude"), ("turbulence", "model"),
    ("turbulence", "intensity"), ("turbulence", "sigma"), ("turbulence", "length"),
    ("turbulence", "correlation"), ("noise", "model"), ("noise", "correlation_time"),
    ("noise", "common_fraction"),
]  # fmt: skip
CONDITIONS_BASE = uavform.Scenario.from_dict({**PAPER, **CONDITIONS})


@FUZZ
@given(st.sampled_from(_CONDITION_FIELDS), VALUES)
def test_edited_condition_scenarios_fail_cleanly_or_run(path: tuple[Any, ...], value: Any) -> None:
    sc = CONDITIONS_BASE.copy()
    obj: Any = sc
    for key in path[:-1]:
        obj = obj[key] if isinstance(key, int) else getattr(obj, key)
    setattr(obj, path[-1], value)
    event(_check_outcome(lambda: _short_run(sc)))


# ---------------------------------------------------------------------------- regressions
# Defects the fuzz of scenario files (test_fuzz_files.py) found, each with the check that
# now catches it.
def _paper_with(path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    d = copy.deepcopy(PAPER)
    parent: Any = d
    for key in path[:-1]:
        parent = parent.setdefault(key, {}) if isinstance(key, str) else parent[key]
    parent[path[-1]] = value
    return d


_SET_OFFSETS_AT_0 = [{"time": 0.0, "kind": "set_offsets", "offsets": [[1e308, 0.0, 0.0]] * 5}]
_LEADER = {"position": [1e300, 0.0, 500.0], "velocity": [0.0, 0.0, 0.0], "weights": [1.0] * 5}


@pytest.mark.parametrize(
    ("path", "value", "where"),
    [
        # Coordinates whose squares overflow gave infinite slot errors at t = 0, and the
        # divergence limit, 100 times the initial slot error, was infinite too: the run
        # ended "ok" with inf in its series.
        (("uavs", 1, "position", 2), 5.02e302, "scenario.uavs[1].position[2]"),
        (("formation", "offsets", 2, 1), -2e300, "scenario.formation.offsets[2]["),
        (("noise", "bias"), [[0.0] * 3] * 4 + [[0.0, 3e200, 0.0]], "scenario.noise.bias[4][1]"),
        (("events",), _SET_OFFSETS_AT_0, "scenario.events[0].offsets[0][0]"),
        (("guidance", "leader"), _LEADER, "scenario.guidance.leader.position[0]"),
        # An airspeed whose square overflows: an infinite ground speed in the first record.
        (("uavs", 1, "airspeed"), 3.9e301, "scenario.uavs[1].airspeed"),
        (("uavs", 0, "position", 0), 1.000001e9, "scenario.uavs[0].position[0]"),
    ],
)  # fmt: skip
def test_coordinates_and_speeds_beyond_the_limits_are_config_errors(
    path: tuple[Any, ...], value: Any, where: str
) -> None:
    with pytest.raises(uavform.ConfigError) as info:
        uavform.Scenario.from_dict(_paper_with(path, value))
    assert str(info.value).startswith(where), str(info.value)
    assert "must lie within [-1000000000, 1000000000]" in str(
        info.value
    ) or "must be <= 100000" in str(info.value)


def test_map_coordinates_within_the_limit_fly_as_near_the_origin() -> None:
    """The limit (1e9 m) leaves map coordinates (UTM northings reach 1e7 m): the paper
    formation moved 5,000 km north and 500 km east has the same slot errors."""
    near = uavform.Scenario.paper()
    far = near.copy()
    for u in far.uavs:
        u.position = u.position + np.array([5e6, 5e5, 0.0])
    for sc in (near, far):
        sc.duration = 40 * sc.dt
    a, b = uavform.simulate(near, 3), uavform.simulate(far, 3)
    assert a.status == b.status == "ok"
    np.testing.assert_allclose(b.slot_error, a.slot_error, rtol=0, atol=1e-6)
    np.testing.assert_allclose(b.position - [5e6, 5e5, 0.0], a.position, rtol=0, atol=1e-6)


def test_a_file_that_is_not_utf8_is_a_config_error(tmp_path: Path) -> None:
    """tomllib decodes the bytes first: a UnicodeDecodeError went through."""
    p = tmp_path / "bad.toml"
    p.write_bytes((REPO / "python/uavform/data/paper.toml").read_bytes() + b'\nplant = "\xff"\n')
    with pytest.raises(uavform.ConfigError) as info:
        uavform.Scenario.from_toml(p)
    assert str(info.value).startswith(f"{p}: invalid TOML: not UTF-8"), str(info.value)


@pytest.mark.parametrize("nest", [("[" * 3000, "]" * 3000), ("{a = " * 3000 + "1", "}" * 3000)])
def test_a_file_nested_too_deeply_is_a_config_error(tmp_path: Path, nest: tuple[str, str]) -> None:
    """tomllib parses nested arrays and inline tables recursively: a RecursionError went
    through."""
    p = tmp_path / "deep.toml"
    p.write_text(
        f"deep = {nest[0]}{nest[1]}\n" + (REPO / "python/uavform/data/paper.toml").read_text()
    )
    with pytest.raises(uavform.ConfigError) as info:
        uavform.Scenario.from_toml(p)
    assert str(info.value).startswith(f"{p}: invalid TOML: arrays or inline tables nested")


# A finite but huge wind or turbulence (docs/wind.md) was accepted and gave infinite or NaN
# series in an "ok" run; winds are now within 1e5 m/s and lengths within 1e9 m.
_AIR_LEAKS = [
    ("wind", {"steady": [1e308, 0.0, 0.0]}),
    ("wind", {"gusts": [{"start": 0.0, "length": 1.0, "amplitude": [1e308, 0.0, 0.0]}]}),
    ("turbulence", {"model": "dryden", "sigma": [1e308, 1.0, 1.0], "length": [1.0, 1.0, 1.0]}),
    ("turbulence", {"model": "dryden", "sigma": [1.0, 1.0, 1.0], "length": [1e308] * 3}),
]


@pytest.mark.parametrize("plant", ["linear", "nonlinear", "point_mass"])
@pytest.mark.parametrize(("section", "table"), _AIR_LEAKS)
def test_a_huge_wind_is_refused_or_stops_the_run(
    section: str, table: dict[str, Any], plant: str
) -> None:
    d = {**copy.deepcopy(PAPER), section: table, "plant": plant}
    try:
        sc = uavform.Scenario.from_dict(d)
    except uavform.ConfigError as exc:
        assert str(exc).startswith(f"scenario.{section}."), str(exc)
        return
    sc.duration = 8 * sc.dt
    r = uavform.simulate(sc, 0)
    for name in ("position", "airspeed", "flight_path_angle", "course", "wind", "ground_speed"):
        assert np.all(np.isfinite(getattr(r, name))), name
    assert np.all(np.isfinite(r.slot_error))


def test_a_point_mass_run_that_flies_off_ends_without_infinite_slot_errors() -> None:
    """The point mass's vehicle check tested only for a non-finite state: positions grew past
    1e154 m, whose slot errors overflow, and the diverged run's last record held inf."""
    d = {**copy.deepcopy(PAPER), "plant": "point_mass", "dt": 1e150, "duration": 8e150}
    r = uavform.simulate(uavform.Scenario.from_dict(d), 0)
    assert r.status == "diverged"
    assert np.all(np.isfinite(r.slot_error)) and np.all(np.isfinite(r.formation_error))


def test_an_airframe_the_inner_loop_cannot_hold_is_refused_or_analysed() -> None:
    d = copy.deepcopy(PAPER)
    airframe = uavform.Airframe.paper_uav().to_dict()
    airframe["inertia"]["Jy"] = 2**31 - 1
    d["airframe"] = airframe
    # The elevator barely pitches it: the placement is lost in rounding and refused.
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.analyze_stability(uavform.Scenario.from_dict(d))
    assert exc.value.path.endswith("servo.poles_lon"), str(exc.value)
    assert "lost in rounding" in str(exc.value)
