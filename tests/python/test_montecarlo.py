"""Monte Carlo studies: determinism across workers and executors (threads, a process pool,
a dask LocalCluster), resume after SIGKILL, Ctrl-C, retries of dead workers, statistics
against scipy, netCDF round trip and bad input (docs/metrics.md, docs/montecarlo.md)."""

from __future__ import annotations

import concurrent.futures as cf
import math
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pandas as pd
import pytest
import uavform
from uavform import _core
from uavform.cli import main
from uavform.montecarlo import (
    MonteCarloResult,
    apply_overrides,
    monte_carlo,
    t_quantile,
)
from uavform.spec import build_spec

SYNC = {"off": {"sync.mode": "off"}, "estimator": {"sync.mode": "estimator"}}


def short(duration: float = 30.0) -> uavform.Scenario:
    """The paper scenario, shortened: noise sigma = 1 m, recorded every 0.2 s."""
    sc = uavform.Scenario.paper()
    sc.duration = duration
    sc.record_every = 10
    sc.settle_threshold = 6.0  # some runs settle within 30 s, some not
    return sc


@pytest.fixture(scope="module")
def reference() -> MonteCarloResult:
    return monte_carlo(short(), 8, seed=5, variants=SYNC, workers=1, progress=False)


def test_runs_table_layout_and_metrics_match_direct_simulation(reference) -> None:
    df = reference.runs
    assert len(df) == 16 and reference.complete and reference.resumed == 0
    assert list(df["variant"].unique()) == ["off", "estimator"]
    assert list(df["run"][:8]) == list(range(8))
    expected = {"variant", "run", "seed", "status", "settling_time", "steady_state_error",
                "peak_formation_error", "diverged_at"}  # fmt: skip
    expected |= {f"rms_slot_error_{i}" for i in range(5)}
    assert expected <= set(df.columns)
    assert (df["seed"] == 5).all() and (df["status"] == "ok").all()
    assert df["steady_state_error"].nunique() == 16  # 16 different noise realizations
    # Run k of a variant is simulate(spec, seed, k): compare with direct runs.
    sc = short()
    sc.sync.mode = "estimator"
    spec = build_spec(sc)
    for k in (0, 5):
        out = _core.simulate(spec, 5, k)
        row = df[(df["variant"] == "estimator") & (df["run"] == k)].iloc[0]
        assert row["steady_state_error"] == out["steady_state_error"]
        assert row["peak_formation_error"] == np.max(out["formation_error"])
        st = out["settling_time"]
        assert (math.isnan(row["settling_time"]) and st is None) or row["settling_time"] == st
        t = np.asarray(out["time"])
        window = t >= 0.75 * t[-1]
        rms = np.sqrt(np.mean(np.asarray(out["slot_error"])[window] ** 2, axis=0))
        got = row[[f"rms_slot_error_{i}" for i in range(5)]].to_numpy(dtype=float)
        np.testing.assert_allclose(got, rms, rtol=1e-12)


def test_worker_count_does_not_change_the_runs(reference) -> None:
    two = monte_carlo(short(), 8, seed=5, variants=SYNC, workers=2, progress=False)
    pd.testing.assert_frame_equal(two.runs, reference.runs)
    other = monte_carlo(short(), 8, seed=6, variants=SYNC, workers=2, progress=False)
    assert not np.array_equal(
        other.runs["steady_state_error"], reference.runs["steady_state_error"]
    )


