"""The frozen turbulence field across the formation's width and height (docs/wind.md, "Across
the formation's width and height"): two UAVs side by side or one above the other meet winds
whose correlation is that of a homogeneous isotropic field at their separation r,

    R_aa(r) = g_a(r) + (f_a(r) − g_a(r)) (r_a / r)²,   f = e^(−r/L), g = (1 − r/2L) e^(−r/L),

(longitudinal f along the separation, transverse g across it), checked at r/L = 0.1, 0.5, 1, 2
laterally and vertically for each component u, v, w against the closed form, within four
standard errors of the estimate (its spread over independent seeds). A column formation keeps
the along-track-only field: UAVs at one cross-track position meet the same wind.

The point mass flies a straight course whatever the air does (its ground motion ignores the
wind), so the UAVs stay at their slots once the consensus has damped the start."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from uavform.scenario import Event, Formation, UavInitial

L = 25.0  # m, every component (r/L below is the same for u, v and w)
SIGMA = np.array([1.5, 1.2, 1.0])
RATIOS = (0.1, 0.5, 1.0, 2.0)
SPEED = 38.0
SKIP = 150.0  # s: the start's transient (the turbulence at t = 0 enters the ground velocity)


def _f(x: float) -> float:
    return math.exp(-x)


def _g(x: float) -> float:
    return (1.0 - 0.5 * x) * math.exp(-x)


def _scenario(slots: np.ndarray, duration: float, length: float = L) -> uavform.Scenario:
    """UAVs flying north at their slots, given as (forward, right, up) in formation axes that
    turn with the course (frame "velocity": the slots stay abeam of the direction of flight
    whichever way the turbulence at t = 0 set the formation's course), on the point mass,
    without noise, in `frozen` Dryden turbulence of scale length `length` and σ = SIGMA."""
    sc = uavform.Scenario.paper()
    slots = np.asarray(slots, dtype=float)
    n = len(slots)
    sc.plant = "point_mass"
    sc.noise.position_std = 0.0
    # Course north: forward is north, right is east.
    sc.uavs = [
        UavInitial(position=np.array([0.0, 0.0, 500.0]) + s, airspeed=SPEED, course=0.0)
        for s in slots
    ]
    sc.formation = Formation(offsets=slots * np.array([1.0, -1.0, 1.0]), frame="velocity")
    sc.topology = uavform.Topology.from_adjacency(0.1 * (np.ones((n, n)) - np.eye(n)))
    sc.turbulence.model = "dryden"
    sc.turbulence.intensity = "explicit"
    sc.turbulence.sigma = SIGMA
    sc.turbulence.length = np.full(3, length)
    sc.turbulence.correlation = "frozen"
    sc.duration = duration
    return sc


def _along_track_spread(r: uavform.SimulationResult, keep: np.ndarray) -> float:
    """The largest along-track distance of a UAV from UAV 0 over the rows `keep` [m]."""
    chi = r.course[keep][:, :1]
    d = r.position[keep][..., :2] - r.position[keep][:, :1, :2]
    return float(np.abs(d[..., 0] * np.cos(chi) + d[..., 1] * np.sin(chi)).max())


def _components(r: uavform.SimulationResult, keep: np.ndarray) -> np.ndarray:
    """(3, rows, UAVs): the wind along each UAV's course, to its right and up."""
    w, chi = r.wind[keep], r.course[keep]
    c, s = np.cos(chi), np.sin(chi)
    return np.stack([w[..., 0] * c + w[..., 1] * s, -w[..., 0] * s + w[..., 1] * c, w[..., 2]])


# UAV 0 at the origin, then one to its right and one above it at each r/L (forward, right, up).
OFFSETS = np.array(
    [[0.0, 0.0, 0.0]] + [[0.0, x * L, 0.0] for x in RATIOS] + [[0.0, 0.0, x * L] for x in RATIOS]
)


@pytest.fixture(scope="module")
def correlations() -> np.ndarray:
    """(seeds, 3 components, 2 directions, 4 ratios): the correlation of UAV 0's wind with that
    of the UAV at each separation, one estimate per seed (400 s, about 600 correlation times
    L/V each)."""
    sc = _scenario(OFFSETS, SKIP + 400.0)
    sc.record_every = 5
    out = []
    for seed in range(12):
        r = uavform.simulate(sc, seed=seed)
        assert r.status == "ok"
        keep = r.time >= SKIP
        # The slots held: every UAV at UAV 0's along-track coordinate to a centimetre, so the
        # correlation is the cross-track one alone (the along-track factor is 1 − O(4e-4)).
        assert _along_track_spread(r, keep) < 0.01
        y = _components(r, keep)
        est = np.empty((3, 2, len(RATIOS)))
        for a in range(3):
            for d in range(2):
                for k in range(len(RATIOS)):
                    est[a, d, k] = np.corrcoef(y[a, :, 0], y[a, :, 1 + d * len(RATIOS) + k])[0, 1]
        out.append(est)
    return np.array(out)


def _expected(component: int, direction: int, x: float) -> float:
    """u is transverse to every cross-track separation; v is longitudinal to a lateral one,
    w to a vertical one."""
    longitudinal = (component == 1 and direction == 0) or (component == 2 and direction == 1)
    return _f(x) if longitudinal else _g(x)


@pytest.mark.parametrize("component", [0, 1, 2], ids=["u", "v", "w"])
@pytest.mark.parametrize("direction", [0, 1], ids=["lateral", "vertical"])
def test_cross_track_correlation_is_the_isotropic_fields(
    correlations: np.ndarray, component: int, direction: int
) -> None:
    est = correlations[:, component, direction, :]
    mean = est.mean(axis=0)
    se = est.std(axis=0, ddof=1) / math.sqrt(est.shape[0])
    for k, x in enumerate(RATIOS):
        expected = _expected(component, direction, x)
        assert abs(mean[k] - expected) < 4.0 * se[k] + 1e-4, (
            f"r/L = {x}: {mean[k]:.4f} ± {se[k]:.4f}, expected {expected:.4f}"
        )
    # The estimates are sharp enough to tell the old along-track-only field (ρ = 1 at any
    # cross-track separation) from the new one even at r/L = 0.1.
    assert se[0] < 0.2 * (1.0 - mean[0])


def test_each_uav_keeps_variance_sigma_squared() -> None:
    """The mixing's rows have unit norm: every UAV's wind has variance σ², side by side or not."""
    sc = _scenario(OFFSETS, SKIP + 2000.0)
    sc.record_every = 5
    r = uavform.simulate(sc, seed=99)
    assert r.status == "ok"
    var = _components(r, r.time >= SKIP).var(axis=1)  # (3, UAVs)
    # 2000 s is about 3000 correlation times: the variance's sampling error is about 3 %.
    np.testing.assert_allclose(var, np.broadcast_to(SIGMA[:, None] ** 2, var.shape), rtol=0.12)
    np.testing.assert_allclose(var.mean(axis=1), SIGMA**2, rtol=0.04)


def test_a_column_meets_one_along_track_field() -> None:
    """Slots at one cross-track position (two coincident, one 20 m behind them): the
    correlation matrix is singular, its clamped factor finite, and the UAVs meet one field
    along the track: the coincident pair the same wind, the follower the leaders'
    wind 20 m / V later (its correlation at the nearest whole-step lag above 0.999 at
    L = 500 m: the lag's rounding, up to half a step of 0.76 m, costs about 1e-3), as the
    along-track-only field had it; a UAV 20 m abeam meets the transverse correlation
    g(20 m) = 0.941 instead, well below."""
    gap, length = 20.0, 500.0
    slots = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [-gap, 0.0, 0.0], [0.0, gap, 0.0]])
    sc = _scenario(slots, SKIP + 1000.0, length)
    r = uavform.simulate(sc, seed=3)
    assert r.status == "ok" and np.isfinite(r.wind).all()
    keep = r.time >= SKIP
    w = r.wind[keep]
    assert np.abs(w[:, 0]).max() > 0.5
    # The same wind but for the pair's residual along-track distance (the consensus holds it to
    # micrometres), against a spread of metres per second.
    np.testing.assert_allclose(w[:, 1], w[:, 0], rtol=0.0, atol=1e-6)
    lag = gap / r.ground_speed[keep].mean() / sc.dt
    for a in range(3):
        best = max(
            np.corrcoef(w[:-k, 0, a], w[k:, 2, a])[0, 1] for k in (math.floor(lag), math.ceil(lag))
        )
        assert best > 0.999, f"component {a}: {best}"
    u_abeam = np.corrcoef(w[:, 0, 0], w[:, 3, 0])[0, 1]  # u is transverse to the separation
    assert u_abeam < 0.99
    assert abs(u_abeam - _g(gap / length)) < 0.03


