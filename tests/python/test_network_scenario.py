"""The radio and the events as a user sees them (docs/network.md, docs/scenarios.md): the
``[comm]`` and ``[[events]]`` tables, their checks with exact key paths, the finding of a
formation left without a spanning tree (uavform.check), the command line options, Monte
Carlo variants by dotted path, and the result fields ``active``, ``message_age`` and
``link_stats``."""

from __future__ import annotations

import copy
import dataclasses
import math
import re
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from uavform import ConfigError, Scenario
from uavform._toml import read_toml
from uavform.cli import main
from uavform.montecarlo import apply_overrides, monte_carlo
from uavform.scenario import Comm, Event, Link
from uavform.simulation import build_spec, link_stats_table

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "python/uavform/data"
PAPER = read_toml(DATA / "paper.toml")


def _with(**tables: Any) -> dict[str, Any]:
    d = copy.deepcopy(PAPER)
    d.update(copy.deepcopy(tables))
    return d


def _load(d: dict[str, Any]) -> Scenario:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning unless a test asks for one
        return Scenario.from_dict(d)


def _full_comm() -> dict[str, Any]:
    """Every key of [comm] set away from its default."""
    return {
        "period": 0.1, "delay": 0.3, "jitter": 0.05, "loss": 0.2,
        "loss_model": "gilbert_elliott", "p_good_to_bad": 0.1, "p_bad_to_good": 0.4,
        "loss_bad": 0.8, "range": 2000.0, "on_loss": "drop", "max_age": 1.5,
        "extrapolate": False, "placement": "all",
        "links": [{"edge": [0, 1], "delay": 0.5}, {"edge": [4, 3], "loss": 0.6},
                  {"edge": [1, 3], "delay": 0.1, "loss": 0.0}],
    }  # fmt: skip


def _all_events(n: int) -> list[dict[str, Any]]:
    line = [[0.0, 10.0 * (k - 2), 0.0] for k in range(n)]
    return [
        {"time": 10.0, "kind": "link_down", "edges": [[4, 3], [3, 4]]},
        {"time": 20.0, "kind": "link_up", "edges": [[4, 3]]},
        {"time": 20.0, "kind": "set_gamma", "gamma": 4.0},
        {"time": 30.0, "kind": "set_offsets", "offsets": line, "transition": 20.0},
        {"time": 60.0, "kind": "set_offsets", "offsets": line},
        {"time": 100.0, "kind": "uav_lost", "uav": 1},
    ]


# ---------------------------------------------------------------- round trip
def test_toml_round_trip_of_every_key(tmp_path: Path) -> None:
    sc = _load(_with(comm=_full_comm(), events=_all_events(5)))
    assert sc.comm.loss_model == "gilbert_elliott" and sc.comm.links[0] == Link((0, 1), 0.5)
    assert sc.events[3].transition == 20.0 and sc.events[4].transition is None
    f = tmp_path / "s.toml"
    sc.to_toml(f)
    back = _load(read_toml(f))
    assert back == sc and back.to_dict() == sc.to_dict()
    assert back.comm == sc.comm
    spec = back.to_spec()
    for k, v in _full_comm().items():
        if k == "links":
            got = [(x.sender, x.receiver, x.delay, x.loss) for x in spec.comm.links]
            assert got == [(0, 1, 0.5, None), (4, 3, None, 0.6), (1, 3, 0.1, 0.0)]
        elif isinstance(v, str):
            assert getattr(spec.comm, k).name == v
        else:
            assert getattr(spec.comm, k) == v, k
    kinds = [e.kind.name for e in spec.events]
    assert kinds == [e["kind"] for e in _all_events(5)]
    assert spec.events[0].edges == [(4, 3), (3, 4)] and spec.events[5].uav == 1
    assert spec.events[2].gamma == 4.0 and spec.events[3].transition == 20.0
    # The paper file gives its offsets in formation axes (axes_heading_deg): so do its events.
    heading = math.radians(PAPER["formation"]["axes_heading_deg"])
    rows = uavform.scenario.Formation.axes_to_ground(_all_events(5)[3]["offsets"], heading)
    np.testing.assert_array_equal(spec.events[3].offsets, rows.T)