@pytest.fixture(scope="module")
def dask_client():
    distributed = pytest.importorskip("distributed")
    import dask

    # No retries by the scheduler: a task whose worker dies fails at once (KilledWorker),
    # so the study's own retry is what the kill test below sees.
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        distributed.LocalCluster(
            n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        yield client


def test_dask_local_cluster_gives_identical_runs(reference, dask_client) -> None:
    mc = monte_carlo(short(), 8, seed=5, variants=SYNC, executor=dask_client, progress=False)
    pd.testing.assert_frame_equal(mc.runs, reference.runs)


class KillFirstAttempt(cf.Executor):
    """Wraps a real executor; the first submission of the first chunk kills its worker
    process (os._exit) instead of running it."""

    def __init__(self, inner: cf.Executor) -> None:
        self.inner = inner
        self.killed = 0

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        if not self.killed:
            self.killed += 1
            return self.inner.submit(os._exit, 3)
        return self.inner.submit(fn, *args, **kwargs)


def test_chunk_of_a_killed_dask_worker_is_retried(reference, dask_client) -> None:
    killer = KillFirstAttempt(dask_client.get_executor(pure=False))
    with pytest.warns(RuntimeWarning, match="retrying"):
        mc = monte_carlo(short(), 8, seed=5, variants=SYNC, executor=killer, progress=False)
    assert killer.killed == 1
    pd.testing.assert_frame_equal(mc.runs, reference.runs)


def test_broken_process_pool_gives_a_clear_error() -> None:
    with cf.ProcessPoolExecutor(max_workers=2) as pool:
        killer = KillFirstAttempt(pool)
        with (
            warnings.catch_warnings(),
            pytest.raises(RuntimeError, match="broken for good"),
        ):
            warnings.simplefilter("ignore", RuntimeWarning)
            monte_carlo(short(), 8, seed=5, variants=SYNC, executor=killer, progress=False)


def test_process_pool_gives_identical_runs(reference) -> None:
    with cf.ProcessPoolExecutor(max_workers=2) as pool:
        mc = monte_carlo(short(), 8, seed=5, variants=SYNC, executor=pool, progress=False)
    pd.testing.assert_frame_equal(mc.runs, reference.runs)


class FlakyExecutor(cf.Executor):
    """Runs chunks in threads; the first ``failures`` submissions of every chunk fail as
    if the worker process had died."""

    def __init__(self, failures: int) -> None:
        self.pool = cf.ThreadPoolExecutor(2)
        self.failures = failures
        self.seen: dict[tuple[int, ...], int] = {}

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[override]
        task = args[0]
        key = (*task["variants"], task["first"], task["count"])
        self.seen[key] = self.seen.get(key, 0) + 1
        if self.seen[key] <= self.failures:
            fut: cf.Future = cf.Future()
            fut.set_exception(cf.process.BrokenProcessPool("worker process died"))
            return fut
        return self.pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, **kwargs) -> None:  # type: ignore[override]
        self.pool.shutdown(wait=wait)


def test_chunks_of_dead_workers_are_retried_then_fail_clearly(reference) -> None:
    flaky = FlakyExecutor(failures=2)
    with pytest.warns(RuntimeWarning, match="retrying"):
        mc = monte_carlo(short(), 8, seed=5, variants=SYNC, executor=flaky, progress=False)
    pd.testing.assert_frame_equal(mc.runs, reference.runs)
    assert flaky.seen and all(v == 3 for v in flaky.seen.values())
    hopeless = FlakyExecutor(failures=100)
    with (
        warnings.catch_warnings(),
        pytest.raises(RuntimeError, match=r"failed 4 times.*worker process died"),
    ):
        warnings.simplefilter("ignore", RuntimeWarning)
        monte_carlo(short(), 2, seed=5, executor=hopeless, progress=False)
    assert max(hopeless.seen.values()) == 4
    flaky.shutdown()
    hopeless.shutdown()


def _python() -> tuple[list[str], dict[str, str]]:
    """The interpreter of this test with the same import path (installed or not)."""
    cmd = [sys.executable] + (["-S"] if sys.flags.no_site else [])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    return cmd, env


STUDY = """
import signal, sys, warnings
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in an interactive session
import uavform
from uavform.montecarlo import monte_carlo
sc = uavform.Scenario.paper()
sc.duration, sc.record_every, sc.settle_threshold = 30.0, 10, 6.0
warnings.simplefilter("ignore")
mc = monte_carlo(sc, {runs}, seed=9, variants={variants!r}, workers=1,
                 checkpoint=sys.argv[1], progress=False)
print("finished", mc.finished, "interrupted", mc.interrupted, flush=True)
"""


