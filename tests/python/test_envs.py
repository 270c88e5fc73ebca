"""The reinforcement-learning environments (docs/envs.md) against the libraries' own checkers
(gymnasium's check_env, PettingZoo's parallel_api_test and parallel_seed_test), against the
simulator's own runs and records (the paper law as a policy flies simulate's positions; the
info's slot errors, formation error and separation are the recorded series; termination and
truncation at the times the reference run says), and against brute-force references for the
separation penalty and the formation error."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import uavform  # noqa: E402
from conftest import REPO  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from pettingzoo.test import parallel_api_test, parallel_seed_test  # noqa: E402
from scipy.spatial.distance import pdist, squareform  # noqa: E402
from uavform.envs import (  # noqa: E402
    ENV_ID,
    FormationEnv,
    FormationParallelEnv,
    _flight,
)
from uavform.envs.render import PALETTE, top_view_scale  # noqa: E402
from uavform.laws import consensus_law  # noqa: E402
from uavform.scenario import Event  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::uavform.UavformWarning")


def paper(duration: float = 1.0, noise: bool = True) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.duration = duration
    if not noise:
        sc.noise.position_std = 0.0
    return sc


def with_loss(duration: float = 1.0, at: float = 0.5, uav: int = 2) -> uavform.Scenario:
    sc = paper(duration)
    sc.events = [Event(time=at, kind="uav_lost", uav=uav)]
    return sc.validate()


def diverging() -> uavform.Scenario:
    """Four UAVs abreast, on their slots, a 5 m slot-error limit: UAV 0 climbing at 30 m/s²
    leaves it within two seconds."""
    return uavform.Scenario.build(
        "line_abreast", 4, topology="complete", duration=10.0, max_slot_error=5.0
    )


CLIMB = np.zeros((4, 3))
CLIMB[0, 2] = 30.0


def gym_warnings(record: list[warnings.WarningMessage]) -> list[str]:
    return [str(w.message) for w in record if "gymnasium" in w.filename or "gym" in str(w.message)]


# --------------------------------------------------------------------------- the API checkers
def test_check_env_passes_without_a_warning() -> None:
    env = gym.make(ENV_ID, scenario=paper(0.5), render_mode="rgb_array").unwrapped
    assert isinstance(env, FormationEnv) and env.spec is not None
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in record if w.category is not uavform.UavformWarning] == []


@pytest.mark.filterwarnings("ignore:.*normalized space")  # physical units, docs/envs.md
def test_check_env_flattened() -> None:
    env = FormationEnv(paper(0.5), flatten=True)
    assert env.action_space.shape == (15,) and env.observation_space.shape == (80,)
    check_env(env, skip_render_check=True)


def test_parallel_api_test_with_a_lost_uav() -> None:
    env = FormationParallelEnv(with_loss(0.6, at=0.3), render_mode="rgb_array")
    parallel_api_test(env, num_cycles=100)
    assert env.agents == []


def test_parallel_seed_test() -> None:
    parallel_seed_test(lambda: FormationParallelEnv(paper(0.3)))  # 15 steps an episode


# --------------------------------------------------------------------------- seeding
def rollout(env: FormationEnv, seed: int | None, steps: int, action_seed: int = 0):
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(action_seed)
    out, rewards = [obs], []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(env.action_space.sample())
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_seeded_rollouts_are_identical_and_other_seeds_differ() -> None:
    a, b = FormationEnv(paper(1.0)), FormationEnv(paper(1.0))
    oa, ra = rollout(a, 11, 30)
    ob, rb = rollout(b, 11, 30)
    assert oa.shape == (31, 5, 16)
    assert np.array_equal(oa, ob) and np.array_equal(ra, rb)  # bit for bit
    # The paper's seed draws its GPS noise (σ = 1 m): it moves the measurements, not the
    # aircraft an open-loop action sequence flies (the rewards use the true positions) ...
    oc, rc = rollout(b, 12, 30)
    assert not np.array_equal(oa, oc) and np.array_equal(ra, rc)
    # ... until a policy closes the loop on the measurements.
    for env, seed in ((a, 11), (b, 12)):
        env.reset(seed=seed)
        env.step(consensus_law(env.observation_for_law()))
    ra1 = a.step(consensus_law(a.observation_for_law()))[1]
    rb1 = b.step(consensus_law(b.observation_for_law()))[1]
    assert ra1 != rb1
    # Again on the same environment after another episode, and a reset without a seed
    # draws the next run's seed from the generator that the seed seeded.
    od, rd = rollout(a, 11, 30)
    assert np.array_equal(oa, od) and np.array_equal(ra, rd)
    a.reset(seed=11)
    b.reset(seed=11)
    oa, ra = rollout(a, None, 10)
    ob, rb = rollout(b, None, 10)
    assert a.simulation.result().seed == b.simulation.result().seed != 11
    assert np.array_equal(oa, ob) and np.array_equal(ra, rb)


def test_parallel_seeded_rollouts_are_identical_and_other_seeds_differ() -> None:
    def run(seed: int) -> tuple[list, list]:
        env = FormationParallelEnv(paper(0.5))
        obs, _ = env.reset(seed=seed)
        for k, agent in enumerate(env.possible_agents):
            env.action_space(agent).seed(k)
        seen, rewards = [obs], []
        while env.agents:
            acts = {a: env.action_space(a).sample() for a in env.agents}
            obs, rew, *_ = env.step(acts)
            seen.append(obs)
            rewards.append(rew)
        return seen, rewards

    o1, r1 = run(3)
    o2, r2 = run(3)
    o3, r3 = run(4)
    assert len(o1) == 26
    assert all(np.array_equal(x[a], y[a]) for x, y in zip(o1, o2, strict=True) for a in x)
    assert r1 == r2 and r1 == r3  # the seed moves the measurements only (open loop)
    assert any(not np.array_equal(x[a], y[a]) for x, y in zip(o1, o3, strict=True) for a in x)


# --------------------------------------------------------------------------- the paper law
def test_paper_law_as_policy_flies_simulate_and_info_is_the_recorded_metrics() -> None:
    sc = paper(2.0)
    ref = uavform.simulate(sc, 7, guidance=consensus_law)
    env = FormationEnv(sc, max_acceleration=50.0)
    obs, info = env.reset(seed=7)
    k = 0
    while True:
        t = env.simulation.state
        assert np.max(np.abs(t.position - ref.position[k])) <= 1e-9
        assert np.allclose(info["slot_error"], ref.slot_error[k], rtol=0, atol=1e-9)
        assert info["formation_error"] == pytest.approx(ref.formation_error[k], abs=1e-9)
        assert info["min_separation"] == pytest.approx(ref.min_separation[k], abs=1e-9)
        assert info["time"] == pytest.approx(ref.time[k], abs=1e-12)
        action = consensus_law(env.observation_for_law())
        assert np.abs(action).max() < 50.0  # the bound does not clip
        obs, reward, term, trunc, info = env.step(action)
        k += 1
        assert reward == pytest.approx(-np.mean(ref.slot_error[k]), abs=1e-9)  # no pair < 2.4 m
        if term or trunc:
            break
    assert trunc and not term and k == len(ref.time) - 1 == 100
    assert np.max(np.abs(env.simulation.state.position - ref.position[-1])) <= 1e-9


def test_parallel_paper_law_as_policy_flies_simulate() -> None:
    sc = paper(1.0)
    ref = uavform.simulate(sc, 5, guidance=consensus_law)
    env = FormationParallelEnv(sc, max_acceleration=50.0)
    env.reset(seed=5)
    k = 0
    while env.agents:
        a = consensus_law(env.observation_for_law())
        _, rew, _, trunc, infos = env.step({f"uav_{i}": a[i] for i in range(sc.n)})
        k += 1
        assert np.max(np.abs(env.simulation.state.position - ref.position[k])) <= 1e-9
        for i in range(sc.n):
            assert infos[f"uav_{i}"]["slot_error"] == pytest.approx(ref.slot_error[k, i], abs=1e-9)
            assert rew[f"uav_{i}"] == pytest.approx(-ref.slot_error[k, i], abs=1e-9)
    assert k == 50 and all(trunc.values())


def test_agent_observation_carries_the_consensus_law() -> None:
    """Eq. (2) over the links in use, from each agent's own observation alone:
    a_i = Σ_l mask_l a_l [(q_l − q_i) + γ (u_l − u_i)] (no leader, sync or avoidance here)."""
    env = FormationParallelEnv(paper(1.0))
    obs, _ = env.reset(seed=2)
    d = env.degree
    gamma = env.observation_for_law().gamma
    for _ in range(10):
        law = consensus_law(env.observation_for_law())
        for i, agent in enumerate(env.possible_agents):
            rows = obs[agent][len(env.OWN_FEATURES) :].reshape(d, len(env.LINK_FEATURES))
            assert env.observation_space(agent).contains(obs[agent])
            w = rows[:, 7] * rows[:, 8]
            mine = (w[:, None] * (rows[:, 0:3] + gamma * rows[:, 3:6])).sum(axis=0)
            assert np.allclose(mine, law[i], rtol=1e-5, atol=1e-5)
        obs, *_ = env.step({a: law[i] for i, a in enumerate(env.possible_agents)})


def test_fleet_observation_is_the_slot_geometry() -> None:
    """Without measurement noise the measured state is the true one: the observation's
    slot columns are the recorded slot errors, its velocity columns the true velocity."""
    sc = paper(0.5, noise=False)
    ref = uavform.simulate(sc, 0, guidance=consensus_law)
    env = FormationEnv(sc)
    obs, _ = env.reset(seed=0)
    for k in range(10):
        assert np.allclose(np.linalg.norm(obs[:, 0:3], axis=1), ref.slot_error[k], atol=1e-4)
        assert np.allclose(obs[:, 3:6].sum(axis=0), 0.0, atol=1e-4)
        assert np.allclose(obs[:, 6:9], env.simulation.state.velocity, rtol=1e-6, atol=1e-5)
        assert np.array_equal(obs[:, 15], np.ones(5)) and not obs[:, 9:15].any()  # no leader
        obs, *_ = env.step(consensus_law(env.observation_for_law()))


def test_mission_observation_has_the_leader_and_info_its_recorded_metrics() -> None:
    sc = uavform.Scenario.mission()  # the leader's frame, turbulence, a radio with delay
    sc.duration = 0.4
    ref = uavform.simulate(sc, 0, guidance=consensus_law)
    env = FormationEnv(sc, max_acceleration=100.0)
    obs, info = env.reset(seed=0)
    o = env.observation_for_law()
    assert o.leader_position is not None
    q = o.position - o.offsets
    assert np.allclose(obs[:, 9:12], q - o.leader_position, atol=1e-3)
    for k in range(1, 21):
        obs, _, _, _, info = env.step(consensus_law(env.observation_for_law()))
        assert env.observation_space.contains(obs)
        if k % sc.record_every == 0:
            r = k // sc.record_every
            assert np.allclose(info["slot_error"], ref.slot_error[r], rtol=0, atol=1e-9)
            assert info["formation_error"] == pytest.approx(ref.formation_error[r], abs=1e-9)


# --------------------------------------------------------------------------- reward
def test_default_reward_is_mean_slot_error_and_separation_below_radius() -> None:
    sc = paper(0.4, noise=False)
    ref = uavform.simulate(sc, 0, guidance=consensus_law)
    radius, weight = 8.0, 0.5  # the paper's UAVs start 6.4 m apart and more: some pairs count
    env = FormationEnv(sc, separation_radius=radius, separation_weight=weight)
    par = FormationParallelEnv(sc, separation_radius=radius, separation_weight=weight)
    env.reset(seed=0)
    par.reset(seed=0)
    for k in range(1, 21):
        a = consensus_law(env.observation_for_law())
        _, r, *_ = env.step(a)
        _, pr, *_ = par.step({f"uav_{i}": a[i] for i in range(5)})
        dist = squareform(pdist(ref.position[k]))
        np.fill_diagonal(dist, np.inf)
        pen = np.maximum(radius - dist, 0.0).sum(axis=1)
        assert pen.sum() > 0
        assert r == pytest.approx(-ref.slot_error[k].mean() - weight * pen.mean(), abs=1e-9)
        for i in range(5):
            assert pr[f"uav_{i}"] == pytest.approx(
                -ref.slot_error[k, i] - weight * pen[i], abs=1e-9
            )


def test_custom_reward_gets_the_transition() -> None:
    seen = []

    def reward(t: _flight.Transition) -> float:
        seen.append(t)
        return t.time + float(np.nansum(t.slot_error))

    env = FormationEnv(paper(0.5), reward=reward)
    env.reset(seed=1)
    _, r, *_ = env.step(np.full((5, 3), 12.0))
    t = seen[-1]
    assert r == t.time + np.nansum(t.slot_error) and t.step == 1 and t.time == pytest.approx(0.02)
    assert np.array_equal(t.action, np.full((5, 3), 10.0))  # clipped to max_acceleration
    assert np.array_equal(t.state.position, env.simulation.state.position)
    par = FormationParallelEnv(paper(0.5), reward=lambda t: np.arange(5.0))
    par.reset(seed=1)
    _, pr, *_ = par.step({a: np.zeros(3) for a in par.agents})
    assert pr == {f"uav_{i}": float(i) for i in range(5)}
    bad = FormationParallelEnv(paper(0.5), reward=lambda t: np.zeros(3))
    bad.reset(seed=1)
    with pytest.raises(ValueError, match="reward"):
        bad.step({a: np.zeros(3) for a in bad.agents})


def test_separation_penalty_and_formation_error_against_brute_force() -> None:
    rng = np.random.default_rng(4)
    for n in (2, 7, 60, _flight.DENSE_PAIRS_UP_TO + 200):
        p = rng.normal(scale=8.0, size=(n, 3))
        alive = rng.random(n) > 0.2
        alive[:2] = True
        pen, closest = _flight.separation(p, alive, 3.0)
        d = squareform(pdist(p[alive]))
        np.fill_diagonal(d, np.inf)
        assert np.allclose(pen[alive], np.maximum(3.0 - d, 0).sum(axis=1), atol=1e-9)
        assert not pen[~alive].any() and closest == pytest.approx(d.min(), abs=1e-12)
        offsets = rng.normal(size=(n, 3))
        e_ref = pdist((p - offsets)[alive]).max()
        assert _flight.formation_error(p, offsets, alive) == pytest.approx(e_ref, abs=1e-9)
    ring = np.c_[np.cos(np.linspace(0, 2 * np.pi, 90, endpoint=False)), np.sin(
        np.linspace(0, 2 * np.pi, 90, endpoint=False)), np.zeros(90)]  # fmt: skip
    all_in = np.ones(90, dtype=bool)
    assert _flight.formation_error(ring, 0 * ring, all_in) == pytest.approx(2.0, abs=1e-9)
    assert _flight.separation(ring[:1], all_in[:1], 1.0)[1] == math.inf


# --------------------------------------------------------------------------- episode ends
def test_a_lost_uav_terminates_the_fleet_env() -> None:
    sc = with_loss(2.0, at=0.5, uav=2)
    ref = uavform.simulate(sc, 0, guidance=consensus_law)
    lost_at = int(np.argmax(~ref.active[:, 2]))
    env = FormationEnv(sc)
    env.reset(seed=0)
    for k in range(1, lost_at + 1):
        obs, _, term, trunc, info = env.step(consensus_law(env.observation_for_law()))
        assert term == (k == lost_at) and not trunc
    assert info["time"] == pytest.approx(ref.time[lost_at]) and info["status"] == "running"
    assert not info["alive"][2] and not obs[2].any() and obs[[0, 1, 3, 4], 15].all()
    assert math.isnan(info["slot_error"][2])
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((5, 3)))


def test_a_lost_uav_removes_its_agent_and_the_rest_fly_on() -> None:
    sc = with_loss(1.0, at=0.5, uav=2)
    ref = uavform.simulate(sc, 0, guidance=consensus_law)
    lost_at = int(np.argmax(~ref.active[:, 2]))
    env = FormationParallelEnv(sc)
    env.reset(seed=0)
    k = 0
    while env.agents:
        a = consensus_law(env.observation_for_law())
        live = list(env.agents)
        obs, rew, term, trunc, infos = env.step({n: a[int(n[4:])] for n in live})
        k += 1
        assert set(obs) == set(rew) == set(term) == set(infos) == set(live)
        if "uav_2" in live:
            assert term["uav_2"] == (k == lost_at)
        assert not any(term[n] for n in live if n != "uav_2")
        assert ("uav_2" in env.agents) == (k < lost_at)
        assert np.max(np.abs(env.simulation.state.position - ref.position[k])) <= 1e-9
    assert k == 50 and all(trunc.values()) and not any(term.values())
    assert "uav_2" not in trunc


def test_divergence_terminates() -> None:
    sc = diverging()
    ref = uavform.simulate(sc, 0, guidance=lambda obs: CLIMB)
    assert ref.status == "diverged"
    env = FormationEnv(sc, max_acceleration=30.0)
    env.reset(seed=0)
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(CLIMB)
        steps += 1
        if term or trunc:
            break
    assert term and not trunc and info["status"] == "diverged" and "slot error" in info["reason"]
    assert info["time"] == pytest.approx(ref.diverged_at) and steps < sc.duration / sc.dt
    assert env.observation_space.contains(obs) and math.isfinite(r)
    par = FormationParallelEnv(sc, max_acceleration=30.0)
    par.reset(seed=0)
    while par.agents:
        _, _, pterm, ptrunc, pinfo = par.step({f"uav_{i}": CLIMB[i] for i in range(4)})
    assert all(pterm.values()) and not any(ptrunc.values())
    assert pinfo["uav_0"]["time"] == pytest.approx(ref.diverged_at)


def test_truncation_at_the_duration() -> None:
    sc = paper(0.3)
    env = FormationEnv(sc)
    env.reset(seed=0)
    n_steps = 0
    trunc = term = False
    while not (trunc or term):
        _, _, term, trunc, info = env.step(np.zeros((5, 3)))
        n_steps += 1
    assert trunc and not term and info["status"] == "ok"
    assert n_steps == env.simulation.total_steps == 15
    assert info["time"] == pytest.approx(sc.duration)


# --------------------------------------------------------------------------- rendering, input
def test_render_shape_dtype_and_where_the_uavs_are() -> None:
    env = FormationEnv(paper(0.5), render_mode="rgb_array", render_size=(120, 160))
    env.reset(seed=0)
    img = env.render()
    assert isinstance(img, np.ndarray) and img.shape == (120, 160, 3) and img.dtype == np.uint8
    t = env.transition
    q = t.state.position - t.observation.offsets
    slots = q.mean(axis=0) + t.observation.offsets
    centre, scale = top_view_scale(t.state.position, slots, t.alive, (120, 160))
    for i, p in enumerate(t.state.position):
        row = int(60 - (p[0] - centre[0]) / scale)
        col = int(80 + (p[1] - centre[1]) / scale)
        assert np.array_equal(img[row, col], PALETTE[i])
    par = FormationParallelEnv(with_loss(1.0, at=0.1), render_mode="rgb_array")
    par.reset(seed=0)
    for _ in range(6):
        par.step({a: np.zeros(3) for a in par.agents})
    assert par.render().shape == (480, 480, 3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert FormationEnv(paper(0.5)).render() is None


def test_bad_arguments_and_actions() -> None:
    with pytest.raises(ValueError, match="max_acceleration"):
        FormationEnv(paper(), max_acceleration=0.0)
    with pytest.raises(ValueError, match="render_mode"):
        FormationEnv(paper(), render_mode="human")
    with pytest.raises(TypeError, match="scenario"):
        FormationEnv("paper")  # type: ignore[arg-type]
    env = FormationEnv(paper(0.5))
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((5, 3)))
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.full((5, 3), np.nan))
    par = FormationParallelEnv(paper(0.5))
    par.reset(seed=0)
    with pytest.raises(ValueError, match="uav_4"):
        par.step({f"uav_{i}": np.zeros(3) for i in range(4)})
    with pytest.raises(ValueError, match="uav_9"):
        par.step({"uav_9": np.zeros(3)})
    with pytest.raises(KeyError):
        par.action_space("uav_9")


def test_the_docs_examples_run() -> None:
    text = (REPO / "docs" / "envs.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 2
    for code in blocks:
        exec(compile(code, "docs/envs.md", "exec"), {})


def test_an_episode_after_other_runs_starts_as_its_own() -> None:
    """simulate() hands its workspace to the next run of the thread: a run that lost a UAV
    or had no leader must not leave its observation tables to the environment's run."""
    uavform.simulate(with_loss(1.0, at=0.5, uav=2), 0, guidance=consensus_law)
    env = FormationEnv(paper(0.5))
    _, info = env.reset(seed=0)
    assert info["alive"].all()
    assert not env.step(np.zeros((5, 3)))[2]
    crosswind = uavform.Scenario.builtin("paper_crosswind")
    crosswind.duration = 0.2
    uavform.simulate(crosswind, 0, guidance=consensus_law)
    mission = uavform.Scenario.mission()
    mission.duration = 0.2
    par = FormationParallelEnv(mission)
    par.reset(seed=0)
    b = mission.guidance.leader.weights
    assert np.array_equal(par.observation_for_law().leader_weights, b)


def test_an_episode_is_freed_when_the_next_begins() -> None:
    """The law the C++ run keeps does not refer back to the episode (no cycle through C++
    that the garbage collector cannot see): a finished episode's run is freed."""
    import gc
    import weakref

    env = FormationEnv(uavform.Scenario.paper())
    env.reset(seed=0)
    gone = weakref.ref(env.simulation)
    env.reset(seed=1)
    gc.collect()
    assert gone() is None