def test_unlimited_range_and_age_are_written_as_inf(tmp_path: Path) -> None:
    sc = _load(_with(comm={"delay": 0.1, "range": math.inf, "max_age": math.inf}))
    f = tmp_path / "s.toml"
    sc.to_toml(f)
    assert "range = inf" in f.read_text() and "max_age = inf" in f.read_text()
    back = _load(read_toml(f)).comm
    assert back.range == math.inf and back.max_age == math.inf


def test_automatic_max_age_is_left_out_of_the_file(tmp_path: Path) -> None:
    sc = _load(_with(comm={"delay": 0.1}))
    assert sc.comm.max_age is None and "max_age" not in sc.comm.to_dict()
    f = tmp_path / "s.toml"
    sc.to_toml(f)
    assert "max_age" not in f.read_text()
    back = _load(read_toml(f))
    assert back.comm.max_age is None and back.hash() == sc.hash()
    assert back.to_spec().comm.max_age is None


def test_off_by_default_leaves_the_scenario_and_its_hash_alone() -> None:
    sc = Scenario.paper()
    d = sc.to_dict()
    assert "comm" not in d and "events" not in d
    assert sc.comm == Comm() and sc.events == []
    # Written out with its defaults, [comm] is the same scenario with the same hash.
    explicit = _load(_with(comm=Comm().to_dict(), events=[]))
    assert explicit.hash() == sc.hash()
    spec, ref = sc.to_spec().comm, uavform._core.CommSpec()
    assert spec.max_age is None and ref.max_age is None  # automatic
    for k in ("period", "delay", "jitter", "loss", "range", "max_age", "extrapolate"):
        assert getattr(spec, k) == getattr(ref, k)


def test_ideal_radio_written_out_gives_bit_identical_runs() -> None:
    """Written out, the ideal radio is the ideal network; and a radio that loses nothing
    (a finite range no pair exceeds) takes the radio's own path, yet flies the same bits."""
    base = Scenario.paper()
    base.duration = 10.0
    ideal = base.copy()
    ideal.comm = Comm(period=base.dt, delay=0.0, loss=0.0)
    radio = base.copy()
    radio.comm = Comm(period=base.dt, range=1e9)
    a = uavform.simulate(base, seed=5)
    for other in (ideal, radio):
        b = uavform.simulate(other, seed=5)
        for k in ("position", "airspeed", "course", "slot_error", "formation_error"):
            assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert len(uavform.simulate(ideal, seed=5).link_stats["sent"]) == 0  # the ideal path
    stats = uavform.simulate(radio, seed=5).link_stats
    assert len(stats["sent"]) == len(base.topology.edges) and not np.any(stats["lost"])


def test_shipped_example_scenarios() -> None:
    delay = _load(read_toml(DATA / "paper_delay.toml"))
    assert delay.comm.delay == 0.3 and delay.comm.extrapolate and delay.events == []
    lost = _load(read_toml(DATA / "paper_uav_lost.toml"))
    assert [(e.kind, e.time, e.uav) for e in lost.events] == [("uav_lost", 100.0, 1)]
    paper = Scenario.paper()
    for sc in (delay, lost):  # the rest is the paper scenario
        sc.comm, sc.events = Comm(), []
        assert sc == paper


# ---------------------------------------------------------------- bad values
_COMM_BAD = [
    ({"period": 0.03}, "comm.period"),  # not a multiple of dt = 0.02
    ({"period": 0.01}, "comm.period"),
    ({"period": -0.02}, "comm.period"),
    ({"delay": -0.1}, "comm.delay"),
    ({"delay": math.inf}, "comm.delay"),
    ({"jitter": -1e-3}, "comm.jitter"),
    ({"loss": 1.5}, "comm.loss"),
    ({"loss": -0.1}, "comm.loss"),
    ({"p_good_to_bad": -0.1}, "comm.p_good_to_bad"),
    ({"p_bad_to_good": 1.01}, "comm.p_bad_to_good"),
    ({"loss_bad": 2.0}, "comm.loss_bad"),
    ({"loss_model": "gilbert_elliott", "p_bad_to_good": 0.0}, "comm.p_bad_to_good"),
    ({"range": 0.0}, "comm.range"),
    ({"range": -math.inf}, "comm.range"),
    ({"range": math.nan}, "comm.range"),
    ({"max_age": 0.0}, "comm.max_age"),
    ({"loss_model": "bursty"}, "comm.loss_model"),
    ({"on_loss": "keep"}, "comm.on_loss"),
    ({"placement": "some"}, "comm.placement"),
    ({"extrapolate": 1}, "comm.extrapolate"),
    ({"delay": "0.3"}, "comm.delay"),
    ({"bogus": 1.0}, "comm.bogus"),
    ({"links": {"edge": [0, 1]}}, "comm.links"),
    ({"links": [{"edge": [3, 0]}]}, "comm.links[0].edge"),  # U1 does not hear U4
    ({"links": [{"edge": [1, 0]}, {"edge": [2, 1], "delay": 0.1}, {"edge": [1, 0]}]},
     "comm.links[2].edge"),
    ({"links": [{"edge": [0, 1], "delay": -1.0}]}, "comm.links[0].delay"),
    ({"links": [{"edge": [0, 1], "loss": 1.2}]}, "comm.links[0].loss"),
    ({"links": [{"edge": [0]}]}, "comm.links[0].edge"),
    ({"links": [{"edge": [0, 1.0]}]}, "comm.links[0].edge[1]"),
    ({"links": [{"delay": 0.1}]}, "comm.links[0].edge"),
    ({"links": [{"edge": [0, 1], "weight": 1.0}]}, "comm.links[0].weight"),
]  # fmt: skip


