"""uavform.check: the findings a scenario has before it flies, issued by simulate,
Simulation and monte_carlo as UavformWarning and kept on their results; the stability
report's "marginal" verdict; the command line's lines (docs/scenarios.md, "Findings")."""

from __future__ import annotations

import math
import pickle
import warnings
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from uavform import ConfigError, Finding, Scenario, Topology, UavformWarning, _core, check
from uavform.cli import main
from uavform.findings import CODES
from uavform.scenario import Comm, Event, Leader
from uavform.scenario.root import BUILTIN_SCENARIOS
from uavform.stability import laplacian_eigenvalues

# The paper graph split in two: {0, 1, 2} and {3, 4} never hear each other.
_SPLIT = [(0, 1), (0, 2), (1, 0), (2, 1), (1, 2), (4, 3), (3, 4)]


def _codes(found: list[Finding]) -> list[tuple[str, str]]:
    return [(f.code, f.path) for f in found]


def _short(sc: Scenario, duration: float = 30.0) -> Scenario:
    """A shorter run, still longer than the paper formation's time constant (21.5 s)."""
    sc.duration = duration
    return sc


def _split() -> Scenario:
    sc = Scenario.paper()
    sc.topology = Topology.from_edges(5, _SPLIT, 0.02)
    return sc


# ---------------------------------------------------------------- the types
def test_finding_and_warning_types() -> None:
    f = Finding("no_effect", "sync.K3", "warning", "sync.K3 = 0.5 has no effect")
    assert str(f) == "warning [no_effect] sync.K3: sync.K3 = 0.5 has no effect"
    with pytest.raises(ValueError, match="severity"):
        Finding("no_effect", "sync.K3", "error", "x")
    with pytest.raises(AttributeError):
        f.code = "other"  # type: ignore[misc]  # frozen
    w = UavformWarning(f)
    assert isinstance(w, UserWarning) and w.finding is f
    assert str(w) == "[no_effect] sync.K3: sync.K3 = 0.5 has no effect"
    assert pickle.loads(pickle.dumps(w)).finding == f
    with pytest.raises(TypeError, match="finding"):
        UavformWarning("text")  # type: ignore[arg-type]
    with pytest.raises(TypeError, match="scenario"):
        check("paper")  # type: ignore[arg-type]


# ---------------------------------------------------------------- silence
def _data_files() -> list[str]:
    data = resources.files("uavform") / "data"
    return sorted(p.name for p in data.iterdir() if p.name.endswith(".toml"))


@pytest.mark.parametrize("name", BUILTIN_SCENARIOS)
def test_built_in_scenarios_have_no_findings(name: str) -> None:
    assert check(Scenario.builtin(name)) == []


@pytest.mark.parametrize("name", [n for n in _data_files() if n != "paper_uav.toml"])
def test_shipped_scenario_files_have_no_findings(name: str) -> None:
    with resources.as_file(resources.files("uavform") / "data" / name) as p:
        sc = Scenario.from_toml(p)
    found = _codes(check(sc))
    if name == "paper_uav_lost.toml" and Comm().max_age == math.inf:
        # While the default max_age is inf, its neighbours do follow U2's ghost.
        assert found == [("ghost_neighbour", "events[0]")]
    else:
        assert found == []


def test_paper_simulation_issues_nothing() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", UavformWarning)
        r = uavform.simulate(_short(Scenario.paper()))
    assert r.warnings == ()


# ---------------------------------------------------------------- 1. the spanning tree
def test_split_graph_is_found_at_the_start_and_by_simulate() -> None:
    sc = _split()
    found = check(sc)
    assert _codes(found) == [("no_spanning_tree", "topology")]
    assert "{0, 1, 2}" in found[0].message and "{3, 4}" in found[0].message
    with pytest.warns(UavformWarning) as rec:
        r = uavform.simulate(_short(sc))
    ours = [w for w in rec if issubclass(w.category, UavformWarning)]
    assert len(ours) == 1 and ours[0].message.finding == found[0]  # type: ignore[union-attr]
    assert ours[0].filename == __file__  # points at the user's call
    assert r.warnings == (found[0],)


