"""The formation simulator, checked against the paper scenario's expectations
(docs/scenarios.md), an independent NumPy re-implementation of the point-mass loop,
determinism and divergence reporting."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import uavform


@pytest.fixture(scope="module")
def clean_run() -> uavform.SimulationResult:
    sc = uavform.Scenario.paper()
    sc.noise.position_std = 0.0
    return uavform.simulate(sc)


def test_paper_without_noise_forms_up(clean_run) -> None:
    r = clean_run
    assert r.status == "ok"
    assert r.time[-1] == pytest.approx(200.0) and r.position.shape == (10001, 5, 3)
    t100 = np.searchsorted(r.time, 100.0)
    assert r.formation_error[t100] < 1.0
    # Still decreasing: every later 20 s window ends lower than it started.
    for t0 in (100.0, 120.0, 140.0, 160.0, 180.0):
        a, b = np.searchsorted(r.time, [t0, t0 + 20.0])
        assert r.formation_error[min(b, len(r.time) - 1)] < r.formation_error[a]
    last = -1
    assert np.ptp(r.airspeed[last]) < 0.01
    assert np.degrees(np.ptp(r.flight_path_angle[last])) < 0.01
    assert np.degrees(np.ptp(r.course[last])) < 0.01
    assert r.settling_time is not None and r.settling_time < 100.0
    assert np.all(r.cross_coupled_error == 0.0)  # sync off


@pytest.mark.parametrize("mode", ["off", "estimator", "acceleration"])
def test_paper_with_noise_each_sync_mode(mode: str) -> None:
    sc = uavform.Scenario.paper()
    sc.sync.mode = mode
    r = uavform.simulate(sc, seed=11)
    assert r.status == "ok"
    assert np.isfinite(r.steady_state_error) and 0.0 < r.steady_state_error < 2.0
    if mode != "off":
        assert np.any(r.cross_coupled_error != 0.0)


def test_same_seed_bit_identical_and_different_seeds_differ() -> None:
    sc = uavform.Scenario.paper()
    sc.sync.mode = "estimator"
    a, b, c = uavform.simulate(sc, 5), uavform.simulate(sc, 5), uavform.simulate(sc, 6)
    for name in ("position", "airspeed", "course", "slot_error", "cross_coupled_error"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.position, c.position)
    assert a.steady_state_error == b.steady_state_error != c.steady_state_error


def test_paper_sign_error_diverges_with_status() -> None:
    sc = uavform.Scenario.paper()
    sc.noise.position_std = 0.0
    sc.guidance.gamma = -6.0  # E1: the printed sign of Eq. (2)
    r = uavform.simulate(sc)
    assert r.status == "diverged"
    assert r.diverged_at is not None and 0 < r.diverged_at < 200.0
    assert r.diverged_uav is not None and 0 <= r.diverged_uav < 5
    assert r.reason
    assert r.time[-1] <= r.diverged_at and len(r.time) < 10001
    for name in ("position", "airspeed", "slot_error", "formation_error"):
        assert np.all(np.isfinite(getattr(r, name)))
    assert r.settling_time is None
    assert r.steady_state_error is None  # not computed: no number that could be averaged


# --- an independent NumPy implementation of the point-mass loop -------------------------
def _numpy_point_mass(sc: uavform.Scenario) -> tuple[np.ndarray, np.ndarray]:
    """ρ̈ = a with a from Eq. (2) (+γ), exact under a zero-order hold, no noise."""
    A = sc.topology.adjacency
    s = np.asarray(sc.formation.offsets)
    p = np.array([u.position for u in sc.uavs], dtype=float)
    v = np.array(
        [
            u.airspeed
            * np.array(
                [
                    math.cos(u.flight_path_angle) * math.cos(u.course),
                    math.cos(u.flight_path_angle) * math.sin(u.course),
                    math.sin(u.flight_path_angle),
                ]
            )
            for u in sc.uavs
        ]
    )
    dt, g = sc.dt, sc.guidance.gamma
    steps = int(round(sc.duration / dt))
    out = [p.copy()]
    deg = A.sum(axis=1)
    for _ in range(steps):
        pf = p - s
        a = -(deg[:, None] * pf - A @ pf) - g * (deg[:, None] * v - A @ v)
        p = p + dt * v + 0.5 * dt * dt * a
        v = v + dt * a
        out.append(p.copy())
    return np.array(out), v


@pytest.mark.parametrize("which", ["paper", "ring", "star", "random"])
def test_point_mass_matches_numpy_reference(which: str) -> None:
    sc = uavform.Scenario.paper()
    sc.plant = "point_mass"
    sc.noise.position_std = 0.0
    n = 5
    if which == "ring":
        sc.topology = uavform.Topology.ring(n, weight=0.05)
    elif which == "star":
        sc.topology = uavform.Topology.from_edges(n, [(0, i) for i in range(1, n)], weight=0.1)
    elif which == "random":
        rng = np.random.default_rng(3)
        a = (rng.random((n, n)) < 0.5) * rng.uniform(0.01, 0.05, (n, n))
        np.fill_diagonal(a, 0)
        sc.topology = uavform.Topology.from_adjacency(a)
    r = uavform.simulate(sc)
    ref, _ = _numpy_point_mass(sc)
    assert r.status == "ok"
    assert np.max(np.abs(r.position - ref)) < 1e-6


def test_record_every_and_netcdf_round_trip(tmp_path: Path) -> None:
    xr = pytest.importorskip("xarray")
    sc = uavform.Scenario.paper()
    sc.record_every = 50
    sc.duration = 20.0
    r = uavform.simulate(sc, seed=2)
    assert r.time.shape == (21,) and np.allclose(np.diff(r.time), 1.0)
    full = sc.copy()
    full.record_every = 1
    rf = uavform.simulate(full, seed=2)
    assert np.array_equal(rf.position[::50], r.position)  # recording does not change the run
    path = tmp_path / "run.nc"
    r.to_netcdf(path)
    ds = xr.load_dataset(path)
    assert ds["position"].dims == ("time", "uav", "axis")
    np.testing.assert_array_equal(ds["position"].values, r.position)
    assert ds.attrs["seed"] == 2 and ds.attrs["scenario_hash"] == sc.hash()
    assert uavform.Scenario.from_dict(__import__("tomllib").loads(ds.attrs["scenario_toml"])) == sc


def test_nonlinear_plant_flies_the_paper_scenario() -> None:
    sc = uavform.Scenario.paper()
    sc.plant = "nonlinear"
    sc.noise.position_std = 0.0
    r = uavform.simulate(sc)
    assert r.status == "ok", r.reason
    assert r.formation_error[np.searchsorted(r.time, 100.0)] < 1.5
    assert r.formation_error[-1] < 0.2


def test_bad_seed() -> None:
    with pytest.raises(ValueError, match="seed"):
        uavform.simulate(uavform.Scenario.paper(), seed=-1)


def test_a_failed_netcdf_write_leaves_the_old_file_and_no_debris(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    sc = uavform.Scenario.paper()
    sc.duration = 2.0
    r = uavform.simulate(sc)
    good = tmp_path / "run.nc"
    r.to_netcdf(good)
    before = good.read_bytes()

    def fail_midway(self: object, path: object, *args: object, **kwargs: object) -> None:
        Path(str(path)).write_bytes(b"CDF partial")
        raise OSError("disk full")

    import xarray as xr

    with monkeypatch.context() as mp:
        mp.setattr(xr.Dataset, "to_netcdf", fail_midway)
        with pytest.raises(OSError, match="disk full"):
            r.to_netcdf(good)
    assert good.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]
    # A directory in the way: refused, nothing left behind either.
    (tmp_path / "d.nc").mkdir()
    with pytest.raises(OSError):
        r.to_netcdf(tmp_path / "d.nc")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.nc", "run.nc"]


def test_repeated_simulate_calls_reuse_the_workspace_and_give_fresh_runs() -> None:
    """simulate keeps the finished run's workspace for the next call on the thread: whatever
    ran before (another size, a diverged run, a refused budget, other threads), a run is the
    same as in a fresh interpreter's first call, and the results handed out stay intact."""
    import uavform.simulation as simulation
    from uavform import Scenario

    paper = Scenario.paper()
    simulation._spare.sim = None
    first = uavform.simulate(paper, seed=5)
    kept = first.position.copy()
    spare = simulation._spare.sim
    assert spare is not None
    diverging = Scenario.paper()
    diverging.guidance.gamma = 400.0
    ring = Scenario.build("ring", 12, topology=("ring", 2), duration=5.0)
    with pytest.warns(uavform.UavformWarning):
        assert uavform.simulate(diverging, seed=5).status == "diverged"
    uavform.simulate(ring, seed=1)
    with pytest.raises(uavform.ConfigError, match="record_every"):
        uavform.simulate(paper, seed=5, max_output_bytes=1000)
    uavform.simulate(ring, seed=1, threads=2)
    again = uavform.simulate(paper, seed=5)
    assert simulation._spare.sim is not None
    for name in ("position", "slot_error", "formation_error", "airspeed", "cross_coupled_error"):
        assert np.array_equal(getattr(again, name), getattr(first, name)), name
    assert np.array_equal(first.position, kept)  # the first result was not written over
    assert again.steady_state_error == first.steady_state_error