def test_set_offsets_refactors_the_mixing() -> None:
    """Two coincident slots meet the same wind; once a set_offsets event moves one 0.5 L to the
    right, their winds decorrelate as the field does at that separation."""
    sc = _scenario(np.zeros((2, 3)), 1200.0)
    sc.record_every = 5
    apart = np.array([[0.0, 0.0, 0.0], [0.0, -0.5 * L, 0.0]])  # formation axes: y left
    sc.events = [Event(time=100.0, kind="set_offsets", offsets=apart, transition=0.0)]
    r = uavform.simulate(sc, seed=4)
    assert r.status == "ok"
    before = r.time < 100.0
    np.testing.assert_allclose(r.wind[before, 1], r.wind[before, 0], rtol=0.0, atol=1e-12)
    y = _components(r, r.time >= 300.0)  # the UAV has reached its new slot
    rho = [np.corrcoef(y[a, :, 0], y[a, :, 1])[0, 1] for a in range(3)]
    # 900 s, about 1400 correlation times: the estimate's spread is below 0.03.
    np.testing.assert_allclose(rho, [_g(0.5), _f(0.5), _g(0.5)], atol=0.08)


def test_more_uavs_than_the_mixing_takes_are_refused() -> None:
    """The mixing costs n² per step: a frozen field of more than 2048 UAVs is refused before the
    run, naming the key and what to use instead; `independent` flies the same formation."""
    n = 2049
    slots = np.zeros((n, 3))
    slots[:, 1] = 5.0 * np.arange(n)
    sc = _scenario(slots, 0.1)
    sc.topology = uavform.Topology.ring(n, weight=0.1)
    with pytest.raises(
        uavform.ConfigError, match=r"turbulence\.correlation.*2049 UAVs.*independent"
    ):
        uavform.simulate(sc, seed=1)
    sc.turbulence.correlation = "independent"
    assert uavform.simulate(sc, seed=1).status == "ok"