@pytest.mark.parametrize(("comm", "path"), _COMM_BAD)
def test_bad_comm_values_name_their_key(comm: dict[str, Any], path: str) -> None:
    with pytest.raises(ConfigError) as err:
        _load(_with(comm=comm))
    assert err.value.path == f"scenario.{path}", str(err.value)
    assert str(err.value).startswith(f"scenario.{path}:")


_GOOD = {"time": 50.0, "kind": "set_gamma", "gamma": 5.0}
_EVENTS_BAD = [
    ([{"time": -1.0, "kind": "set_gamma", "gamma": 5.0}], "events[0].time"),
    ([_GOOD, _GOOD, _GOOD, {"time": 40.0, "kind": "set_gamma", "gamma": 5.0}], "events[3].time"),
    ([_GOOD, _GOOD, {"time": 60.0, "kind": "link_down", "edges": [[0, 1], [4, 0]]}],
     "events[2].edges[1]"),
    ([{"time": 1.0, "kind": "link_up", "edges": [[3, 3]]}], "events[0].edges[0]"),
    ([{"time": 1.0, "kind": "link_up", "edges": []}], "events[0].edges"),
    ([{"time": 1.0, "kind": "link_down", "edges": [[0, 1, 2]]}], "events[0].edges[0]"),
    ([{"time": 1.0, "kind": "link_down", "edges": [0, 1]}], "events[0].edges[0]"),
    ([{"time": 1.0, "kind": "uav_lost", "uav": 5}], "events[0].uav"),
    ([{"time": 1.0, "kind": "uav_lost", "uav": -1}], "events[0].uav"),
    ([_GOOD, _GOOD, _GOOD, {"time": 60.0, "kind": "uav_lost", "uav": 2},
      {"time": 70.0, "kind": "uav_lost", "uav": 2}], "events[4].uav"),
    ([{"time": 1.0, "kind": "set_offsets", "offsets": [[0.0, 0.0, 0.0]] * 4}], "events[0].offsets"),
    ([{"time": 1.0, "kind": "set_offsets",
       "offsets": [[0.0, 0.0, 0.0]] * 4 + [[0.0, math.nan, 0]]}], "events[0].offsets[4][1]"),
    ([{"time": 1.0, "kind": "set_offsets", "offsets": [[0.0, 0.0, 0.0]] * 5, "transition": -2.0}],
     "events[0].transition"),
    # Shorter than a step: 0 (a jump) or at least dt.
    ([{"time": 1.0, "kind": "set_offsets", "offsets": [[0.0, 0.0, 0.0]] * 5, "transition": 1e-3}],
     "events[0].transition"),
    # Losing the last UAV leaves no formation to measure.
    ([{"time": 1.0 + k, "kind": "uav_lost", "uav": k} for k in range(5)], "events[4].uav"),
    ([{"time": 1.0, "kind": "set_gamma", "gamma": math.inf}], "events[0].gamma"),
    ([{"time": 1.0, "kind": "explode"}], "events[0].kind"),
    ([{"time": 1.0, "kind": "uav_lost", "uav": 1, "edges": [[0, 1]]}], "events[0].edges"),
    ([{"time": 1.0, "kind": "link_down", "edges": [[0, 1]], "gamma": 3.0}], "events[0].gamma"),
    ([{"time": 1.0, "kind": "set_gamma", "gamma": 3.0, "transition": 1.0}],
     "events[0].transition"),
    ([{"time": 1.0, "kind": "uav_lost"}], "events[0].uav"),
    ([{"kind": "uav_lost", "uav": 1}], "events[0].time"),
    ([{"time": 1.0, "uav": 1}], "events[0].kind"),
    ([{"time": 1.0, "kind": "uav_lost", "uav": 1.0}], "events[0].uav"),
    ({"time": 1.0, "kind": "uav_lost", "uav": 1}, "events"),
]  # fmt: skip