def test_source_components_against_the_laplacian() -> None:
    """The groups that hear nobody outside them are exactly the zero eigenvalues of the
    in-degree Laplacian (structural zeros, one per source component), and one group is a
    spanning tree as the C++ graph says, on random digraphs."""
    rng = np.random.default_rng(3)
    for _ in range(300):
        n = int(rng.integers(2, 12))
        mask = rng.random((n, n)) < rng.uniform(0.05, 0.4)
        edges = [(j, i) for i in range(n) for j in range(n) if i != j and mask[i, j]]
        topo = Topology.from_edges(n, edges)
        groups = topo.source_components()
        zeros = int(np.sum(np.abs(laplacian_eigenvalues(topo)) == 0.0))
        assert len(groups) == zeros, (n, edges)
        assert (len(groups) == 1) == topo.has_spanning_tree()
        assert sorted(u for g in groups for u in g) == sorted(set().union(*groups))  # disjoint
        if len(groups) == 1:
            assert set(groups[0]) == set(topo.spanning_tree_roots())


def test_link_down_that_cuts_the_tree_is_the_same_finding() -> None:
    sc = Scenario.paper()
    into_4 = [(2, 4), (3, 4)]  # UAV 4 hears UAVs 2 and 3; U3 (3) hears only 1 and 4
    sc.events = [Event(time=50.0, kind="link_down", edges=[(1, 3), (4, 3)])]
    found = check(sc)
    assert _codes(found) == [("no_spanning_tree", "events[0]")]
    assert "UAV 3 (0-based)" in found[0].message
    sc.events.append(Event(time=60.0, kind="link_up", edges=[(1, 3)]))
    assert _codes(check(sc)) == [("no_spanning_tree", "events[0]")]  # mended: one finding
    sc.events = [Event(time=50.0, kind="link_down", edges=into_4[:1])]
    assert check(sc) == []  # UAV 4 still hears UAV 3


def _reach_matrix(n: int, edges: set[tuple[int, int]]) -> np.ndarray:
    """r[j, i]: UAV i hears UAV j, directly or through others, or i == j (closure by
    repeated squaring of the boolean adjacency)."""
    r = np.eye(n, dtype=bool)
    for j, i in edges:
        r[j, i] = True
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))))):
        r = r | ((r.astype(int) @ r.astype(int)) > 0)
    return r


def _replay_by_closure(
    topo: Topology, events: list[Event], pinned: list[int]
) -> list[tuple[int, list[int]]]:
    """The rule of docs/network.md ("Events") restated on the transitive closure."""
    n = topo.n
    every = {(j, i) for j, i, _ in topo.edges}
    live, flying = set(every), set(range(n))
    roots = topo.spanning_tree_roots()
    out, previous = [], []
    for k, e in enumerate(events):
        if e.kind in ("link_down", "link_up"):
            pairs = {(int(j), int(i)) for j, i in e.edges} & every
            live = live - pairs if e.kind == "link_down" else live | pairs
        elif e.kind == "uav_lost":
            flying.discard(int(e.uav))
        else:
            continue
        r = _reach_matrix(n, {(j, i) for j, i in live if j in flying and i in flying})
        fly = sorted(flying)
        cut: list[int] = []
        if pinned:
            hears = r[[p for p in pinned if p in flying]].any(axis=0)
            cut = [i for i in fly if not hears[i]]
        elif not any(r[u, fly].all() for u in fly):
            best = [
                [i for i in fly if not r[u, i]] for u in ([q for q in roots if q in flying] or fly)
            ]
            cut = min(best, key=len)
        if cut and cut != previous:
            out.append((k, cut))
        previous = cut
    return out


def test_event_replay_against_the_closure() -> None:
    """The C++ replay of link and UAV events reports what the transitive closure of each
    graph left behind says, with and without a pinned leader, on random digraphs."""
    rng = np.random.default_rng(11)
    kinds = ["link_down", "link_up", "uav_lost", "set_gamma"]
    for trial in range(300):
        n = int(rng.integers(2, 10))
        mask = rng.random((n, n)) < rng.uniform(0.15, 0.6)
        edges = [(j, i) for i in range(n) for j in range(n) if i != j and mask[i, j]]
        if not edges:
            continue
        topo = Topology.from_edges(n, edges)
        events, lost = [], 0
        for q in range(int(rng.integers(1, 7))):
            kind = kinds[int(rng.integers(0, 4))]
            if kind == "uav_lost" and lost < n - 1:
                alive = sorted(set(range(n)) - {int(e.uav) for e in events if e.kind == kind})
                events.append(Event(time=q, kind=kind, uav=int(rng.choice(alive))))
                lost += 1
            elif kind in ("link_down", "link_up"):
                pick = rng.choice(len(edges), size=int(rng.integers(1, len(edges) + 1)))
                events.append(Event(time=q, kind=kind, edges=[edges[p] for p in set(pick)]))
            else:
                events.append(Event(time=q, kind="set_gamma", gamma=1.0))
        specs = [e.to_spec(f"events[{k}]") for k, e in enumerate(events)]
        pinned = [] if trial % 2 else sorted({int(u) for u in rng.choice(n, size=2)})
        got = [
            (int(c.event), [int(u) for u in c.uavs])
            for c in _core.cut_off_after_events(topo._core, specs, pinned)
        ]
        assert got == _replay_by_closure(topo, events, pinned), (n, edges, events, pinned)