def _start_study(ckpt: Path, runs: int) -> subprocess.Popen[str]:
    cmd, env = _python()
    code = STUDY.format(runs=runs, variants=SYNC)
    return subprocess.Popen([*cmd, "-c", code, str(ckpt)], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip


def _wait_for_chunks(proc: subprocess.Popen[str], ckpt: Path, count: int) -> None:
    deadline = time.monotonic() + 60.0
    while len(list(ckpt.glob("chunk-*.npz"))) < count:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the study wrote no chunk in 60 s"
        time.sleep(0.002)


def _assert_no_run_lost_or_duplicated(mc: MonteCarloResult, runs: int) -> None:
    df = mc.runs
    assert len(df) == 2 * runs
    assert not df.duplicated(["variant", "run"]).any()
    for v in ("off", "estimator"):
        assert sorted(df.loc[df["variant"] == v, "run"]) == list(range(runs))


def test_resume_after_sigkill_loses_only_runs_in_flight(tmp_path) -> None:
    runs = 200
    ckpt = tmp_path / "study.ckpt"
    proc = _start_study(ckpt, runs)
    _wait_for_chunks(proc, ckpt, 2)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    written = len(list(ckpt.glob("chunk-*.npz")))
    assert written < 20  # the study was stopped mid-way
    # Debris of a killed writer and a damaged chunk file: ignored, never trusted.
    (ckpt / ".chunk-killed.tmp").write_bytes(b"PK\x03\x04 partial")
    (ckpt / "chunk-9999999999-0000001-v0-deadbeef.npz").write_bytes(b"not a zip")
    sc = short()
    with pytest.warns(RuntimeWarning, match="ignoring unreadable"):
        resumed = monte_carlo(sc, runs, seed=9, variants=SYNC, checkpoint=ckpt, progress=False)
    assert not (ckpt / ".chunk-killed.tmp").exists()
    assert (ckpt / ".damaged-chunk-9999999999-0000001-v0-deadbeef.npz").exists()
    assert 0 < resumed.resumed < 2 * runs
    fresh = monte_carlo(sc, runs, seed=9, variants=SYNC, workers=2, progress=False)
    pd.testing.assert_frame_equal(resumed.runs, fresh.runs)
    _assert_no_run_lost_or_duplicated(resumed, runs)
    # Once complete, a rerun computes nothing.
    again = monte_carlo(sc, runs, seed=9, variants=SYNC, checkpoint=ckpt, progress=False)
    assert again.resumed == 2 * runs
    pd.testing.assert_frame_equal(again.runs, fresh.runs)


def test_ctrl_c_returns_and_checkpoints_what_finished(tmp_path) -> None:
    runs = 200
    ckpt = tmp_path / "study.ckpt"
    proc = _start_study(ckpt, runs)
    _wait_for_chunks(proc, ckpt, 1)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    words = out.split()
    finished = int(words[words.index("finished") + 1])
    assert words[words.index("interrupted") + 1] == "True"
    assert 0 < finished < 2 * runs
    resumed = monte_carlo(short(), runs, seed=9, variants=SYNC, checkpoint=ckpt, progress=False)
    assert resumed.resumed == finished  # everything that finished was checkpointed
    _assert_no_run_lost_or_duplicated(resumed, runs)


HUNG_STUDY = """
import concurrent.futures as cf, signal, sys, time, warnings
signal.signal(signal.SIGINT, signal.default_int_handler)  # as in an interactive session
import uavform
from uavform.montecarlo import monte_carlo

class Hangs(cf.Executor):
    # Runs the first chunk; every later one goes to a worker that never answers.
    def __init__(self):
        self.pool, self.n = cf.ThreadPoolExecutor(1), 0
    def submit(self, fn, /, *args, **kwargs):
        self.n += 1
        return self.pool.submit(fn, *args, **kwargs) if self.n == 1 else cf.Future()

sc = uavform.Scenario.paper()
sc.duration, sc.record_every, sc.settle_threshold = 30.0, 10, 6.0
warnings.simplefilter("ignore")
mc = monte_carlo(sc, 40, seed=9, executor=Hangs(), checkpoint=sys.argv[1], progress=False)
print("finished", mc.finished, "interrupted", mc.interrupted, "at", time.monotonic(), flush=True)
"""


def test_ctrl_c_stops_a_study_on_an_executor_at_once(tmp_path) -> None:
    """The futures of the hung worker never finish: the study must still notice Ctrl-C
    (it waits on its futures with a timeout) and return the finished chunk."""
    ckpt = tmp_path / "study.ckpt"
    cmd, env = _python()
    proc = subprocess.Popen([*cmd, "-c", HUNG_STUDY, str(ckpt)], env=env, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    try:
        _wait_for_chunks(proc, ckpt, 1)
        time.sleep(0.3)  # the study is now waiting on futures that never finish
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()  # a study that missed Ctrl-C would wait forever
        proc.wait()
    assert proc.returncode == 0, err
    words = out.split()
    assert words[words.index("interrupted") + 1] == "True"
    finished = int(words[words.index("finished") + 1])
    assert finished == len(list(ckpt.glob("chunk-*.npz"))) * 2  # chunks of 2 runs here
    # Noticed within the wait's timeout (0.1 s), with room for a loaded machine.
    assert float(words[words.index("at") + 1]) - sent < 2.0


def test_each_variant_is_built_into_a_spec_once(monkeypatch) -> None:
    """monte_carlo builds each variant's spec once; the findings validate that spec
    instead of building their own (the findings' cache is emptied so that they run)."""
    from uavform import findings, spec
    from uavform.montecarlo import api

    built: list[str] = []

    def counting(sc: uavform.Scenario):
        built.append(sc.hash())
        return build_spec(sc)

    monkeypatch.setattr(findings, "_RUN_CACHE", type(findings._RUN_CACHE)())
    monkeypatch.setattr(spec, "build_spec", counting)
    monkeypatch.setattr(api, "build_spec", counting)
    mc = monte_carlo(short(), 2, seed=3, variants=SYNC, workers=1, progress=False)
    assert sorted(built) == sorted(mc.variant_hashes)
    assert len(set(built)) == 2


def test_checkpoint_of_another_study_is_refused(tmp_path) -> None:
    ckpt = tmp_path / "c"
    monte_carlo(short(), 2, seed=1, checkpoint=ckpt, progress=False)
    other = short()
    other.noise.position_std = 0.5
    with pytest.raises(ValueError, match="different scenario"):
        monte_carlo(other, 2, seed=1, checkpoint=ckpt, progress=False)
    with pytest.raises(ValueError, match="different seed"):
        monte_carlo(short(), 2, seed=2, checkpoint=ckpt, progress=False)
    with pytest.raises(ValueError, match="different variants"):
        monte_carlo(short(), 2, seed=1, variants=SYNC, checkpoint=ckpt, progress=False)
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "data.txt").write_text("x")
    with pytest.raises(ValueError, match="not a uavform checkpoint"):
        monte_carlo(short(), 2, checkpoint=tmp_path / "junk", progress=False)


@pytest.mark.parametrize("runs", [0, -3, 2.5, True])
def test_runs_must_be_a_positive_integer(runs) -> None:
    with pytest.raises(ValueError, match="runs"):
        monte_carlo(short(), runs, progress=False)


def test_bad_variants_name_the_variant_and_the_key() -> None:
    with pytest.raises(ValueError, match=r"variant 'typo'.*'sync\.mdoe'.*no field 'mdoe'"):
        monte_carlo(short(), 2, variants={"typo": {"sync.mdoe": "off"}}, progress=False)
    with pytest.raises(ValueError, match=r"variant 'bad'.*'sync\.c'.*invalid.*sync\.c"):
        monte_carlo(short(), 2, variants={"bad": {"sync.c": 2.0}}, progress=False)
    with pytest.raises(ValueError, match=r"variant 'x'.*uavs\[9\].*out of range"):
        monte_carlo(short(), 2, variants={"x": {"uavs[9].airspeed": 40.0}}, progress=False)
    with pytest.raises(ValueError, match=r"variant 'slow'.*invalid"):
        monte_carlo(short(), 2, variants={"slow": {"uavs[0].airspeed": -1.0}}, progress=False)
    with pytest.raises(TypeError, match="executor"):
        monte_carlo(short(), 2, executor=object(), progress=False)


def test_override_paths() -> None:
    sc = short()
    overrides = {
        "uavs[1].airspeed": 41.5,
        "noise": {"position_std": 0.25},
        "airframe.mass": 90.0,
        "formation.offsets[0]": [1.0, 2.0, 3.0],
    }
    v = apply_overrides(sc, overrides)
    assert v.uavs[1].airspeed == 41.5 and v.noise.position_std == 0.25
    assert v.airframe.mass == 90.0 and list(v.formation.offsets[0]) == [1.0, 2.0, 3.0]
    assert sc.uavs[1].airspeed == 39.0 and sc.airframe.mass == 85.0  # the original is untouched
    assert sc.formation.offsets[0, 0] == 0.0


def test_summary_and_compare_agree_with_scipy(reference) -> None:
    stats = pytest.importorskip("scipy.stats")
    # Closed forms: dof 1 (Cauchy) tan(π(p − ½)); dof 2 (2p − 1)/√(2p(1 − p)); the normal
    # limit for a huge dof; NaN outside [0.5, 1) and for dof <= 0.
    for p in (0.6, 0.9, 0.975, 0.999):
        assert t_quantile(p, 1) == pytest.approx(math.tan(math.pi * (p - 0.5)), rel=1e-12)
        two = (2 * p - 1) / math.sqrt(2 * p * (1 - p))
        assert t_quantile(p, 2) == pytest.approx(two, rel=1e-12)
        normal = NormalDist().inv_cdf(p)
        assert t_quantile(p, 1e9) == pytest.approx(normal, rel=1e-8)
    assert t_quantile(0.5, 7.5) == 0.0
    assert all(math.isnan(t_quantile(p, d)) for p, d in ((0.4, 3), (1.0, 3), (0.9, 0), (0.9, -1)))
    s = reference.summary
    x = reference.runs.query("variant == 'estimator'")["steady_state_error"].to_numpy()
    row = s.loc[("estimator", "steady_state_error")]
    lo, hi = stats.t.interval(0.95, x.size - 1, loc=x.mean(), scale=stats.sem(x))
    assert row["n"] == 8 and row["mean"] == pytest.approx(x.mean(), rel=1e-14)
    assert row["std"] == pytest.approx(x.std(ddof=1), rel=1e-12)
    assert (row["ci_low"], row["ci_high"]) == pytest.approx((lo, hi), rel=1e-9)
    assert s.loc[("off", "diverged"), "mean"] == 0.0
    y = reference.runs.query("variant == 'off'")["steady_state_error"].to_numpy()
    c = reference.compare("estimator", "off", "steady_state_error")
    t = stats.ttest_ind(x, y, equal_var=False)
    ci = t.confidence_interval(0.95)
    assert c.difference == pytest.approx(x.mean() - y.mean(), rel=1e-12)
    assert (c.ci_low, c.ci_high) == pytest.approx((ci.low, ci.high), rel=1e-9)
    with pytest.raises(ValueError, match="unknown variant"):
        reference.compare("estimator", "nope")
    with pytest.raises(ValueError, match="unknown metric"):
        reference.compare("estimator", "off", "speed")


def test_netcdf_round_trip_with_series(tmp_path) -> None:
    mc = monte_carlo(short(20.0), 3, seed=2, variants=SYNC, keep_series=5, progress=False)
    ds = mc.dataset
    assert dict(ds.sizes) == {"variant": 2, "run": 3, "uav": 5, "time": 21}
    assert ds["formation_error"].attrs["units"] == "m" and ds.attrs["seed"] == 2
    # The kept series are the simulator's own samples (every 5th record).
    sc = short(20.0)
    sc.sync.mode = "estimator"
    out = _core.simulate(build_spec(sc), 2, 1)
    np.testing.assert_array_equal(ds["formation_error"].sel(variant="estimator", run=1),
                                  np.asarray(out["formation_error"])[::5])  # fmt: skip
    np.testing.assert_array_equal(ds["time"], np.asarray(out["time"])[::5])
    path = tmp_path / "mc.nc"
    mc.to_netcdf(path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mc.nc"]  # no temporary left
    back = MonteCarloResult.from_netcdf(path)
    pd.testing.assert_frame_equal(back.runs, mc.runs)
    pd.testing.assert_frame_equal(back.summary, mc.summary)
    np.testing.assert_array_equal(back.slot_error_series, mc.slot_error_series)
    assert back.scenario == mc.scenario and back.variants == mc.variants


def test_cli_montecarlo_and_plot(tmp_path, capsys) -> None:
    toml = tmp_path / "short.toml"
    short(20.0).to_toml(toml)
    nc = tmp_path / "mc.nc"
    assert main(["montecarlo", str(toml), "--runs", "3", "--variants", "sync",
                 "--workers", "2", "--out", str(nc), "--keep-series"]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert "estimator" in text and "acceleration" in text and "steady-state error" in text
    assert main(["plot", str(nc), "--out", str(tmp_path / "fig")]) == 0
    assert (tmp_path / "fig" / "monte_carlo_summary.png").stat().st_size > 0
    assert (tmp_path / "fig" / "monte_carlo_formation_error.png").stat().st_size > 0


def test_checkpoint_whose_runs_this_code_does_not_make_is_refused(tmp_path) -> None:
    """The manifest pins the study, not the code: a checkpoint written by code that gives
    other results (here: one stored metric altered, as another version would have computed
    it) is refused on resume, naming the variant, the run and the metric, instead of being
    mixed into the study. An untouched checkpoint resumes to the fresh study's bits."""
    ckpt = tmp_path / "c"
    sc = short()
    first = monte_carlo(sc, 4, seed=3, variants=SYNC, checkpoint=ckpt, progress=False)
    resumed = monte_carlo(sc, 6, seed=3, variants=SYNC, checkpoint=ckpt, progress=False)
    assert resumed.resumed == 8
    fresh = monte_carlo(sc, 6, seed=3, variants=SYNC, workers=2, progress=False)
    pd.testing.assert_frame_equal(resumed.runs, fresh.runs)
    assert first.finished == 8
    # Alter the stored steady-state error of the lowest run of variant "estimator".
    for q in sorted(ckpt.glob("chunk-*.npz")):
        with np.load(q) as z:
            p = {k: np.array(z[k]) for k in z.files}
        hit = (p["variant"] == 1) & (p["run"] == 0)
        if hit.any():
            p["steady_state_error"][hit] *= 1.0 + 1e-12
            np.savez(q, **p)
            break
    else:
        raise AssertionError("no chunk holds run 0 of the second variant")
    with pytest.raises(ValueError, match=r"'estimator', run 0: steady_state_error"):
        monte_carlo(sc, 6, seed=3, variants=SYNC, checkpoint=ckpt, progress=False)


def test_a_batch_whose_tables_cannot_fit_is_refused_before_it_starts() -> None:
    """The batch's result tables and kept series are checked before anything is allocated
    or run: a billion runs keeping every recorded sample (151 samples × 6 values each, 7 TB)
    are refused at once, naming keep_series, not a MemoryError."""
    spec = build_spec(short())
    t0 = time.monotonic()
    with pytest.raises(uavform.ConfigError) as exc:
        _core.run_batch([spec], 0, 0, 10**9, 1, 1)
    assert exc.value.path == "keep_series" and "GB available" in str(exc.value)
    with pytest.raises(uavform.ConfigError) as exc:
        _core.run_batch([spec], 0, 0, 2**62, 1, 0)
    assert exc.value.path == "runs"
    assert time.monotonic() - t0 < 5.0


def test_weight_scale_override_scales_every_weight() -> None:
    from uavform.montecarlo import apply_overrides

    base = uavform.Scenario.paper()
    sc = apply_overrides(base, {"topology.weight_scale": 2.5}, "strong")
    assert np.allclose(sc.topology.adjacency, 2.5 * base.topology.adjacency)
    for bad in (0.0, -1.0, "x"):
        with pytest.raises(ValueError, match="topology.weight_scale"):
            apply_overrides(base, {"topology.weight_scale": bad}, "bad")