@pytest.mark.parametrize(("events", "path"), _EVENTS_BAD)
def test_bad_events_name_their_key(events: Any, path: str) -> None:
    with pytest.raises(ConfigError) as err:
        _load(_with(events=events))
    assert err.value.path == f"scenario.{path}", str(err.value)
    assert str(err.value).startswith(f"scenario.{path}:")


def test_cpp_checks_values_python_cannot_express() -> None:
    """The C++ validation itself names the key (values set on the spec directly)."""
    sc = _load(_with(events=_all_events(5)))
    cases = [
        (lambda s: setattr(s.events[2], "gamma", math.nan), "events[2].gamma"),
        (lambda s: setattr(s.events[3], "transition", math.inf), "events[3].transition"),
        (lambda s: setattr(s.events[1], "time", math.nan), "events[1].time"),
        (lambda s: setattr(s.comm, "jitter", math.nan), "comm.jitter"),
        (lambda s: setattr(s.comm, "period", math.inf), "comm.period"),
    ]
    for edit, path in cases:
        spec = sc.to_spec()
        events = list(spec.events)
        edit(_SpecView(spec, events))
        spec.events = events
        with pytest.raises(ConfigError) as err:
            spec.validate()
        assert err.value.path == path, str(err.value)


class _SpecView:
    """A spec whose events are a list edited in place, then written back whole."""

    def __init__(self, spec: Any, events: list[Any]) -> None:
        self.comm, self.events = spec.comm, events


def test_python_edits_are_checked_with_the_key_path() -> None:
    sc = Scenario.paper()
    sc.events = [Event(time=1.0, kind="uav_lost", uav=1, gamma=2.0)]
    with pytest.raises(ConfigError, match=r"^scenario\.events\[0\]\.gamma: not a key of kind"):
        sc.validate()
    sc.events = [Event(time=1.0, kind="set_gamma")]
    with pytest.raises(ConfigError, match=r"^scenario\.events\[0\]\.gamma: missing"):
        sc.validate()
    sc.events = [{"time": 1.0}]  # type: ignore[list-item]
    with pytest.raises(ConfigError, match=r"^scenario\.events\[0\]: expected"):
        sc.validate()
    sc.events = []
    sc.comm.links = [Link((2, 0))]  # U1 does not hear U3
    with pytest.raises(ConfigError, match=r"^scenario\.comm\.links\[0\]\.edge: \[2, 0\] is not"):
        sc.validate()


# ---------------------------------------------------------------- spanning-tree warning
def _reach(edges: set[tuple[int, int]], start: int) -> set[int]:
    seen, todo = {start}, [start]
    while todo:
        u = todo.pop()
        for j, i in edges:
            if j == u and i not in seen:
                seen.add(i)
                todo.append(i)
    return seen


def _paper_graph() -> tuple[int, set[tuple[int, int]], list[int]]:
    n = PAPER["topology"]["n"]
    edges = {(int(e[0]), int(e[1])) for e in PAPER["topology"]["edges"]}
    roots = [u for u in range(n) if _reach(edges, u) == set(range(n))]
    return n, edges, roots


def _expected_cut(n: int, edges: set[tuple[int, int]], roots: list[int],
                  lost: set[int]) -> set[int]:  # fmt: skip
    """The UAVs still flying that the remaining root reaching the most of them does not
    reach (empty: a spanning tree)."""
    alive = set(range(n)) - lost
    kept = {(j, i) for j, i in edges if j in alive and i in alive}
    if any(_reach(kept, u) == alive for u in alive):
        return set()
    sources = [r for r in roots if r in alive] or sorted(alive)
    return alive - max((_reach(kept, r) for r in sources), key=len)


