"""Stability analysis of the whole formation (docs/stability.md): direct versus decomposed
spectra, the verdict against the simulator, the point-mass limit against Yu, Chen & Cao
(2010), the paper scenario and E1, critical γ, the CLI, the figure and bad inputs."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import maximum_bipartite_matching, reverse_cuthill_mckee
from uavform.cli import main
from uavform.scenario import Formation, Leader, Scenario, UavInitial
from uavform.stability import (
    RIGID_MOTION_COUNT,
    analyze_stability,
    closed_loop_model,
    consensus_condition,
    critical_gamma,
    formation_matrix,
    laplacian_eigenvalues,
    stability_margins,
)
from uavform.topology import Topology


# --------------------------------------------------------------------------- helpers
def matched_within(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    """True if the multisets a and b can be paired one-to-one with every |a_i − b_j| <= tol
    (a perfect matching in the bipartite graph of close pairs)."""
    if a.shape != b.shape:
        return False
    close = csr_matrix(np.abs(a[:, None] - b[None, :]) <= tol)
    return bool(np.all(maximum_bipartite_matching(close, perm_type="column") >= 0))


def random_edges(rng: np.random.Generator, n: int, p_extra: float) -> dict[tuple[int, int], float]:
    """A random digraph with a directed spanning tree: (j, i) -> weight, i hears j."""
    order = rng.permutation(n)
    edges: dict[tuple[int, int], float] = {}
    for k in range(1, n):
        edges[(int(order[rng.integers(k)]), int(order[k]))] = 0.5 + rng.random()
    for i in range(n):
        for j in range(n):
            if i != j and (j, i) not in edges and rng.random() < p_extra:
                edges[(j, i)] = 0.5 + rng.random()
    return edges


def formation_scenario(
    rng: np.random.Generator,
    n: int,
    edges: dict[tuple[int, int], float],
    scale: float,
    gamma: float,
    conversion: str = "kinematic",
    sync: str = "off",
    plant: str = "linear",
) -> Scenario:
    """n UAVs near their slots on a random common course, no noise, saturation off."""
    sc = Scenario.paper()
    chi = float(rng.uniform(-math.pi, math.pi))
    slots = rng.uniform(-15.0, 15.0, (n, 3)) * np.array([1.0, 1.0, 0.3]) + [0.0, 0.0, 500.0]
    sc.uavs = [
        UavInitial(
            slots[i] + rng.uniform(-3.0, 3.0, 3),
            38.0 + float(rng.uniform(-0.5, 0.5)),
            math.radians(rng.uniform(-0.5, 0.5)),
            chi + math.radians(rng.uniform(-2.0, 2.0)),
        )
        for i in range(n)
    ]
    sc.formation = Formation(slots)
    sc.topology = Topology.from_edges(n, [(j, i, scale * w) for (j, i), w in sorted(edges.items())])
    sc.guidance.gamma = gamma
    sc.guidance.conversion = conversion
    sc.sync.mode = sync
    sc.plant = plant
    sc.noise.position_std = 0.0
    sc.servo.saturation = False
    return sc


@pytest.fixture(scope="module")
def paper() -> Scenario:
    sc = Scenario.paper()
    sc.noise.position_std = 0.0
    return sc


# --------------------------------------------------------------------------- paper, E1
@pytest.mark.parametrize("method", ["decomposed", "direct"])
def test_paper_stable_at_6_unstable_at_printed_sign(paper: Scenario, method: str) -> None:
    ok = analyze_stability(paper, method)
    assert ok.stable and ok.has_spanning_tree and ok.max_real_part < -0.01
    assert ok.reason.startswith("Stable")
    assert ok.spanning_tree_roots == [0, 1, 2]
    assert ok.eigenvalues.size == 5 * 22 and ok.states_per_uav == 22
    assert np.array_equal(ok.rigid_motion_eigenvalues, np.zeros(RIGID_MOTION_COUNT))
    assert (ok.method, ok.gamma, ok.plant, ok.conversion, ok.sync_mode) == (
        method, 6.0, "linear", "kinematic", "off")  # fmt: skip
    e1 = analyze_stability(paper, method, gamma=-6.0)  # Eq. (2) as printed (E1)
    assert not e1.stable and e1.max_real_part > 0.1
    assert "positive real part" in e1.reason
    assert e1.critical_eigenvalue is not None and e1.critical_eigenvalue.real > 0.1


def test_no_spanning_tree_is_not_stable_and_says_so(paper: Scenario) -> None:
    sc = paper.copy()
    # U1, U2 hear only each other; U3 hears nobody; U4, U5 hear U3 and each other.
    sc.topology = Topology.from_edges(5, [(0, 1), (1, 0), (2, 4), (4, 3), (3, 4)], 0.02)
    for method in ("decomposed", "direct"):
        r = analyze_stability(sc, method)
        assert not r.has_spanning_tree and not r.stable
        assert "no directed spanning tree" in r.reason and "{0, 1}; {2}" in r.reason
        assert r.spanning_tree_roots == []
    dec = analyze_stability(sc)
    # Two structural zeros of L, each with its own λ = 0 block: 6 extra zeros, margin 0.
    assert np.count_nonzero(laplacian_eigenvalues(sc.topology) == 0) == 2
    assert np.count_nonzero(dec.eigenvalues == 0) == 2 * RIGID_MOTION_COUNT
    assert dec.max_real_part == 0.0
    assert critical_gamma(sc) is None
    assert math.isinf(consensus_condition(sc.topology))


def test_paper_critical_gamma(paper: Scenario) -> None:
    g = critical_gamma(paper, 0.0, 100.0)
    assert g is not None and 1.5 < g < 6.0  # docs/scenarios.md: γ = 1.5 is unstable
    assert analyze_stability(paper, gamma=g).stable
    assert not analyze_stability(paper, gamma=g - 1e-3).stable
    assert not analyze_stability(paper, gamma=1.5).stable
    # The margin is not monotone in γ: too much velocity gain destabilizes again.
    margins = stability_margins(paper, [6.0, 60.0], [1.0])[:, 0]
    assert margins[0] < 0 < margins[1]
    assert critical_gamma(paper, 10.0, 20.0) == 10.0  # already stable at the low end
    assert critical_gamma(paper, 40.0, 100.0) is None


# --------------------------------------------------------------------------- direct = decomposed
DIRECT_CASES = [
    # (n, conversion, sync, plant)
    (2, "kinematic", "off", "linear"),
    (5, "integrated", "estimator", "linear"),
    (9, "kinematic", "estimator", "linear"),
    (14, "integrated", "off", "linear"),
    (30, "kinematic", "off", "linear"),
    (30, "integrated", "estimator", "linear"),
    (12, "kinematic", "off", "point_mass"),
    (30, "kinematic", "estimator", "point_mass"),
]


@pytest.mark.parametrize(
    ("n", "conversion", "sync", "plant"),
    DIRECT_CASES,
    ids=[f"n{c[0]}-{c[1]}-{c[2]}-{c[3]}" for c in DIRECT_CASES],
)
def test_direct_matches_decomposed(n: int, conversion: str, sync: str, plant: str) -> None:
    rng = np.random.default_rng([5, n, len(sync), len(plant)])
    scale = float(rng.uniform(0.005, 0.1)) if plant == "linear" else float(rng.uniform(0.3, 2))
    sc = formation_scenario(rng, n, random_edges(rng, n, 0.2), scale, float(rng.uniform(-4, 12)),
                            conversion, sync, plant)  # fmt: skip
    if sync == "estimator":  # distinct estimator poles (the default pair is a double pole)
        sc.sync.K3, sc.sync.K4 = 0.25, 0.012
    dec = analyze_stability(sc, "decomposed")
    dire = analyze_stability(sc, "direct")
    assert dec.eigenvalues.size == dire.eigenvalues.size == n * dec.states_per_uav
    assert matched_within(dec.eigenvalues, dire.eigenvalues, 1e-8 * dec.spectral_radius)
    assert dire.deflation_residual < 1e-13
    assert dec.stable == dire.stable
    assert dec.max_real_part == pytest.approx(dire.max_real_part, abs=1e-8 * dec.spectral_radius)
    # Every decomposed eigenvalue is tagged with the Laplacian eigenvalue of its block.
    assert np.all(dec.laplacian_index[RIGID_MOTION_COUNT:] >= 0)
    assert np.all(dire.laplacian_index == -1)


def test_direct_matches_lapack_on_the_raw_formation_matrix(paper: Scenario) -> None:
    """Independent check with LAPACK (numpy) on the undeflated A_all: the six rigid-motion
    eigenvalues come out as a ~sqrt(eps) cloud around 0 (2×2 Jordan blocks), the rest
    match."""
    a_all = formation_matrix(paper)
    ours = analyze_stability(paper, "direct").eigenvalues
    lapack = np.linalg.eigvals(a_all)
    cloud = lapack[np.argsort(np.abs(lapack))[:RIGID_MOTION_COUNT]]
    assert np.abs(cloud).max() < 1e-5
    rest = lapack[np.argsort(np.abs(lapack))[RIGID_MOTION_COUNT:]]
    cost = np.abs(ours[RIGID_MOTION_COUNT:, None] - rest[None, :])
    r, c = linear_sum_assignment(cost)
    # The paper's Laplacian has a defective double eigenvalue (0.06 in two components),
    # so its blocks are only accurate to ~sqrt(eps) in any dense solver.
    assert cost[r, c].max() < 1e-6


def test_course_of_the_equilibrium_does_not_matter(paper: Scenario) -> None:
    ref = analyze_stability(paper)
    for course in (0.965, -2.0, 3.0):
        r = analyze_stability(paper, course=course)
        assert matched_within(r.eigenvalues, ref.eigenvalues, 1e-9 * ref.spectral_radius)
        m = closed_loop_model(paper, course)
        assert np.allclose(m.H @ m.G, np.eye(3), atol=1e-12)


# --------------------------------------------------------------------------- verdict vs simulation
# Random (topology, weight scale, γ) cases, linear plant, no noise, saturation off, run at
# the scenario's dt = 0.02 s for 300 s. Cases are kept only away from the boundary: the
# margin of the continuous analysis and that of the sampled loop the simulator runs
# (analyze_stability(..., sampled=True)) have the same sign and are below −0.025 1/s
# (stable: a 100× decay needs −ln(0.01)/300 s = 0.015 1/s plus the transient) or above
# +0.01 1/s (unstable). Near-boundary and sampling-sensitive cases are dropped here and
# examined in test_sampling_explains_the_high_gain_disagreements.
STABLE_BELOW, UNSTABLE_ABOVE = -0.025, 0.01


def _verdict_case(seed: int) -> tuple[Scenario, float, float]:
    rng = np.random.default_rng([2024, seed])
    n = int(rng.integers(3, 8))
    edges = random_edges(rng, n, 0.3)
    scale = float(10 ** rng.uniform(-2.3, -0.7))
    gamma = float(rng.uniform(-3.0, 15.0))
    sc = formation_scenario(rng, n, edges, scale, gamma, ("kinematic", "integrated")[seed % 2],
                            ("off", "off", "estimator")[seed % 3])  # fmt: skip
    sc.duration, sc.record_every = 300.0, 50
    cont = analyze_stability(sc).max_real_part
    samp = analyze_stability(sc, sampled=True).max_real_part
    return sc, cont, samp


def _select_verdict_cases(count: int) -> list[Any]:
    out = []
    for seed in range(400):
        sc, cont, samp = _verdict_case(seed)
        if all(m < STABLE_BELOW for m in (cont, samp)) or all(
            m > UNSTABLE_ABOVE for m in (cont, samp)
        ):
            word = "stable" if cont < 0 else "unstable"
            ident = (f"seed{seed}-n{sc.n}-{sc.guidance.conversion}-{sc.sync.mode}-"
                     f"g{sc.guidance.gamma:.2f}-{word}{cont:+.3f}")  # fmt: skip
            out.append(pytest.param(seed, id=ident))
        if len(out) == count:
            break
    return out


VERDICT_CASES = _select_verdict_cases(60)


@pytest.mark.parametrize("seed", VERDICT_CASES)
def test_verdict_agrees_with_simulation(seed: int, record_property: Any) -> None:
    sc, cont, samp = _verdict_case(seed)
    report = analyze_stability(sc)
    record_property("case", {"n": sc.n, "gamma": sc.guidance.gamma, "margin": cont,
                             "sampled_margin": samp, "edges": sc.topology.edges})  # fmt: skip
    run = uavform.simulate(sc)
    fe = run.formation_error
    if report.stable:
        assert run.status == "ok", run.reason
        assert fe[-1] <= 0.01 * fe[0], f"formation error {fe[0]:.3g} -> {fe[-1]:.3g} m"
    else:
        assert run.status == "diverged" or fe[-1] > fe[0], f"{fe[0]:.3g} -> {fe[-1]:.3g} m"


def test_enough_verdict_cases_of_both_kinds() -> None:
    stable = sum("-stable" in p.id for p in VERDICT_CASES)
    unstable = sum("-unstable" in p.id for p in VERDICT_CASES)
    assert stable + unstable == len(VERDICT_CASES) >= 50 and stable >= 15 and unstable >= 15


# Seeds of _verdict_case (0–119 scanned) where the continuous verdict "stable" disagrees
# with the simulator at dt = 0.02 s; seed 17 (continuous margin −0.003) is left out only
# because its decay is too slow to show within 300 s at the fine step.
SAMPLING_SENSITIVE = [72, 86, 115, 117]


@pytest.mark.parametrize("seed", SAMPLING_SENSITIVE)
def test_sampling_explains_the_high_gain_disagreements(seed: int) -> None:
    """High velocity gain: the continuous analysis says stable, the simulator at
    dt = 0.02 s grows. The sampled analysis says unstable, and with a finer step the
    simulator converges as the continuous analysis predicts."""
    sc, cont, samp = _verdict_case(seed)
    assert cont < 0 < samp
    coarse = uavform.simulate(sc)
    assert coarse.status == "diverged" or coarse.formation_error[-1] > coarse.formation_error[0]
    fine = sc.copy()
    fine.dt, fine.record_every = 0.00125, 800
    sampled_fine = analyze_stability(fine, sampled=True).max_real_part
    assert abs(sampled_fine - cont) < 0.2 * abs(samp - cont)  # O(dt) towards continuous
    run = uavform.simulate(fine)
    assert run.status == "ok" and run.formation_error[-1] < 0.2 * run.formation_error[0]


# --------------------------------------------------------------------------- point mass, YCC
def test_consensus_condition_hand_computed() -> None:
    # Directed 3-cycle, weight w: λ = w (1 − e^{±2πi/3}) = w (3/2 ∓ i √3/2), so the bound is
    # (3/4) w² / ((3/2) w · 3 w²) = 1 / (6 w).
    for w in (1.0, 0.25):
        cyc = Topology.from_edges(3, [(0, 1), (1, 2), (2, 0)], w)
        assert consensus_condition(cyc) == pytest.approx(1.0 / (6.0 * w), rel=1e-12)
    assert consensus_condition(Topology.ring(6, 0.3)) == 0.0  # undirected: real spectrum
    lam = laplacian_eigenvalues(Topology.from_edges(3, [(0, 1), (1, 2), (2, 0)], 1.0))
    assert lam[0] == 0 and np.allclose(
        np.sort_complex(lam[1:]), [1.5 - 0.75**0.5 * 1j, 1.5 + 0.75**0.5 * 1j]
    )


def test_point_mass_agrees_with_yu_chen_cao() -> None:
    """1,000 random digraphs with a spanning tree and a complex Laplacian spectrum (a real
    spectrum gives the bound 0, where "5% below" is not defined): stable 5% above the
    bound on γ, not stable 5% below, for the point-mass plant (ideal inner loop)."""
    rng = np.random.default_rng(1010)
    base = Scenario.paper()
    base.plant = "point_mass"
    base.noise.position_std = 0.0
    checked = 0
    while checked < 1000:
        n = int(rng.integers(3, 11))
        edges = random_edges(rng, n, float(rng.uniform(0.05, 0.5)))
        topo = Topology.from_edges(n, [(j, i, 0.4 * w) for (j, i), w in sorted(edges.items())])
        bound = consensus_condition(topo)
        assert math.isfinite(bound)
        if bound < 1e-9:
            continue
        sc = base.copy()
        sc.uavs = [UavInitial(np.array([5.0 * i, 0.0, 500.0]), 38.0) for i in range(n)]
        sc.formation = Formation(np.zeros((n, 3)))
        sc.topology = topo
        g = math.sqrt(bound)
        above = analyze_stability(sc, gamma=1.05 * g)
        below = analyze_stability(sc, gamma=0.95 * g)
        assert above.stable, (n, topo.edges, g, above.reason)
        assert not below.stable, (n, topo.edges, g, below.reason)
        checked += 1


def test_point_mass_critical_gamma_is_the_square_root_of_the_bound() -> None:
    cyc = Topology.from_edges(4, [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2)], 0.7)
    sc = Scenario.paper()
    sc.plant = "point_mass"
    sc.uavs, sc.formation, sc.topology = sc.uavs[:4], Formation(np.zeros((4, 3))), cyc
    g = critical_gamma(sc, 0.0, 10.0, xtol=1e-9)
    assert g == pytest.approx(math.sqrt(consensus_condition(cyc)), abs=1e-7)
    assert analyze_stability(sc).states_per_uav == 6


# --------------------------------------------------------------------------- margins, figure
def test_margins_grid_matches_point_analyses(paper: Scenario) -> None:
    gammas, scales = np.array([-6.0, 2.0, 6.0, 30.0]), np.array([0.5, 1.0, 3.0])
    grid = stability_margins(paper, gammas, scales)
    assert grid.shape == (4, 3)
    for i, g in enumerate(gammas):
        for j, s in enumerate(scales):
            sc = paper.copy()
            sc.topology = paper.topology.scaled(s)
            assert grid[i, j] == pytest.approx(analyze_stability(sc, gamma=g).max_real_part,
                                               abs=1e-12)  # fmt: skip


def test_stability_map_figure(paper: Scenario) -> None:
    from uavform.plots import stability_map

    fig = stability_map(paper, np.linspace(-8, 30, 12), np.geomspace(0.1, 10, 8))
    ax_map, ax_eig, cbar = fig.axes  # the colourbar's axes are added last
    assert "γ" in ax_map.get_xlabel() and "[s]" in ax_map.get_xlabel()
    assert "weight scale" in ax_map.get_ylabel()
    assert "1/s" in cbar.get_ylabel()
    assert "Re" in ax_eig.get_xlabel() and "Im" in ax_eig.get_ylabel()
    assert "stable" in ax_eig.get_title()


# --------------------------------------------------------------------------- CLI
def _cli(argv: list[str]) -> int:
    return main(argv)


def test_cli_paper_json_and_exit_codes(tmp_path: Path, capsys: Any) -> None:
    assert _cli(["stability", "paper", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["stable"] is True and out["spanning_tree_roots"] == [0, 1, 2]
    assert 1.5 < out["critical_gamma"] < 6.0 and out["max_real_part"] < 0
    assert len(out["eigenvalues"]) == 110
    sc = Scenario.paper()
    sc.guidance.gamma = -6.0
    path = tmp_path / "e1.toml"
    sc.to_toml(path)
    assert _cli(["stability", str(path)]) == 1
    text = capsys.readouterr().out
    assert "NOT stable" in text and "critical gamma" in text and "spanning-tree roots" in text
    assert _cli(["stability", str(tmp_path / "missing.toml")]) == 2
    sc.plant = "nonlinear"
    sc.to_toml(path)
    assert _cli(["stability", str(path)]) == 2
    assert "plant" in capsys.readouterr().err


# --------------------------------------------------------------------------- bad input
def test_bad_inputs_name_the_field(paper: Scenario) -> None:
    cases: list[tuple[str, Any]] = []
    sc = paper.copy()
    sc.plant = "nonlinear"
    cases.append(("plant = 'nonlinear'", lambda: analyze_stability(sc)))
    sa = paper.copy()
    sa.sync.mode = "acceleration"
    cases.append(("sync.mode = 'acceleration'", lambda: analyze_stability(sa)))
    sf = paper.copy()
    sf.formation.frame = "velocity"
    cases.append(("formation.frame", lambda: analyze_stability(sf)))
    sl = paper.copy()
    # A leader on a straight path is analysed (docs/stability.md); a planned path is not.
    turn = uavform.scenario.Segment("turn", duration=60.0, rate=0.05)
    sl.guidance.leader = Leader(np.zeros(3), np.array([38.0, 0, 0]), np.ones(5), [turn])
    cases.append(("guidance.leader.trajectory", lambda: analyze_stability(sl)))
    sb = paper.copy()
    sb.guidance.speed_max = 37.0
    cases.append(("speed_min/max", lambda: analyze_stability(sb)))
    # A radio that is not ideal, and events, change the loop: never analysed as if the
    # network were ideal (a 3 s delay was called stable). A random one is refused (by the
    # covariance, any radio); a deterministic one is analysed from the lifted loop over it
    # (tests/python/test_radio_stability.py).
    radios: list[tuple[str, Any]] = [
        ("comm.period: 0.1 s", lambda c: setattr(c, "period", 0.1)),
        ("comm.delay: 0.3 s", lambda c: setattr(c, "delay", 0.3)),
        ("comm.jitter: 0.01 s", lambda c: setattr(c, "jitter", 0.01)),
        ("comm.loss: 0.7", lambda c: setattr(c, "loss", 0.7)),
        ("comm.range: 500 m", lambda c: setattr(c, "range", 500.0)),
        ("comm.max_age: 1 s", lambda c: setattr(c, "max_age", 1.0)),
    ]
    deterministic = ("comm.period", "comm.delay", "comm.max_age")
    for needle, edit in radios:
        sr = paper.copy()
        edit(sr.comm)
        cases.append((needle, lambda sr=sr: uavform.noise_covariance(sr)))
        if needle.startswith(deterministic):
            assert analyze_stability(sr).radio is not None
            continue
        cases.append((needle, lambda sr=sr: analyze_stability(sr)))
        with pytest.raises(uavform.ConfigError) as refused:
            analyze_stability(sr)
        assert refused.value.path == needle.split(":")[0]
    se = Scenario.from_dict(
        {**paper.to_dict(), "events": [{"kind": "set_gamma", "time": 50.0, "gamma": 1.0}]}
    )
    cases.append(("events: an event list is not supported", lambda: analyze_stability(se)))
    ideal = paper.copy()
    ideal.comm.period = 0.02  # every step: the ideal network
    assert analyze_stability(ideal).stable
    cases.append(("method", lambda: analyze_stability(paper, "eig")))
    cases.append(("gamma", lambda: analyze_stability(paper, gamma=math.nan)))
    cases.append(("low < high", lambda: critical_gamma(paper, 5.0, 5.0)))
    cases.append(("samples", lambda: critical_gamma(paper, 0.0, 5.0, samples=1)))
    cases.append(("weights_scale", lambda: stability_margins(paper, [1.0], [0.0])))
    cases.append(("gammas", lambda: stability_margins(paper, [], [1.0])))
    for needle, call in cases:
        with pytest.raises(ValueError, match=None) as exc:
            call()
        assert needle in str(exc.value), (needle, str(exc.value))
    with pytest.raises(TypeError):
        consensus_condition("ring")  # type: ignore[arg-type]
    with pytest.raises(TypeError):
        analyze_stability(object())  # type: ignore[arg-type]


@pytest.mark.parametrize("case", ["ring", "lattice", "two_rings", "random"])
def test_large_undirected_spectra_by_the_band_solver_match_the_closed_form_and_lapack(
    case: str,
) -> None:
    """An undirected block of 256 UAVs or more goes to the band solver when reverse
    Cuthill–McKee puts it in a narrow band (uavform/_spectrum.py), its structural zero kept
    exact: a ring with chords against its circulant closed form, a lattice and two rings
    (two source components: two exact zeros) against numpy's dense solver, and a random graph
    (no narrow band: the dense path) too."""
    from uavform import _spectrum

    rng = np.random.default_rng(3)
    w = 0.02
    if case == "ring":
        n, top = 600, Topology.ring(600, weight=w, chords=[2, 5])
        k = np.arange(n)
        closed = sum(2 * w * (1 - np.cos(2 * np.pi * k * s / n)) for s in (1, 2, 5))
        reference = np.sort(closed)
    else:
        if case == "lattice":
            side = 20
            n = side * side
            edges = [(r * side + c, r * side + c + 1) for r in range(side) for c in range(side - 1)]
            edges += [
                (r * side + c, (r + 1) * side + c) for r in range(side - 1) for c in range(side)
            ]
        elif case == "two_rings":
            n = 520
            edges = [(i, (i + 1) % 260) for i in range(260)]
            edges += [(260 + i, 260 + (i + 1) % 260) for i in range(260)]
        else:
            n = 300
            edges = [(i, (i + 1) % n) for i in range(n)]
            edges += [(int(a), int(b)) for a, b in rng.integers(0, n, (900, 2)) if a != b]
        both = {(a, b) for a, b in edges} | {(b, a) for a, b in edges}
        top = Topology.from_edges(n, [(a, b, w) for a, b in sorted(both)])
        reference = np.sort(np.linalg.eigvalsh(top.laplacian))
    got = laplacian_eigenvalues(top)
    assert np.all(got.imag == 0)
    zeros = 2 if case == "two_rings" else 1
    assert np.all(got.real[:zeros] == 0.0)  # the structural zeros exact, first
    assert np.allclose(np.sort(got.real), reference, rtol=0, atol=1e-12)
    lap = top.laplacian
    i, j = np.nonzero(lap)
    banded = case != "random"
    rank = np.argsort(reverse_cuthill_mckee(csr_matrix(lap), True))
    assert (np.max(np.abs(rank[i] - rank[j])) <= _spectrum.BAND_FRACTION * n) == banded


def test_a_laplacian_too_large_for_memory_is_refused_before_it_is_allocated() -> None:
    """The analysis solves the Laplacian's blocks dense: a 100,000-UAV ring's (the 80 GB
    matrix, its block and the solver's copies) is refused with the bytes it needs."""
    top = Topology.ring(100_000, weight=0.02, chords=[2])
    needs = r"topology: the stability analysis of 100000 UAVs solves the Laplacian as dense "
    with pytest.raises(uavform.ConfigError, match=needs + r"n x n blocks, about 480000000000 "):
        laplacian_eigenvalues(top)