def test_a_leader_is_the_root_when_it_is_pinned() -> None:
    """With a virtual leader pinned into both groups, the split graph holds the formation;
    pinned into one group only, the other is cut off."""
    sc = _split()
    sc.guidance.leader = Leader([0.0, 0.0, 500.0], [21.6, 31.2, 0.0], [0.1, 0, 0, 0.1, 0])
    assert not any(f.code == "no_spanning_tree" for f in check(sc))
    sc.guidance.leader.weights = np.array([0.1, 0, 0, 0, 0])
    found = [f for f in check(sc) if f.code == "no_spanning_tree"]
    assert _codes(found) == [("no_spanning_tree", "topology")]
    assert "UAVs 3, 4" in found[0].message


# ---------------------------------------------------------------- 2. ghosts
def test_lost_uav_with_an_explicit_infinite_max_age() -> None:
    sc = Scenario.paper()
    sc.events = [Event(time=100.0, kind="uav_lost", uav=3)]
    sc.comm.max_age = math.inf
    found = check(sc)
    assert _codes(found) == [("ghost_neighbour", "events[0]")]
    assert "UAV 4 (0-based)" in found[0].message  # U4 (index 4) hears U3 (index 3)
    sc.comm.max_age = 1.0
    assert check(sc) == []


def test_finite_range_with_an_infinite_max_age() -> None:
    sc = Scenario.paper()
    sc.comm.range = 50.0
    sc.comm.max_age = math.inf
    assert _codes(check(sc)) == [("ghost_neighbour", "comm.range")]
    sc.comm.max_age = 2.0
    assert check(sc) == []


def test_delay_without_dead_reckoning_is_information_only() -> None:
    sc = _short(Scenario.paper())
    sc.comm.delay = 0.3
    sc.comm.extrapolate = False
    found = check(sc)
    assert [(f.code, f.path, f.severity) for f in found] == [
        ("no_dead_reckoning", "comm.extrapolate", "info")
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UavformWarning)  # information is not issued
        assert uavform.simulate(sc).warnings == ()
    sc.comm.delay = 0.0
    assert check(sc) == []


# ---------------------------------------------------------------- 3. settings without effect
def _gust(sc: Scenario) -> None:
    sc.wind.gusts = [uavform.scenario.Gust(start=250.0, length=50.0, amplitude=[0, 3, 0])]


#: (what is set, the path it is found at, what makes it count).
NO_EFFECT: list[tuple[str, Callable[[Scenario], Any], str, Callable[[Scenario], Any]]] = [
    ("intensity", lambda s: setattr(s.turbulence, "intensity", "moderate"),
     "turbulence.intensity", lambda s: setattr(s.turbulence, "model", "dryden")),
    ("correlation", lambda s: setattr(s.turbulence, "correlation", "common"),
     "turbulence.correlation", lambda s: s.turbulence.read_tables("light")
     or setattr(s.turbulence, "model", "dryden")),
    ("K3", lambda s: setattr(s.sync, "K3", 0.5), "sync.K3",
     lambda s: setattr(s.sync, "mode", "estimator")),
    ("ge", lambda s: setattr(s.comm, "p_good_to_bad", 0.05), "comm.p_good_to_bad",
     lambda s: setattr(s.comm, "loss_model", "gilbert_elliott")),
    ("loss", lambda s: (setattr(s.comm, "loss_model", "gilbert_elliott"),
                        setattr(s.comm, "loss", 0.2)), "comm.loss",
     lambda s: setattr(s.comm, "loss_model", "bernoulli")),
    ("tau", lambda s: setattr(s.noise, "correlation_time", 20.0), "noise.correlation_time",
     lambda s: setattr(s.noise, "model", "gauss_markov")),
    ("Q", lambda s: setattr(s.servo, "Q_lon", np.eye(8)), "servo.Q_lon",
     lambda s: setattr(s.servo, "method", "lqr")),
    ("leader", lambda s: setattr(s.guidance, "leader",
                                 Leader([0, 0, 500.0], [21.6, 31.2, 0], [0.0] * 5)),
     "guidance.leader.weights",
     lambda s: setattr(s.guidance.leader, "weights", np.array([0.05, 0, 0, 0, 0]))),
    ("event", lambda s: s.events.append(Event(time=300.0, kind="set_gamma", gamma=5.0)),
     "events[0].time", lambda s: setattr(s, "duration", 400.0)),
    ("gust", _gust, "wind.gusts[0].start", lambda s: setattr(s, "duration", 400.0)),
]  # fmt: skip