def _cut_findings(sc: Scenario) -> list[str]:
    """The messages of the events' no_spanning_tree findings, in order."""
    found = [f for f in uavform.check(sc) if f.code == "no_spanning_tree"]
    assert all(f.path.startswith("events[") for f in found), found
    return [f"{f.path}: {f.message}" for f in found]


def test_losing_one_paper_uav_warns_exactly_when_the_graph_breaks() -> None:
    n, edges, roots = _paper_graph()
    for u in range(n):
        d = _with(events=[{"time": 100.0, "kind": "uav_lost", "uav": u}])
        expected = _expected_cut(n, edges, roots, {u})
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # reading it issues nothing: check() does
            sc = Scenario.from_dict(d)
        assert bool(_cut_findings(sc)) == bool(expected), u
    # Without U2's and U3's other links, losing U2 (1) cuts off U4 (3): found, and issued
    # by simulate as the same finding.
    d = _with(events=[{"time": 1.0, "kind": "link_down", "edges": [[4, 3]]},
                      {"time": 2.0, "kind": "uav_lost", "uav": 1}])  # fmt: skip
    d["duration"] = 4.0
    sc = Scenario.from_dict(d)
    assert _expected_cut(n, edges - {(4, 3)}, roots, {1}) == {3}
    assert _cut_findings(sc) == [f"events[1]: {uavform.check(sc)[0].message}"]
    with pytest.warns(uavform.UavformWarning, match="no directed spanning tree") as w:
        r = uavform.simulate(sc)
    assert [x.message.finding for x in w] == list(r.warnings)  # type: ignore[union-attr]
    assert [f.path for f in r.warnings if f.code == "no_spanning_tree"] == ["events[1]"]


def test_uav_whose_only_link_to_the_root_is_lost_is_named() -> None:
    """For each UAV x outside the roots and each UAV u it hears: take x's other incoming
    links down, then lose u. x (and whoever heard the root only through x) is cut off."""
    n, edges, roots = _paper_graph()
    tried = 0
    for x in sorted(set(range(n)) - set(roots)):
        for u in sorted(j for j, i in edges if i == x):
            others = sorted([j, i] for j, i in edges if i == x and j != u)
            events: list[dict[str, Any]] = []
            if others:
                events.append({"time": 50.0, "kind": "link_down", "edges": others})
            events.append({"time": 100.0, "kind": "uav_lost", "uav": u})
            kept = edges - {(j, i) for j, i in others}
            expected = _expected_cut(n, kept, roots, {u})
            assert x in expected
            msgs = _cut_findings(Scenario.from_dict(_with(events=events)))
            last = msgs[-1]
            assert last.startswith(f"events[{len(events) - 1}]: after this uav_lost at 100 s")
            m = re.search(r"UAVs? ([\d, ]+) \(0-based\)", last)
            assert m is not None, last
            named = {int(v) for v in m.group(1).split(", ")}
            assert named == expected, (x, u, msgs)
            tried += 1
    assert tried > 0


def test_a_root_cut_off_from_the_other_roots_is_named() -> None:
    """UAV 2, one of the paper graph's roots, hears nobody once its two incoming links go down
    (and its link to UAV 1 too): the remaining graph has no spanning tree although the old roots
    together still reach every UAV. The warning names UAV 2."""
    n, edges, roots = _paper_graph()
    assert 2 in roots
    down = [[1, 2], [0, 2], [2, 1]]
    kept = edges - {(j, i) for j, i in down}
    assert not any(_reach(kept, u) == set(range(n)) for u in range(n))
    assert _expected_cut(n, kept, roots, set()) == {2}
    sc = Scenario.from_dict(_with(events=[{"time": 10.0, "kind": "link_down", "edges": down}]))
    (msg,) = _cut_findings(sc)
    assert re.search(r"UAV 2 \(0-based\) no longer hears", msg), msg


def test_link_up_that_restores_the_tree_is_quiet_after_the_warning() -> None:
    n, edges, roots = _paper_graph()
    x = max(set(range(n)) - set(roots))
    into_x = sorted([j, i] for j, i in edges if i == x)
    events = [{"time": 10.0, "kind": "link_down", "edges": into_x},
              {"time": 20.0, "kind": "link_up", "edges": into_x},
              {"time": 30.0, "kind": "set_gamma", "gamma": 5.0}]  # fmt: skip
    msgs = _cut_findings(Scenario.from_dict(_with(events=events)))
    assert len(msgs) == 1 and msgs[0].startswith("events[0]: after this link_down at 10 s")


