"""Scenario.build: the shapes' geometry, the topologies' edges, the seeded perturbation,
bad input, the fields, and a built formation flying (docs/scenarios.md, "Builders")."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from uavform import ConfigError, Scenario, Topology
from uavform.scenario.build import shape_offsets


def _axes(sc: Scenario) -> np.ndarray:
    """The built slots in formation axes (x forward, y left, z up), read back from the
    ground-frame offsets with the formation's course (course 0: north = forward,
    east = right)."""
    g = np.asarray(sc.formation.offsets)
    return np.stack([g[:, 0], -g[:, 1], g[:, 2]], axis=1)


def _dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.asarray(a) - np.asarray(b), axis=-1)


# ---------------------------------------------------------------- shapes
@pytest.mark.parametrize("n", [1, 2, 7, 12])
def test_column(n: int) -> None:
    o = _axes(Scenario.build("column", n, spacing=8.0))
    assert o.shape == (n, 3)
    assert np.array_equal(o[0], [0, 0, 0])
    assert np.all(o[:, 1:] == 0.0)
    np.testing.assert_allclose(_dist(o[1:], o[:-1]), 8.0, rtol=1e-12)
    assert np.all(np.diff(o[:, 0]) < 0)  # each one behind the one before


@pytest.mark.parametrize("n", [1, 2, 3, 7, 8])
@pytest.mark.parametrize("half_angle", [math.radians(30), math.radians(45), math.pi / 2])
def test_v(n: int, half_angle: float) -> None:
    s = 5.0
    o = _axes(Scenario.build("v", n, spacing=s, half_angle=half_angle))
    assert o.shape == (n, 3)
    assert np.array_equal(o[0], [0, 0, 0])  # the leader at the apex
    assert np.all(o[:, 2] == 0.0)
    left, right = o[1::2], o[2::2]
    assert np.all(left[:, 1] > 0) and np.all(right[:, 1] < 0)
    # Mirror pairs: UAV 2r - 1 and 2r are each other's reflection in the x-z plane.
    m = len(right)
    np.testing.assert_allclose(right, left[:m] * [1, -1, 1], atol=1e-12)
    # Each arm: rank r at r s from the apex, at half_angle off the backward axis, s apart.
    for arm in (left, right):
        r = np.arange(1, len(arm) + 1)
        np.testing.assert_allclose(_dist(arm, [0, 0, 0]), r * s, rtol=1e-12)
        np.testing.assert_allclose(np.arctan2(np.abs(arm[:, 1]), -arm[:, 0]), half_angle,
                                   atol=1e-12)  # fmt: skip
        if len(arm) > 1:
            np.testing.assert_allclose(_dist(arm[1:], arm[:-1]), s, rtol=1e-12)
    # The paper's triangle: U2, U3 at (-4 cos 30°, ±2) for s = 4 (docs/scenarios.md).
    p = shape_offsets("v", 3, 4.0)
    np.testing.assert_allclose(
        p[1:, :2], [[-4 * math.cos(math.pi / 6), 2], [-4 * math.cos(math.pi / 6), -2]]
    )


@pytest.mark.parametrize("n", [1, 2, 5, 6])
def test_line_abreast(n: int) -> None:
    o = _axes(Scenario.build("line_abreast", n, spacing=3.0))
    assert np.array_equal(o[0], [0, 0, 0])
    assert np.all(o[:, [0, 2]] == 0.0)
    y = np.sort(o[:, 1])
    np.testing.assert_allclose(np.diff(y), 3.0, rtol=1e-12)
    if n % 2:
        assert y.sum() == pytest.approx(0.0, abs=1e-12)  # the leader in the middle
    np.testing.assert_allclose(o, shape_offsets("v", n, 3.0, math.pi / 2), atol=1e-12)


@pytest.mark.parametrize(
    ("n", "columns", "ranks"), [(9, None, 3), (10, None, 3), (12, 4, 3), (5, 1, 5)]
)
def test_grid(n: int, columns: int | None, ranks: int) -> None:
    s = 6.0
    o = _axes(Scenario.build("grid", n, spacing=s, columns=columns))
    c = math.ceil(math.sqrt(n)) if columns is None else columns
    assert np.array_equal(o[0], [0, 0, 0])  # front left corner
    assert o[:, 0].max() == 0.0 and o[:, 1].max() == 0.0
    assert len(np.unique(o[:, 0])) == ranks
    assert all(np.sum(o[:, 0] == x) <= c for x in np.unique(o[:, 0]))
    d = _dist(o[:, None, :], o[None, :, :]) + np.eye(n) * 1e9
    np.testing.assert_allclose(d.min(axis=1), s, rtol=1e-12)  # nearest neighbour s away
    assert np.all(np.isin(np.round(o[:, :2] / s, 12), np.arange(-n, 1)))  # on the lattice


@pytest.mark.parametrize("n", [2, 3, 7, 40])
def test_ring(n: int) -> None:
    s = 10.0
    o = _axes(Scenario.build("ring", n, spacing=s))
    radius = s / (2 * math.sin(math.pi / n))
    centre = np.array([-radius, 0.0, 0.0])
    assert np.array_equal(o[0], [0, 0, 0])  # at the front of the ring
    np.testing.assert_allclose(_dist(o, centre), radius, rtol=1e-12)
    np.testing.assert_allclose(_dist(o, np.roll(o, -1, axis=0)), s, rtol=1e-9)
    np.testing.assert_allclose(o.mean(axis=0), centre, atol=1e-9 * radius)
    # Symmetric about the forward axis: UAV k and n - k mirror each other.
    np.testing.assert_allclose(o[1:], o[:0:-1] * [1, -1, 1], atol=1e-9 * radius)
    if n > 2:
        assert o[1, 1] > 0  # numbered from the front towards the left


def test_single_uav_ring() -> None:
    sc = Scenario.build("ring", 1)
    assert sc.n == 1 and np.array_equal(sc.formation.offsets, [[0, 0, 0]])


def test_custom_offsets_and_course() -> None:
    off = np.array([[0, 0, 0], [-5, 5, 0], [-5, -5, 2.0]])
    # Course 90° (east): forward is east, left is north (G: north, east, up).
    sc = Scenario.build(off, 3, course=math.pi / 2, origin=[100, 200, 300])
    ref = np.array([[0, 0, 0], [5, -5, 0], [-5, -5, 2.0]])
    np.testing.assert_allclose(sc.formation.offsets, ref, atol=1e-12)
    np.testing.assert_allclose([u.position for u in sc.uavs], ref + [100, 200, 300], atol=1e-12)
    assert all(u.course == math.pi / 2 for u in sc.uavs)
    v = Scenario.build(off, 3, course=math.pi / 2, frame="velocity")
    assert v.formation.frame == "velocity"
    np.testing.assert_array_equal(v.formation.offsets, off)


def test_uavs_start_at_trim_on_their_slots() -> None:
    sc = Scenario.build("v", 5, course=0.7, trim_airspeed=40.0, trim_altitude=800.0)
    pos = np.array([u.position for u in sc.uavs])
    np.testing.assert_allclose(pos - pos[0], sc.formation.offsets - sc.formation.offsets[0],
                               atol=1e-12)  # fmt: skip
    np.testing.assert_array_equal(pos[0], [0, 0, 800.0])
    assert {(u.airspeed, u.flight_path_angle, u.course) for u in sc.uavs} == {(40.0, 0.0, 0.7)}
    # The slot offsets' forward axis points along the course.
    fwd = -(sc.formation.offsets[1] + sc.formation.offsets[2]) / 2
    assert math.atan2(fwd[1], fwd[0]) == pytest.approx(0.7)


# ---------------------------------------------------------------- topologies
def _adjacency_reference(n: int, kind: str, k: int = 1) -> np.ndarray:
    """a[i, j] = 1 where i hears j, from the definition, entry by entry."""
    a = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            if i == j:
                continue
            d = min(abs(i - j), n - abs(i - j))
            hears = {"chain": j == i - 1, "star": j == 0, "complete": True,
                     "ring": 1 <= d <= k}[kind]  # fmt: skip
            a[i, j] = float(hears)
    return a


_TOPOLOGIES = [("chain", "chain", 1), ("star", "star", 1), ("complete", "complete", 1),
               ("ring", "ring", 1), (("ring", 2), "ring", 2), (("ring", 4), "ring", 4)]  # fmt: skip


@pytest.mark.parametrize("n", [1, 2, 3, 6, 11])
@pytest.mark.parametrize(("topology", "kind", "k"), _TOPOLOGIES)
def test_topology_edges(n: int, topology: object, kind: str, k: int) -> None:
    sc = Scenario.build("line_abreast", n, topology=topology, weight=0.05)
    t = sc.topology
    a = _adjacency_reference(n, kind, k)
    np.testing.assert_array_equal(t.adjacency, 0.05 * a)
    indeg = a.sum(axis=1)
    np.testing.assert_allclose(np.diag(t.laplacian), 0.05 * indeg)
    assert t.has_spanning_tree()
    roots = t.spanning_tree_roots()
    if kind in ("chain", "star"):
        assert roots == [0]
        assert indeg[0] == 0 and np.all(indeg[1:] == 1)
    else:
        assert roots == list(range(n))  # every UAV reaches every other
        if kind == "ring" and n > 2 * k + 1:
            assert np.all(indeg == 2 * k)
        if kind == "complete":
            assert len(t.edges) == n * (n - 1)


def test_topology_given() -> None:
    t = Topology.from_edges(4, [(0, 1), (1, 2), (2, 3), (3, 0)], 0.1)
    sc = Scenario.build("column", 4, topology=t)
    assert sc.topology == t


def test_ring_builder_unchanged() -> None:
    """Topology.ring with chords, against the definition (i hears i ± 1 and i ± chords)."""
    for n in (1, 2, 5, 9):
        for chords in ((), (2,), (2, 3), (4,)):
            a = np.zeros((n, n))
            for i in range(n):
                for step in (1, *chords):
                    for j in ((i + step) % n, (i - step) % n):
                        if j != i:
                            a[i, j] = 0.3
            np.testing.assert_array_equal(Topology.ring(n, 0.3, chords).adjacency, a)


def test_ring_of_2000() -> None:
    sc = Scenario.build("ring", 2000, spacing=10.0, topology="ring")
    assert sc.n == 2000 and len(sc.topology.edges) == 4000
    o = np.asarray(sc.formation.offsets)
    np.testing.assert_allclose(_dist(o, np.roll(o, -1, axis=0)), 10.0, rtol=1e-9)


# ---------------------------------------------------------------- perturbation
def test_perturbation_reproducible() -> None:
    a = Scenario.build("grid", 16, perturb=2.0, seed=7)
    b = Scenario.build("grid", 16, perturb=2.0, seed=7)
    c = Scenario.build("grid", 16, perturb=2.0, seed=8)
    exact = Scenario.build("grid", 16)
    pa = np.array([u.position for u in a.uavs])
    assert a == b and a.hash() == b.hash()
    assert a != c
    assert not np.array_equal(pa, np.array([u.position for u in exact.uavs]))
    assert np.array_equal(a.formation.offsets, exact.formation.offsets)
    assert a.topology == exact.topology


def test_perturbation_statistics() -> None:
    n, sigma = 3000, 2.5
    exact = np.array([u.position for u in Scenario.build("column", n).uavs])
    moved = np.array([u.position for u in Scenario.build("column", n, perturb=sigma, seed=3).uavs])
    d = moved - exact
    # Normal, zero mean, sigma per axis: 9000 samples give the std to about 1.5 %.
    assert np.std(d, axis=0) == pytest.approx([sigma] * 3, rel=0.05)
    assert np.abs(d.mean(axis=0)).max() < 4 * sigma / math.sqrt(n)


# ---------------------------------------------------------------- fields and bad input
def test_fields() -> None:
    noise = uavform.scenario.Noise(position_std=0.5)
    sc = Scenario.build("v", 3, duration=50.0, dt=0.01, plant="point_mass",
                        guidance={"gamma": 5.0}, noise=noise)  # fmt: skip
    assert (sc.duration, sc.dt, sc.plant, sc.guidance.gamma, sc.noise.position_std) == (
        50.0, 0.01, "point_mass", 5.0, 0.5)  # fmt: skip
    # A built scenario is an ordinary one: its file reads back equal.
    assert Scenario.from_dict(sc.to_dict()) == sc


@pytest.mark.parametrize(
    ("kwargs", "path", "match"),
    [
        ({"shape": "triangle"}, "shape", "triangle"),
        ({"n": 0}, "n", ">= 1"),
        ({"n": -2}, "n", ">= 1"),
        ({"n": 2.5}, "n", "integer"),
        ({"n": True}, "n", "integer"),
        ({"shape": np.zeros((4, 2))}, "shape", r"\(5, 3\)"),
        ({"shape": np.zeros((3, 3))}, "shape", r"\(5, 3\)"),
        ({"shape": [[0, 0, 0]] * 4 + [[0, 0, np.nan]]}, "shape", "finite"),
        ({"topology": Topology.ring(4)}, "topology", "4 UAVs, but n = 5"),
        ({"topology": "mesh"}, "topology", "mesh"),
        ({"topology": ("ring", 0)}, "topology[1]", ">= 1"),
        ({"topology": ("star", 2)}, "topology", "ring"),
        ({"spacing": -1.0}, "spacing", "> 0"),
        ({"spacing": 0.0}, "spacing", "> 0"),
        ({"spacing": math.inf}, "spacing", "finite"),
        ({"weight": 0.0}, "weight", "> 0"),
        ({"perturb": -1.0}, "perturb", ">= 0"),
        ({"perturb": 1.0, "seed": 1.5}, "seed", "integer"),
        ({"half_angle": 2.0}, "half_angle", "pi/2"),
        ({"shape": "column", "half_angle": 0.5}, "half_angle", "only with shape = 'v'"),
        ({"columns": 2}, "columns", "only with shape = 'grid'"),
        ({"seed": -1}, "seed", ">= 0"),
        ({"seed": "x"}, "seed", "integer"),
        ({"course": "north"}, "course", "number"),
        ({"frame": "body"}, "frame", "ground"),
        ({"origin": [0, 0]}, "origin", "3 numbers"),
        ({"gama": 5.0}, "gama", "fields: .*guidance"),
        ({"uavs": []}, "uavs", "not a scenario field"),
        ({"duration": -1.0}, "scenario.duration", "duration"),
        ({"guidance": {"gama": 1.0}}, "guidance.gama", "unknown key"),
    ],
)
def test_bad_input(kwargs: dict, path: str, match: str) -> None:
    args = {"shape": "v", "n": 5, **kwargs}
    with pytest.raises(ConfigError, match=match) as exc:
        Scenario.build(args.pop("shape"), args.pop("n"), **args)
    assert exc.value.path == path
    assert str(exc.value).startswith(path)


def test_grid_columns_bad() -> None:
    with pytest.raises(ConfigError) as exc:
        Scenario.build("grid", 5, columns=0)
    assert exc.value.path == "columns"


# ---------------------------------------------------------------- flight
def test_built_v_of_7_flies_and_settles() -> None:
    """A V of 7 on the chain, 3 m off its slots: the analysis calls it stable and the run
    settles, the formation error falling at the rate of the slowest mode."""
    sc = Scenario.build("v", 7, spacing=10.0, topology="chain", perturb=3.0, seed=1,
                        duration=500.0)  # fmt: skip
    rep = uavform.analyze_stability(sc)
    assert rep.stable and rep.max_real_part < -0.02
    r = uavform.simulate(sc, seed=1)
    assert r.status == "ok"
    e = r.formation_error
    assert e[0] > 3.0
    assert r.settling_time is not None and r.settling_time < 300.0
    assert e[-1] < 1e-4 * e[0]
    # The chain's Laplacian is one Jordan block (every eigenvalue 0.02): the error first
    # grows (each follower inherits its predecessor's error), then decays as
    # t^(n-2) exp(margin t). Late in the run its log-slope is the margin plus (n - 2)/t.
    late = r.time >= 300.0
    rate = np.polyfit(r.time[late], np.log(e[late]), 1)[0]
    assert 1.5 * rep.max_real_part < rate < rep.max_real_part + 5 / 300.0


@pytest.mark.parametrize("topology", ["star", "ring", ("ring", 2), "complete"])
def test_built_v_settles_on_every_topology(topology: object) -> None:
    sc = Scenario.build("v", 7, topology=topology, perturb=3.0, seed=2, duration=200.0)
    assert uavform.analyze_stability(sc).stable
    r = uavform.simulate(sc, seed=1)
    assert r.status == "ok"
    assert r.settling_time is not None and r.formation_error[-1] < 1e-2 * r.formation_error[0]


def test_stability_boundary_of_the_complete_graph() -> None:
    """The complete graph's Laplacian eigenvalue is n a: at dt = 0.02 s the sampled loop of
    the paper's gains is stable for n a < 0.1695, so up to n = 8 at a = 0.02 (the continuous
    analysis allows n a < 0.2389, n = 11). The simulator follows the sampled verdict: 8 UAVs
    settle, 9 do not."""

    def build(n: int) -> Scenario:
        return Scenario.build("v", n, topology="complete", perturb=1.0, seed=1, duration=300.0)

    for n, cont, samp in ((8, True, True), (9, True, False), (11, True, False), (12, False, False)):
        sc = build(n)
        assert uavform.analyze_stability(sc).stable is cont
        assert uavform.analyze_stability(sc, sampled=True).stable is samp
    ok = uavform.simulate(build(8), seed=1)
    assert ok.status == "ok" and ok.formation_error[-1] < 1e-3 * ok.formation_error[0]
    bad = uavform.simulate(build(9), seed=1)
    e, t = bad.formation_error, bad.time
    assert bad.settling_time is None
    assert e[-1] > e[0] and e[-1] > 1.5 * e[np.searchsorted(t, 150.0)]  # growing


# (topology, n, continuous verdict, sampled verdict at dt = 0.02 s): the edges of the
# table in docs/scenarios.md ("Which builder formations the paper's gains keep stable").
_TABLE = [
    ("star", 40, True, True), ("chain", 40, True, True),
    ("ring", 60, True, True), (("ring", 2), 60, True, True),
    (("ring", 3), 8, True, True), (("ring", 3), 9, True, False), (("ring", 3), 17, True, True),
    (("ring", 3), 30, True, False), (("ring", 4), 8, True, True), (("ring", 4), 9, True, False),
    (("ring", 4), 40, True, False),
]  # fmt: skip


@pytest.mark.parametrize(("topology", "n", "cont", "samp"), _TABLE)
def test_stability_table(topology: object, n: int, cont: bool, samp: bool) -> None:
    sc = Scenario.build("line_abreast", n, topology=topology)
    assert uavform.analyze_stability(sc).stable is cont
    assert uavform.analyze_stability(sc, sampled=True).stable is samp


def test_margin_is_the_laplacian_bound() -> None:
    """For a real Laplacian eigenvalue λ the paper's gains are stable for λ below 0.2389
    (continuous) and 0.1695 (sampled at 0.02 s): two UAVs hearing each other with weight
    λ/2 have the single non-zero eigenvalue λ."""

    def margin(lam: float, sampled: bool) -> float:
        t = Topology.from_edges(2, [(0, 1), (1, 0)], lam / 2)
        sc = Scenario.build("column", 2, topology=t)
        return uavform.analyze_stability(sc, sampled=sampled).max_real_part

    for bound, sampled in ((0.2389, False), (0.1695, True)):
        assert margin(bound * 0.999, sampled) < 0 < margin(bound * 1.001, sampled)
    assert margin(1e-3, False) == pytest.approx(-2.07e-3, rel=0.01)


def test_shape_does_not_change_the_spectrum() -> None:
    """Ground-frame offsets cancel in every relative term: the margin is the topology's."""
    margins = {
        uavform.analyze_stability(Scenario.build(shape, 12, topology=("ring", 2))).max_real_part
        for shape in ("v", "line_abreast", "column", "grid", "ring")
    }
    assert len(margins) == 1


