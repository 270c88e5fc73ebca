"""The delay margin (docs/design.md): the closed form of the double integrator, the
simulator either side of it, and the two ways of placing the delay."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from uavform import NotStableError, Scenario, Topology
from uavform.stability import laplacian_eigenvalues


def _closed_form(topology: Topology, gamma: float) -> float:
    """Yu, Chen & Cao (2010): ẍ = −μ(x + γẋ)(t − τ): τ* = min over μ ≠ 0 of
    (arctan(γ ω_μ) − |arg μ|)/ω_μ, ω_μ² = (γ²|μ|² + √(γ⁴|μ|⁴ + 4|μ|²))/2."""
    mus = laplacian_eigenvalues(topology)
    out = math.inf
    for mu in mus[np.abs(mus) > 0.0]:
        a = abs(mu)
        w = math.sqrt((gamma**2 * a**2 + math.sqrt(gamma**4 * a**4 + 4 * a**2)) / 2)
        out = min(out, (math.atan(gamma * w) - abs(np.angle(mu))) / w)
    return out


def test_point_mass_on_random_graphs_matches_the_closed_form() -> None:
    rng = np.random.default_rng(7)
    checked = 0
    while checked < 12:
        n = int(rng.integers(3, 9))
        mask = rng.random((n, n)) < 0.4
        edges = [(j, i) for i in range(n) for j in range(n) if i != j and mask[i, j]]
        if not edges:
            continue
        weights = rng.uniform(0.01, 0.3, len(edges))
        topo = Topology.from_edges(
            n, [(j, i, float(w)) for (j, i), w in zip(edges, weights, strict=True)]
        )
        if not topo.has_spanning_tree():
            continue
        gamma = float(rng.uniform(2.0, 12.0))
        sc = Scenario.build("line_abreast", n, topology=topo, plant="point_mass", duration=10.0)
        sc.guidance.gamma = gamma
        expected = _closed_form(topo, gamma)
        if not expected > 0.0:
            continue  # not stable without delay: the closed form's condition fails
        got = uavform.delay_margin(sc, placement="all")
        assert got.tau == pytest.approx(expected, rel=1e-6), (n, edges, gamma)
        checked += 1


def _decay_rate(r: uavform.SimulationResult) -> float:
    """The slope of log(formation error) over the second half of the run [1/s], from the
    peaks of successive windows (an oscillating decay is judged by its envelope)."""
    half = r.time >= r.time[-1] / 2
    t, e = r.time[half], r.formation_error[half]
    windows = np.array_split(np.arange(t.size), 12)
    peaks = np.array([e[w].max() for w in windows])
    times = np.array([t[w[np.argmax(e[w])]] for w in windows])
    return float(np.polyfit(times, np.log(peaks), 1)[0])


def _delayed(sc: Scenario, tau: float, placement: str) -> Scenario:
    out = sc.copy()
    out.noise.position_std = 0.0
    out.comm.delay = tau
    out.comm.placement = placement
    out.comm.max_age = math.inf  # the loop analysed holds every message
    return out


@pytest.mark.parametrize("scale", [1.0, 0.5, 2.0])
def test_the_simulator_settles_below_the_margin_and_not_above(scale: float) -> None:
    sc = Scenario.paper()
    sc.topology = sc.topology.scaled(scale)
    sc.duration = 1200.0
    sc.record_every = 25
    tau = uavform.delay_margin(sc, placement="all").tau
    below = uavform.simulate(_delayed(sc, 0.8 * tau, "all"))
    above = uavform.simulate(_delayed(sc, 1.25 * tau, "all"))
    assert below.status == "ok" and _decay_rate(below) < 0.0
    assert above.status == "diverged" or _decay_rate(above) > 0.0


def test_dead_reckoning_margin_against_the_simulator() -> None:
    sc = Scenario.paper()
    sc.plant = "point_mass"
    sc.duration = 1500.0
    sc.record_every = 25
    d = uavform.delay_margin(sc)  # the paper's comm: transmitted, dead reckoning
    assert d.placement == "transmitted" and d.extrapolate
    below = uavform.simulate(_delayed(sc, 0.8 * d.tau, "transmitted"))
    above = uavform.simulate(_delayed(sc, 1.25 * d.tau, "transmitted"))
    assert below.status == "ok" and _decay_rate(below) < 0.0
    assert above.status == "diverged" or _decay_rate(above) > 0.0


def test_transmitted_without_dead_reckoning_agrees_with_the_root_count() -> None:
    import uavform.delay as D

    sc = Scenario.paper()
    sc.comm.extrapolate = False
    d = uavform.delay_margin(sc)
    assert not d.extrapolate and d.frequency is not None
    spec = D.build_spec(sc)
    A, B, K, _, _ = D._loop(spec)
    adj = sc.topology.adjacency
    A0 = np.kron(np.eye(sc.n), A) - np.kron(np.diag(adj.sum(1)), B @ K)
    R = D._Resolvent(A0, np.kron(adj, B))
    K1 = np.kron(np.eye(sc.n), K)
    assert D._rhp_roots(R, K1, 0.98 * d.tau) == 0
    assert D._rhp_roots(R, K1, 1.02 * d.tau) > 0


def test_refusals_name_what_is_wrong() -> None:
    sc = Scenario.paper()
    with pytest.raises(ValueError, match="placement"):
        uavform.delay_margin(sc, placement="some")
    big = Scenario.build("line_abreast", 50, topology="chain", plant="point_mass")
    with pytest.raises(ValueError, match="transmitted.*dense"):
        uavform.delay_margin(big, placement="transmitted")
    led = Scenario.build("line_abreast", 50, topology="chain", plant="point_mass")
    led.guidance.leader = uavform.scenario.Leader([0.0, 0, 500], [38.0, 0, 0], [0.1] * 50)
    with pytest.raises(ValueError, match="leader.*dense"):
        uavform.delay_margin(led, placement="all")
    sc.guidance.gamma = -6.0  # the paper's printed sign: unstable
    with pytest.raises(NotStableError, match="not stable without delay"):
        uavform.delay_margin(sc)


def _led(plant: str, weights: list[float]) -> Scenario:
    sc = Scenario.paper()
    sc.plant = plant
    chi = math.radians(55.3)
    sc.guidance.leader = uavform.scenario.Leader(
        [20.0, 0.0, 500.0], [38 * math.cos(chi), 38 * math.sin(chi), 0.0], weights
    )
    return sc


def _pinned_closed_form(topology: Topology, gamma: float, b: float) -> float:
    """The double integrator pinned alike, ``all``: per Laplacian eigenvalue μ ≠ 0,
    s² + b(1 + γs) + μ(1 + γs)e^{−sτ} = 0. At s = jω the moduli give ω⁴ + (b²γ² − 2b −
    |μ|²γ²) ω² + b² − |μ|² = 0, and e^{−jωτ} = −(b − ω² + jbγω)/(μ(1 + jγω)) the delay."""
    mus = laplacian_eigenvalues(topology)
    out = math.inf
    for mu in mus[np.abs(mus) > 0.0]:
        a = abs(mu)
        for w2 in np.roots([1.0, b * b * gamma**2 - 2 * b - a * a * gamma**2, b * b - a * a]):
            if abs(w2.imag) > 1e-12 or w2.real <= 0.0:
                continue
            w = math.sqrt(w2.real)
            c = -(b - w * w + 1j * b * gamma * w) / (mu * (1 + 1j * gamma * w))
            out = min(out, (-np.angle(c)) % (2 * math.pi) / w)
    return out


def test_a_leader_pinning_every_uav_alike_matches_the_closed_form() -> None:
    for b, gamma in [(0.05, 6.0), (0.2, 3.0), (0.5, 8.0)]:
        sc = _led("point_mass", [b] * 5)
        sc.guidance.gamma = gamma
        got = uavform.delay_margin(sc, placement="all")
        assert got.laplacian_eigenvalue is None
        expected = _pinned_closed_form(sc.topology, gamma, b)
        assert got.tau == pytest.approx(expected, rel=1e-6), (b, gamma)


@pytest.mark.parametrize("placement", ["all", "transmitted"])
def test_leader_delay_margin_against_the_simulator(placement: str) -> None:
    sc = _led("point_mass", [0.1, 0.0, 0.0, 0.0, 0.0])
    sc.duration, sc.record_every = 600.0, 25  # below: 1e-8 m at 600 s, still decaying
    d = uavform.delay_margin(sc, placement=placement)
    assert math.isfinite(d.tau)
    below = uavform.simulate(_delayed(sc, 0.8 * d.tau, placement))
    above = uavform.simulate(_delayed(sc, 1.25 * d.tau, placement))
    assert below.status == "ok" and _decay_rate(below) < 0.0
    assert above.status == "diverged" or _decay_rate(above) > 0.0


def test_the_dense_sweep_on_the_all_matrices_is_the_decomposed_one() -> None:
    """``all`` without a leader through the dense loop (A0 = I ⊗ A, B1 = −L ⊗ B) against
    the per-eigenvalue sweep, on the paper graph and a random digraph."""
    import uavform.delay as D

    rng = np.random.default_rng(3)
    edges = [(j, i, float(rng.uniform(0.02, 0.2))) for i in range(6) for j in range(6)
             if i != j and rng.random() < 0.35]  # fmt: skip
    topo = Topology.from_edges(6, edges)
    assert topo.has_spanning_tree()
    for sc in (Scenario.paper(), Scenario.build("line_abreast", 6, topology=topo)):
        sc.plant = "point_mass"
        spec = D.build_spec(sc)
        dense = D._dense(spec, sc, "all", False)
        assert dense[0] == pytest.approx(D._all(spec, sc)[0], rel=1e-7)


def test_the_sampled_margin_is_in_whole_steps_near_the_continuous_one() -> None:
    sc = Scenario.paper()
    cont = uavform.delay_margin(sc, placement="all")
    d = uavform.delay_margin(sc, placement="all", sampled=True)
    assert d.sampled and d.steps is not None and d.tau == pytest.approx(d.steps * sc.dt)
    assert abs(d.tau - cont.tau) < 0.03 * cont.tau  # the hold's lag: 1.46 s against 1.442 s
    below = sc.copy()
    below.comm.placement, below.comm.delay, below.comm.max_age = (
        "all",
        (d.steps - 1) * sc.dt,
        math.inf,
    )
    assert uavform.analyze_stability(below).stable
    assert "sampled: 73 steps" in d.summary()