@pytest.mark.parametrize(("set_it", "path", "make_it_count"),
                         [x[1:] for x in NO_EFFECT], ids=[x[0] for x in NO_EFFECT])  # fmt: skip
def test_setting_without_effect(
    set_it: Callable[[Scenario], Any], path: str, make_it_count: Callable[[Scenario], Any]
) -> None:
    sc = Scenario.paper()
    set_it(sc)
    found = [f for f in check(sc) if f.code == "no_effect"]
    assert [f.path for f in found] == [path]
    assert found[0].severity == "warning" and "has no effect" in found[0].message
    make_it_count(sc)
    assert [f for f in check(sc) if f.code == "no_effect"] == []


def test_moderate_turbulence_without_the_model_warns_when_it_flies() -> None:
    sc = _short(Scenario.paper())
    sc.turbulence.intensity = "moderate"
    with pytest.warns(UavformWarning, match=r"turbulence\.model = 'dryden'"):
        r = uavform.simulate(sc)
    assert [f.path for f in r.warnings] == ["turbulence.intensity"]
    assert not np.any(np.asarray(r.wind))  # it did fly still air


def test_explicit_gains_with_a_design_are_refused() -> None:
    sc = Scenario.paper()
    sc.servo.K_lon = np.zeros((2, 8))
    sc.servo.K_lat = np.zeros((2, 8))
    sc.servo.poles_lon = [-1.0] * 8
    with pytest.raises(ConfigError, match=r"^scenario\.servo\.poles_lon: not used with explicit"):
        sc.validate()
    d = Scenario.paper().to_dict()
    d["servo"].update(K_lon=np.zeros((2, 8)).tolist(), K_lat=np.zeros((2, 8)).tolist(),
                      Q_lat=np.eye(8).tolist())  # fmt: skip
    with pytest.raises(ConfigError, match=r"servo\.Q_lat: not used with explicit") as exc:
        Scenario.from_dict(d)
    assert exc.value.path == "scenario.servo.Q_lat"


# ---------------------------------------------------------------- 4. angles
def test_an_angle_in_degrees_in_a_radian_key() -> None:
    sc = Scenario.paper()
    sc.uavs[2].course = 88.0
    found = check(sc)
    assert _codes(found) == [("angle_in_degrees", "uavs[2].course")]
    assert "course_deg = 88" in found[0].message
    sc.uavs[2].course = -6.0  # within ±2π
    assert check(sc) == []
    d = Scenario.paper().to_dict()
    d["uavs"][0]["course"] = 88.0
    with pytest.warns(UavformWarning, match=r"uavs\[0\]\.course = 88 rad"):
        uavform.simulate(_short(Scenario.from_dict(d)))


def test_formation_axes_heading_in_degrees_is_refused() -> None:
    """The heading is turned into ground-frame offsets when the file is read, so a radian
    value beyond ±2π is refused there, naming the key and its degree form."""
    d = read_toml_paper()
    del d["formation"]["axes_heading_deg"]
    d["formation"]["axes_heading"] = 55.3
    with pytest.raises(ConfigError, match=r"formation\.axes_heading: 55\.3 rad is beyond") as e:
        Scenario.from_dict(d)
    assert "axes_heading_deg = 55.3" in str(e.value)
    d["formation"]["axes_heading"] = math.radians(55.3)
    assert Scenario.from_dict(d) == Scenario.paper()