# ---------------------------------------------------------------- command line
def test_cli_radio_options_set_the_comm_table() -> None:
    from uavform.cli import build_parser
    from uavform.cli.common import scenario_from

    for cmd in (["run"], ["montecarlo", "--runs", "2"]):
        args = build_parser().parse_args(
            [*cmd, "paper", "--delay", "0.3", "--loss", "0.25", "--period", "0.1",
             "--range", "inf"]
        )  # fmt: skip
        sc = scenario_from(args)
        assert (sc.comm.delay, sc.comm.loss, sc.comm.period, sc.comm.range) == (
            0.3, 0.25, 0.1, math.inf)  # fmt: skip
        plain = scenario_from(build_parser().parse_args([*cmd, "paper"]))
        assert plain.comm == Comm()


def test_cli_run_with_radio_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "short.toml"
    sc = Scenario.paper()
    sc.duration = 2.0
    sc.to_toml(f)
    assert main(["run", str(f), "--delay", "0.2", "--period", "0.04", "--range", "5000"]) == 0
    out = capsys.readouterr().out
    assert "status              ok" in out
    assert "radio               period 0.04 s, delay 0.2 s, jitter 0 s, loss 0, range 5000 m" in out
    # Out of range everywhere but for the closest pairs: links never used have no age, and
    # the largest age is of those used.
    assert main(["run", str(f), "--delay", "0.2", "--range", "12"]) == 0
    out = capsys.readouterr().out
    assert "largest age " in out and "nan" not in out
    assert main(["run", str(f), "--range", "0.5"]) == 0  # nothing delivered
    out = capsys.readouterr().out
    assert "0 delivered (0.0 %)" in out and "largest age" not in out and "nan" not in out
    assert main(["run", str(f)]) == 0
    assert "radio" not in capsys.readouterr().out  # the ideal radio is not mentioned
    assert main(["run", str(f), "--loss", "1.5"]) == 2
    assert "comm.loss" in capsys.readouterr().err
    assert main(["montecarlo", str(f), "--runs", "2", "--period", "0.03", "--no-progress"]) == 2
    assert "comm.period" in capsys.readouterr().err


# ---------------------------------------------------------------- Monte Carlo variants
def test_dotted_paths_over_comm_and_events() -> None:
    lost = _load(read_toml(DATA / "paper_uav_lost.toml"))
    v = apply_overrides(lost, {"comm.delay": 0.3, "events[0].time": 50.0,
                               "comm.loss_model": "gilbert_elliott"})  # fmt: skip
    assert v.comm.delay == 0.3 and v.events[0].time == 50.0
    assert v.comm.loss_model == "gilbert_elliott"
    assert lost.events[0].time == 100.0 and lost.comm.delay == 0.0  # the original is untouched
    w = apply_overrides(
        Scenario.paper(),
        {"comm.links": [{"edge": [0, 1], "delay": 0.5}],
         "events": [{"time": 10.0, "kind": "set_gamma", "gamma": 4.0}]},
    )  # fmt: skip
    assert w.comm.links == [Link((0, 1), 0.5)] and w.events[0].gamma == 4.0
    assert apply_overrides(w, {"comm.links[0].loss": 0.1}).comm.links[0].loss == 0.1
    u = apply_overrides(w, {"events[0]": {"time": 5.0, "kind": "uav_lost", "uav": 3}})
    assert (u.events[0].kind, u.events[0].uav) == ("uav_lost", 3)


@pytest.mark.parametrize(
    ("override", "message"),
    [({"events[0].uav": 7}, r"events\[0\]\.uav"),
     ({"events[3].time": 1.0}, r"events\[3\] is out of range"),
     ({"comm.dleay": 0.3}, r"no field 'dleay'"),
     ({"comm.delay": -0.3}, r"comm\.delay"),
     ({"events[0].gamma": 2.0}, r"events\[0\]\.gamma: not a key of kind uav_lost"),
     ({"events": [{"time": 1.0, "kind": "uav_lost"}]}, r"events\[0\]\.uav: missing")],
)  # fmt: skip
def test_bad_variants_name_the_key(override: dict[str, Any], message: str) -> None:
    lost = _load(read_toml(DATA / "paper_uav_lost.toml"))
    with pytest.raises(ValueError, match=message):
        apply_overrides(lost, override, name="v")


