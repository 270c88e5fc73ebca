"""Stability over a deterministic radio (docs/stability.md, "A radio with a period and a
delay"): the lifted sampled loop against the ideal radio's sampled analysis, a companion
matrix of the delayed difference equation, a plain step-by-step recursion of the radio's
rules, the continuous delay margin, and the simulator."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import uavform
from scipy.optimize import linear_sum_assignment
from uavform import Scenario, Topology
from uavform.radio_loop import margin, radio_loop, radio_stability
from uavform.stability import laplacian_eigenvalues


def _radio(sc: Scenario, **comm: object) -> Scenario:
    out = sc.copy()
    out.noise.position_std = 0.0
    for key, value in comm.items():
        setattr(out.comm, key, value)
    return out


# --------------------------------------------------------------------------- the ideal radio
@pytest.mark.parametrize("plant", ["linear", "point_mass"])
@pytest.mark.parametrize("sync", ["off", "estimator"])
def test_a_message_every_step_without_delay_is_the_sampled_loop(plant: str, sync: str) -> None:
    sc = Scenario.paper()
    sc.plant, sc.sync.mode = plant, sync
    sc.comm.period = sc.dt  # every step, stated: the lifted loop is then the one-step map
    ref = uavform.analyze_stability(sc, sampled=True)
    got = radio_stability(sc)
    assert got.max_real_part == pytest.approx(ref.max_real_part, rel=1e-9)
    assert got.verdict == ref.verdict == "stable"
    assert got.eigenvalues.size == ref.eigenvalues.size  # no message is held
    assert got.rigid_motion_eigenvalues.size == 6 and got.deflation_residual < 1e-14
    assert got.sampled and got.method == "lifted"


def test_the_sampled_factors_are_those_of_the_coupling() -> None:
    """B^d K = M^d (asserted when the loop is built) and the one-step map is I ⊗ F − L ⊗ M^d."""
    from uavform import _core
    from uavform.spec import build_spec

    sc = Scenario.paper()
    sc.sync.mode = "estimator"
    loop = radio_loop(sc)
    d = _core.sample_uav(build_spec(sc), 0.0)
    Md = np.asarray(d.M(sc.guidance.gamma))
    assert np.allclose(loop.B @ loop.K, Md, rtol=0, atol=1e-14)
    A_all = np.kron(np.eye(sc.n), np.asarray(d.F)) - np.kron(sc.topology.laplacian, Md)
    assert np.allclose(loop.monodromy, A_all, rtol=0, atol=1e-14)


# --------------------------------------------------------------------------- a delay, P = 1
def _companion_margin(topology: Topology, gamma: float, dt: float, delay: int) -> float:
    """The point mass with placement all: per axis s_{k+1} = F s_k − μ b kᵀ s_{k−D} in each
    Laplacian block μ ≠ 0, F = [[1, dt], [0, 1]], b = (dt²/2, dt), k = (1, γ) (the exact
    zero-order hold of ρ'' = a), as a companion matrix of the D + 1 states s_k … s_{k−D}."""
    F = np.array([[1.0, dt], [0.0, 1.0]])
    bk = np.outer([dt * dt / 2, dt], [1.0, gamma])
    best = -math.inf
    for mu in laplacian_eigenvalues(topology):
        if mu == 0:
            continue
        C = np.zeros((2 * (delay + 1), 2 * (delay + 1)), dtype=complex)
        C[:2, :2] = F
        C[:2, 2 * delay :] -= mu * bk
        for r in range(delay):
            C[2 * (r + 1) : 2 * (r + 2), 2 * r : 2 * r + 2] = np.eye(2)
        z = np.linalg.eigvals(C)
        best = max(best, math.log(float(np.abs(z).max())) / dt)
    return best


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_delay_of_whole_steps_matches_the_companion_matrix(seed: int) -> None:
    rng = np.random.default_rng(seed)
    while True:
        n = int(rng.integers(3, 6))
        edges = [(j, i, float(rng.uniform(0.2, 0.8))) for i in range(n) for j in range(n)
                 if i != j and rng.random() < 0.5]  # fmt: skip
        topo = Topology.from_edges(n, edges) if edges else None
        if topo is not None and topo.has_spanning_tree():
            break
    sc = Scenario.build("line_abreast", n, topology=topo, plant="point_mass", duration=100.0)
    sc.guidance.gamma = float(rng.uniform(2.0, 6.0))
    sc.comm.placement = "all"
    for delay in (1, 4, 9):
        sc.comm.delay = delay * sc.dt
        expected = _companion_margin(topo, sc.guidance.gamma, sc.dt, delay)
        got = uavform.analyze_stability(sc)
        assert got.radio is not None and got.sampled
        assert got.max_real_part == pytest.approx(expected, rel=1e-7, abs=1e-9), (seed, delay)


def test_the_sampled_delay_margin_is_the_continuous_one_less_the_hold() -> None:
    """Point mass, placement all, a message every step: the margin changes sign within one
    step of the continuous delay margin τ* (uavform.delay_margin), and it is negative at
    0.8 τ*, positive at 1.25 τ*. (The zero-order hold adds about dt/2 of lag.)"""
    sc = Scenario.paper()
    sc.plant = "point_mass"
    sc.comm.placement = "all"
    sc.topology = sc.topology.scaled(10.0)  # τ* ≈ 0.42 s: about 21 steps
    tau = uavform.delay_margin(sc, placement="all").tau
    dt = sc.dt

    def at(steps: int) -> float:
        x = sc.copy()
        x.comm.delay = steps * dt
        return margin(x)

    assert at(round(0.8 * tau / dt)) < 0.0 < at(round(1.25 * tau / dt))
    d = math.floor(tau / dt)
    lo, hi = at(d - 1), at(d)
    if hi < 0.0:  # the crossing is in the next step
        lo, hi, d = hi, at(d + 1), d + 1
    assert lo < 0.0 < hi
    crossing = (d - 1 + lo / (lo - hi)) * dt  # interpolated between the steps
    assert tau - dt < crossing < tau


# --------------------------------------------------------------------------- the radio's rules
def _plain_period_map(sc: Scenario, F: np.ndarray, B: np.ndarray, Ky: np.ndarray,
                      Cy: np.ndarray, KL: np.ndarray) -> np.ndarray:  # fmt: skip
    """The map over one period of the state (x at the period's start; the broadcasts of the
    m periods before, full messages), from a step-by-step run of the rules of
    docs/network.md written out plainly: broadcast at k mod P = 0, the link's delivery at
    k_s + D, the newest delivered message used (hold) or only at its delivery (drop), its
    position dead-reckoned with its age (transmitted) or set against the receiver's own
    broadcast of k_s (all)."""
    c, dt, n, nx = sc.comm, sc.dt, sc.n, F.shape[0]
    P = max(1, round(c.period / dt))
    delays = {(j, i): round(c.delay / dt) for j, i, _ in sc.topology.edges}
    for link in c.links:
        delays[tuple(link.edge)] = round(link.delay / dt)
    m = max([math.ceil(D / P) for D in delays.values()], default=0)
    w = {(j, i): a for j, i, a in sc.topology.edges}
    pin = np.zeros(n) if sc.guidance.leader is None else sc.guidance.leader.weights
    size = n * nx + m * n * 6
    out = np.zeros((size, size))
    for col in range(size):
        z = np.zeros(size)
        z[col] = 1.0
        x = z[: n * nx].reshape(n, nx).copy()
        sent = {-(r + 1) * P: z[n * nx + r * n * 6 : n * nx + (r + 1) * n * 6].reshape(n, 6)
                for r in range(m)}  # fmt: skip
        for k in range(P):
            if k % P == 0:
                sent[k] = x @ Cy.T
            u = -(x @ KL.T) * pin[:, None]
            for (j, i), D in delays.items():
                ks = P * math.floor((k - D) / P)
                if c.on_loss == "drop" and k - ks != D:
                    continue
                yj = sent[ks][j]
                if c.placement == "all":
                    diff = sent[ks][i] - yj
                else:
                    yhat = yj.copy()
                    if c.extrapolate:
                        yhat[:3] += (k - ks) * dt * yj[3:]
                    diff = Cy @ x[i] - yhat
                u[i] -= w[(j, i)] * (Ky @ diff)
            x = x @ F.T + u @ B.T
        out[: n * nx, col] = x.ravel()
        for r in range(m):
            out[n * nx + r * n * 6 : n * nx + (r + 1) * n * 6, col] = sent[-r * P].ravel()
    return out


def _point_mass_factors(dt: float, gamma: float) -> tuple[np.ndarray, ...]:
    """ρ'' = a held over the step, per axis: F, B, and K_y, C_y of the message (ρ, v)."""
    eye = np.eye(3)
    F = np.block([[eye, dt * eye], [0 * eye, eye]])
    B = np.vstack([dt * dt / 2 * eye, dt * eye])
    Ky = np.hstack([eye, gamma * eye])
    return F, B, Ky, np.eye(6), np.hstack([eye, gamma * eye])


RADIOS = [
    dict(period=0.1, delay=0.0),
    dict(period=0.1, delay=0.06),
    dict(period=0.1, delay=0.14, on_loss="drop"),
    dict(period=0.1, delay=0.14, extrapolate=False),
    dict(period=0.1, delay=0.2, placement="all"),
    dict(period=0.1, delay=0.14, placement="all", on_loss="drop"),
    dict(period=0.06, delay=0.1, links=[uavform.scenario.comm.Link((1, 2), delay=0.04)]),
    dict(period=0.04, delay=0.08, leader=True),
]


@pytest.mark.parametrize("radio", RADIOS, ids=lambda r: ",".join(f"{k}={v}" for k, v in r.items()))
def test_the_period_map_is_that_of_the_radio_rules(radio: dict) -> None:
    """The lifted loop's eigenvalues are the plain period map's, less zeros: the plain map
    keeps whole messages, whose parts that nobody reads again are exact zeros (computed as a
    cloud of nilpotent blocks)."""
    sc = Scenario.paper()
    sc.plant = "point_mass"
    sc.topology = sc.topology.scaled(5.0)
    radio = dict(radio)
    if radio.pop("leader", False):
        sc.guidance.leader = uavform.scenario.Leader([0.0, 0, 500], [38.0, 0, 0],
                                                     [0.3, 0, 0, 0.2, 0])  # fmt: skip
    for key, value in radio.items():
        setattr(sc.comm, key, value)
    F, B, Ky, Cy, KL = _point_mass_factors(sc.dt, sc.guidance.gamma)
    plain = np.linalg.eigvals(_plain_period_map(sc, F, B, Ky, Cy, KL))
    loop = radio_loop(sc)
    lifted = np.linalg.eigvals(loop.monodromy)
    cost = np.abs(lifted[:, None] - plain[None, :])
    r, c = linear_sum_assignment(cost)
    assert cost[r, c].max() < 1e-6  # the rigid motion's Jordan blocks: ~1e-8
    rest = np.delete(plain, c)
    assert rest.size == plain.size - lifted.size and np.all(np.abs(rest) < 1e-4)
    rep = radio_stability(sc)
    z = np.exp(rep.critical_eigenvalue * loop.period_time)
    assert np.abs(plain - z).min() < 1e-8


# --------------------------------------------------------------------------- the simulator
def _small_start(sc: Scenario, eps: float) -> Scenario:
    """Table 1's initial errors scaled by eps about the formation's mean (a linear run)."""
    out = sc.copy()
    off = out.formation.offsets
    p = np.array([u.position for u in out.uavs])
    c = (p - off).mean(axis=0)
    V = np.mean([u.airspeed for u in out.uavs])
    chi = np.mean([u.course for u in out.uavs])
    for i, u in enumerate(out.uavs):
        u.position = c + off[i] + eps * (p[i] - off[i] - c)
        u.airspeed = V + eps * (u.airspeed - V)
        u.course = chi + eps * (u.course - chi)
        u.flight_path_angle = eps * u.flight_path_angle
    return out


def _envelope_rate(
    r: uavform.SimulationResult, lo: float, hi: float, after: float, jordan: bool = False
) -> float:
    """The slope [1/s] of log(formation error) fitted through the maxima of 20 s windows that
    lie between lo and hi [m], after the time ``after`` (an oscillating decay is judged by
    its envelope); ``jordan``: of log(error / t), for a mode in a Jordan block of two, whose
    error grows as t·e^{λt}."""
    t, e = np.asarray(r.time), np.asarray(r.formation_error)
    peaks, times = [], []
    for a in np.arange(after, t[-1] - 20.0 + 1e-9, 20.0):
        w = np.flatnonzero((t >= a) & (t < a + 20.0))
        k = w[np.argmax(e[w])]
        if lo < e[k] < hi:
            peaks.append(e[k])
            times.append(t[k])
    assert len(peaks) >= 8, "too few windows to fit"
    y = np.log(peaks) - (np.log(times) if jordan else 0.0)
    return float(np.polyfit(times, y, 1)[0])


@pytest.mark.parametrize(
    ("radio", "duration"),
    [
        (dict(period=0.1, delay=0.3), 600.0),  # hold, transmitted, dead reckoning
        (dict(period=0.1, delay=0.3, on_loss="drop"), 2000.0),
        (dict(period=0.2, delay=1.0), 600.0),
    ],
    ids=["p0.1-d0.3", "p0.1-d0.3-drop", "p0.2-d1"],
)
def test_the_simulated_formation_decays_at_the_predicted_rate(radio: dict, duration: float) -> None:
    sc = _radio(Scenario.paper(), **radio)
    sc.duration, sc.record_every = duration, 5
    rep = uavform.analyze_stability(sc)
    assert rep.stable and rep.radio is not None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = uavform.simulate(sc)
    assert run.status == "ok"
    rate = _envelope_rate(run, 1e-6, 0.1, after=100.0)
    assert rate == pytest.approx(rep.max_real_part, rel=0.1)


def test_a_radio_the_analysis_calls_unstable_grows_in_the_simulator() -> None:
    """Placement all, a message every 0.2 s, 2 s late: margin ≈ +0.038 1/s, from a start
    small enough for the run to stay linear. The critical eigenvalue is double, from the
    paper graph's defective Laplacian eigenvalue 0.06 (docs/stability.md §6): the error
    grows as t·e^{λt} (its plain log-slope over 120–270 s is 0.042)."""
    sc = _radio(_small_start(Scenario.paper(), 1e-7), period=0.2, delay=2.0, placement="all")
    sc.duration, sc.record_every = 500.0, 5
    rep = uavform.analyze_stability(sc)
    assert rep.verdict == "unstable" and rep.max_real_part > 0.02
    crit = rep.critical_eigenvalue
    assert crit is not None and np.sum(np.abs(rep.eigenvalues - crit) < 1e-6) == 2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        run = uavform.simulate(sc)
    assert run.formation_error.max() > 1e4 * run.formation_error[0]
    rate = _envelope_rate(run, 1e-8, 1.0, after=100.0, jordan=True)
    assert rate == pytest.approx(rep.max_real_part, rel=0.1)


# --------------------------------------------------------------------------- the interface
def test_the_other_analyses_run_on_the_lifted_loop() -> None:
    sc = _radio(Scenario.paper(), period=0.1, delay=0.3)
    lifted = uavform.critical_gamma(sc, 0.0, 10.0, samples=21)
    ideal = uavform.critical_gamma(Scenario.paper(), 0.0, 10.0, samples=21, sampled=True)
    assert lifted is not None and ideal is not None and lifted > ideal  # the radio costs
    assert margin(sc, gamma=lifted + 1e-3) < 0.0 < margin(sc, gamma=lifted - 1e-3)
    grid = uavform.stability.stability_margins(sc, [6.0], [1.0])
    assert grid[0, 0] == pytest.approx(uavform.analyze_stability(sc).max_real_part, rel=1e-12)
    led = sc.copy()
    led.guidance.leader = uavform.scenario.Leader([0.0, 0, 500], [38.0, 0, 0], [0.1, 0, 0, 0, 0])
    b = uavform.critical_leader_gain(led, samples=21)
    assert b is not None
    assert uavform.analyze_stability(led).rigid_motion_eigenvalues.size == 0


@pytest.mark.parametrize(
    ("comm", "field"),
    [
        (dict(loss=0.1), "comm.loss.*mean_square_stability"),
        (dict(jitter=0.01), "comm.jitter"),
        (dict(loss_model="gilbert_elliott", p_good_to_bad=0.1), "comm.loss_model"),
        (dict(range=50.0), "comm.range"),
        (dict(max_age=0.1), "comm.max_age"),
        (dict(links=[uavform.scenario.comm.Link((1, 0), loss=0.2)]), "comm.links"),
    ],
)
def test_a_random_radio_is_refused_naming_the_field(comm: dict, field: str) -> None:
    sc = _radio(Scenario.paper(), delay=0.3, **comm)
    with pytest.raises(ValueError, match=field):
        uavform.analyze_stability(sc)


def test_events_are_refused_with_a_radio() -> None:
    sc = _radio(Scenario.paper(), delay=0.3)
    sc.events = [uavform.scenario.Event(time=10.0, kind="set_gamma", gamma=5.0)]
    with pytest.raises(ValueError, match="events"):
        uavform.analyze_stability(sc)