def read_toml_paper() -> dict[str, Any]:
    from uavform._toml import read_toml

    with resources.as_file(resources.files("uavform") / "data" / "paper.toml") as p:
        return dict(read_toml(p))


# ---------------------------------------------------------------- 5. stability
def test_stability_verdicts_of_the_paper_scenario() -> None:
    """Margin −0.0465 1/s, time constant 21.5 s (docs/stability.md): stable over the
    paper's 200 s, marginal over 10 s; unstable with the paper's printed sign."""
    sc = Scenario.paper()
    rep = uavform.analyze_stability(sc)
    assert rep.verdict == "stable" and rep.duration == 200.0
    assert rep.time_constant == pytest.approx(1.0 / 0.04648, rel=1e-3)
    assert "stable, margin -0.0465 1/s (time constant 21.5 s)" in repr(rep)
    sc.duration = 10.0
    rep = uavform.analyze_stability(sc)
    assert rep.stable and rep.verdict == "marginal"
    assert "longer than the run's 10 s" in rep.summary()
    assert _codes(check(sc)) == [("marginal_stability", "topology")]
    sc.duration = 200.0
    sc.guidance.gamma = -6.0
    assert uavform.analyze_stability(sc).verdict == "unstable"
    assert _codes(check(sc)) == [("unstable", "guidance.gamma")]


def _ring(n: int, duration: float) -> Scenario:
    """n paper UAVs on a ring (each hears its two neighbours), in a line abreast 10 m apart,
    each displaced along the course by 5 cos(2πk/n) m: the shape of the ring's slowest
    mode (the eigenvector of its smallest non-zero Laplacian eigenvalue)."""
    sc = Scenario.paper()
    sc.noise.position_std = 0.0
    sc.duration = duration
    chi = math.radians(55.0)
    offsets = np.array([[0.0, 10.0 * k, 0.0] for k in range(n)])
    sc.formation = uavform.scenario.Formation(
        uavform.scenario.Formation.axes_to_ground(offsets, chi)
    )
    along = np.array([math.cos(chi), math.sin(chi), 0.0])
    shift = 5.0 * np.cos(2 * math.pi * np.arange(n) / n)
    pos = sc.formation.offsets + np.array([0.0, 0.0, 500.0]) + shift[:, None] * along
    sc.uavs = [uavform.scenario.UavInitial(p, 38.0, 0.0, chi) for p in pos]
    sc.topology = Topology.ring(n, weight=0.02)
    return sc


def test_a_long_ring_is_marginal_and_its_error_does_not_decay_within_the_run() -> None:
    """A ring of 60 UAVs: its slowest mode, in the block of the ring's smallest Laplacian
    eigenvalue 0.02·(2 − 2 cos 2π/60), has a time constant far beyond the 20 s run. The
    simulator agrees: started in that mode's shape, the formation error after 20 s is
    still more than half of its start (a time constant of 20 s would leave 1/e)."""
    sc = _ring(60, 20.0)
    rep = uavform.analyze_stability(sc)
    assert rep.stable and rep.verdict == "marginal" and rep.time_constant > 20.0
    found = check(sc)
    assert _codes(found) == [("marginal_stability", "topology")]
    with pytest.warns(UavformWarning, match="marginally stable"):
        r = uavform.simulate(sc)
    assert r.status == "ok"
    assert r.formation_error[-1] > 0.5 * r.formation_error[0]
    sc.duration = 20.0 * math.ceil(4 * rep.time_constant / 20.0)
    assert uavform.analyze_stability(sc).verdict == "stable"


def test_stability_is_skipped_where_the_analysis_does_not_apply() -> None:
    sc = Scenario.paper()
    sc.duration = 10.0  # marginal, if it were analysed
    sc.comm.delay = 0.1
    assert check(sc) == []
    sc = Scenario.paper()
    sc.duration = 10.0
    sc.sync.mode = "acceleration"
    assert check(sc) == []


# ---------------------------------------------------------------- the step API, Monte Carlo
def test_simulation_issues_at_construction_and_keeps_them() -> None:
    sc = _short(_split())
    with pytest.warns(UavformWarning, match="no directed spanning tree") as rec:
        sim = uavform.Simulation(sc)
    assert rec[0].filename == __file__
    sim.step(10)
    assert [f.code for f in sim.result().warnings] == ["no_spanning_tree"]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UavformWarning)  # nothing more while it runs
        assert sim.run().warnings == sim.result().warnings