def test_monte_carlo_variants_over_the_radio() -> None:
    sc = Scenario.paper()
    sc.duration = 2.0
    variants = {"ideal": {}, "late": {"comm.delay": 0.3, "comm.period": 0.1}}
    mc = monte_carlo(sc, 2, seed=1, workers=1, progress=False, variants=variants)
    assert mc.variant_names == ["ideal", "late"] and mc.complete


# ---------------------------------------------------------------- result fields
def test_result_fields_shapes_and_dtypes() -> None:
    sc = Scenario.paper()
    sc.duration, sc.record_every = 4.0, 2
    r = uavform.simulate(sc, seed=0)
    shape = r.slot_error.shape
    assert shape == (101, 5)
    assert r.active.shape == shape and r.active.dtype == np.bool_ and r.active.all()
    assert r.message_age.shape == shape and r.message_age.dtype == np.float64
    assert not r.message_age.any()  # an ideal radio: the data used is of this step
    pd = pytest.importorskip("pandas")
    assert isinstance(r.link_stats, pd.DataFrame)
    assert list(r.link_stats.columns) == ["sender", "receiver", "sent", "delivered", "lost",
                                          "mean_age", "max_age"]  # fmt: skip
    assert len(r.link_stats) == 0 or len(r.link_stats) == len(sc.topology.edges)
    xr = pytest.importorskip("xarray")
    ds = r.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["active"].dims == ("time", "uav") and ds["active"].attrs["units"] == "1"
    assert ds["message_age"].attrs["units"] == "s" and ds["active"].dtype == np.bool_


def test_link_stats_reach_the_dataset() -> None:
    pytest.importorskip("xarray")
    sc = Scenario.paper()
    sc.duration = 0.2
    r = uavform.simulate(sc, seed=0)
    assert "link_sender" not in r.to_xarray()  # no links recorded: no link dimension
    raw = {"sender": [0, 1], "receiver": [1, 0], "sent": [10, 10], "delivered": [7, 10],
           "lost": [3, 0], "mean_age": [0.1, 0.0], "max_age": [0.4, 0.0]}  # fmt: skip
    ds = dataclasses.replace(r, link_stats=link_stats_table(raw)).to_xarray()
    assert ds["link_lost"].dims == ("link",) and list(ds["link_lost"].values) == [3, 0]
    assert ds["link_max_age"].attrs["units"] == "s"


def test_link_stats_without_pandas_is_a_dict_of_arrays(monkeypatch: pytest.MonkeyPatch) -> None:
    raw = {"sender": [0, 1], "receiver": [1, 0], "sent": [10, 10], "delivered": [7, 10],
           "lost": [3, 0], "mean_age": [0.1, 0.0], "max_age": [0.4, 0.0]}  # fmt: skip
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas raises ImportError
    table = link_stats_table(raw)
    assert isinstance(table, dict) and list(table) == list(raw)
    assert table["lost"].dtype == np.int64 and table["mean_age"].dtype == np.float64
    np.testing.assert_array_equal(table["delivered"], [7, 10])
    empty = link_stats_table(None)
    assert all(len(v) == 0 for v in empty.values()) and empty["sent"].dtype == np.int64


def test_link_stats_with_pandas() -> None:
    pd = pytest.importorskip("pandas")
    raw = {"sender": [0], "receiver": [1], "sent": [4], "delivered": [3], "lost": [1],
           "mean_age": [0.2], "max_age": [0.5]}  # fmt: skip
    t = link_stats_table(raw)
    assert isinstance(t, pd.DataFrame) and t["lost"].iloc[0] == 1 and t["max_age"].iloc[0] == 0.5
    assert len(link_stats_table(None)) == 0


def test_lost_uav_leaves_the_formation_in_active() -> None:
    sc = _load(read_toml(DATA / "paper_uav_lost.toml"))
    sc.events[0].time = 1.0
    sc.duration = 2.0
    assert uavform._core.simulate(build_spec(sc), 0)["active"] is not None
    r = uavform.simulate(sc, seed=0)
    # Out from the event's own step (t = 1.0) on.
    before, after = r.time < 1.0 - 1e-9, r.time >= 1.0 - 1e-9
    assert r.active[before].all()
    assert not r.active[after, 1].any() and r.active[after][:, [0, 2, 3, 4]].all()
