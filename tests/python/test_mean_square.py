"""Mean-square stability under packet loss (docs/design.md, "Packet loss"): the small
matrix against the whole second-moment operator, no loss against the sampled analysis, and
the simulator's second moment either side of a radius of 1."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from uavform import Scenario
from uavform.loss import _loop


def _dropping(plant: str, scale: float, loss: float) -> Scenario:
    sc = Scenario.paper()
    sc.plant = plant
    sc.topology = sc.topology.scaled(scale)
    sc.comm.on_loss, sc.comm.loss = "drop", loss
    return sc


@pytest.mark.parametrize(("scale", "loss"), [(20.0, 0.3), (60.0, 0.6), (60.0, 0.9)])
def test_radius_equals_the_whole_operator(scale: float, loss: float) -> None:
    sc = _dropping("point_mass", scale, loss)
    got = uavform.mean_square_stability(sc)
    lp = _loop(sc, 0.0, loss, noise=False)
    mean, parts = lp.mean, lp.parts
    v = loss * (1 - loss)
    T = np.kron(mean, mean) + v * sum(np.kron(P, P) for P in parts)
    assert got.spectral_radius == pytest.approx(np.abs(np.linalg.eigvals(T)).max(), rel=1e-7)


def test_without_loss_the_radius_is_the_sampled_loops_squared() -> None:
    sc = _dropping("linear", 1.0, 0.0)
    got = uavform.mean_square_stability(sc)
    rep = uavform.analyze_stability(Scenario.paper(), sampled=True)
    assert got.spectral_radius == pytest.approx(math.exp(2 * rep.max_real_part * sc.dt), rel=1e-9)


def _growth(sc: Scenario, runs: int) -> float:
    """The slope [1/s] of log E[formation error²] (mean over runs, noise-free) over the
    second half of the run."""
    sq = []
    for seed in range(runs):
        r = uavform.simulate(sc, seed=seed)
        assert r.status == "ok"
        sq.append(r.formation_error**2)
    m = np.mean(sq, axis=0)
    half = r.time >= r.time[-1] / 2
    return float(np.polyfit(r.time[half], np.log(m[half]), 1)[0])


def test_the_simulator_grows_where_the_radius_exceeds_one() -> None:
    """The paper's linear plant with five times its weights: unstable without loss (the
    coupling is too strong for the inner loop), mean-square stable at 60 % loss."""
    grows, settles = _dropping("linear", 5.0, 0.3), _dropping("linear", 5.0, 0.6)
    rng = np.random.default_rng(4)
    chi = math.radians(55.3)
    for sc in (grows, settles):
        sc.noise.position_std, sc.duration, sc.record_every = 0.0, 60.0, 10
        # Started 1 cm off the slots at trim, so the growth stays in the linear range.
        for u, o in zip(sc.uavs, sc.formation.offsets, strict=True):
            u.position = np.array([0.0, 0.0, 500.0]) + o + rng.normal(0.0, 0.01, 3)
            u.airspeed, u.flight_path_angle, u.course = 38.0, 0.0, chi
    assert not uavform.mean_square_stability(grows).stable
    assert uavform.mean_square_stability(settles).stable
    assert _growth(grows, 12) > 0.0
    assert _growth(settles, 12) < 0.0


def test_radios_it_does_not_cover_are_refused() -> None:
    sc = Scenario.paper()
    with pytest.raises(ValueError, match="comm.on_loss"):
        uavform.mean_square_stability(sc)
    sc.comm.on_loss, sc.comm.delay = "drop", 0.1
    with pytest.raises(ValueError, match="comm.delay"):
        uavform.mean_square_stability(sc)