def test_monte_carlo_issues_once_and_names_the_variant() -> None:
    sc = _short(Scenario.paper())
    variants = {"off": {}, "K3": {"sync.K3": 0.4}, "same": {}}
    with pytest.warns(UavformWarning) as rec:
        mc = uavform.monte_carlo(sc, 2, variants=variants, progress=False, workers=1)
    ours = [w.message.finding for w in rec if issubclass(w.category, UavformWarning)]  # type: ignore[union-attr]
    assert ours == list(mc.warnings)
    assert [f.path for f in mc.warnings] == ["sync.K3"]
    assert mc.warnings[0].message.startswith("variant 'K3': ")
    assert rec[0].filename == __file__
    sc.sync.K3 = 0.4  # in every variant: once, as it is
    with pytest.warns(UavformWarning):
        mc = uavform.monte_carlo(sc, 1, variants={"a": {}, "b": {}}, progress=False, workers=1)
    assert len(mc.warnings) == 1 and mc.warnings[0].message.startswith("sync.K3 = 0.4")


# ---------------------------------------------------------------- the command line
def test_run_prints_findings_and_the_stability_line(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    f = tmp_path / "split.toml"
    _short(_split(), 4.0).to_toml(f)
    assert main(["run", str(f)]) == 0
    cap = capsys.readouterr()
    lines = [x for x in cap.err.splitlines() if x.startswith("warning [")]
    assert len(lines) == 1 and lines[0].startswith("warning [no_spanning_tree] topology: ")
    assert "stability           unstable" in cap.out
    assert main(["run", "paper"]) == 0
    cap = capsys.readouterr()
    assert "warning [" not in cap.err
    assert "stability           stable, margin -0.0465 1/s (time constant 21.5 s)" in cap.out
    assert main(["run", "paper", "--delay", "0.1"]) == 0
    assert "stability           not analysed: comm.delay: 0.1 s, a radio that is not ideal" in (
        capsys.readouterr().out
    )


def test_stability_command_says_marginal(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    sc = Scenario.paper()
    sc.duration = 10.0
    f = tmp_path / "short.toml"
    sc.to_toml(f)
    assert main(["stability", str(f)]) == 0  # stable, though slower than the run
    cap = capsys.readouterr()
    assert "verdict             marginal" in cap.out
    assert "longer than the run's 10 s" in cap.out
    assert "warning [marginal_stability] topology: " in cap.err
    assert main(["stability", str(f), "--json"]) == 0
    assert '"verdict": "marginal"' in capsys.readouterr().out


def test_every_code_is_documented() -> None:
    text = (Path(__file__).resolve().parents[2] / "docs" / "scenarios.md").read_text()
    findings = text.split("## Findings", 1)[1]
    for code in CODES:
        assert f"`{code}`" in findings, code


def test_run_findings_are_remembered_and_skip_the_large_stability_analysis(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """simulate's findings: check()'s, computed once per scenario content, and without the
    O(n³) stability analysis beyond RUN_STABILITY_MAX_N UAVs (an info finding says so)."""
    from uavform import findings

    calls: list[bool] = []
    real = findings.check

    def counting(sc: uavform.Scenario, *, stability: bool = True) -> list[uavform.Finding]:
        calls.append(stability)
        return real(sc, stability=stability)

    monkeypatch.setattr(findings, "check", counting)
    monkeypatch.setattr(findings, "_RUN_CACHE", type(findings._RUN_CACHE)())  # empty
    sc = uavform.Scenario.paper()
    sc.duration = 7.0  # shorter than the 21.5 s time constant: marginal
    first = findings.run_findings(sc)
    assert first == real(sc) and [f.code for f in first] == ["marginal_stability"]
    assert findings.run_findings(sc.copy()) == first and calls == [True]  # remembered
    sc.duration = 200.0
    assert findings.run_findings(sc) == [] and calls == [True, True]  # new content, new check
    monkeypatch.setattr(findings, "RUN_STABILITY_MAX_N", 4)
    sc.duration = 7.0
    sc.guidance.gamma = 6.01  # another content than the remembered one
    found = findings.run_findings(sc)
    assert calls[-1] is False
    assert [(f.code, f.severity) for f in found] == [("stability_not_checked", "info")]