def test_topology_builders_bad_input() -> None:
    for bad in (0, -1, 2.0, True):
        for make in (Topology.chain, Topology.star, Topology.complete, Topology.ring):
            with pytest.raises(ValueError, match="topology: n must be an integer >= 1"):
                make(bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="chord 0"):
        Topology.ring(5, chords=[0])
    with pytest.raises(ValueError, match="weight"):
        Topology.chain(3, weight=-1.0)


def test_chain_amplifies_what_the_star_does_not() -> None:
    """The chain's Laplacian is one Jordan block: a start error grows along it before it
    decays, more with every UAV; the star (same eigenvalues) never grows (docs/scenarios.md)."""

    def fly(topology: str, n: int, paper_law: bool = False) -> uavform.SimulationResult:
        sc = Scenario.build("column", n, topology=topology, perturb=1.0, seed=1, duration=600.0)
        sc.guidance.reference_anti_windup = not paper_law
        return uavform.simulate(sc, seed=1)

    short, long_ = fly("chain", 5), fly("chain", 10)
    assert short.status == long_.status == "ok"
    amp5 = short.formation_error.max() / short.formation_error[0]
    amp10 = long_.formation_error.max() / long_.formation_error[0]
    assert 1.0 < amp5 < 2.0 and amp10 > 5.0
    # The anti-windup (the default) carries 12 UAVs through the amplification; the paper's
    # law loses the last one, and the default too loses one of 17.
    twelve = fly("chain", 12)
    assert twelve.status == "ok" and twelve.formation_error.max() > 20 * twelve.formation_error[0]
    assert fly("chain", 12, paper_law=True).status == "diverged"
    assert fly("chain", 17).status == "diverged"
    star = fly("star", 12)
    assert star.status == "ok" and star.formation_error.max() <= star.formation_error[0] * (
        1 + 1e-9
    )
    assert star.settling_time is not None and star.settling_time < 40.0
