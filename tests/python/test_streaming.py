"""Streamed output (docs/architecture.md, "Streamed output"): ``simulate(..., out=path)``
writes the run in chunks, holds one chunk in memory, and leaves a file equal to the
in-memory run's; a run cut short never replaces a good file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import uavform
from uavform import ConfigError, Scenario, _core
from uavform.scenario import Event
from uavform.spec import build_spec
from uavform.streaming import STREAM_CHUNK_CACHE, StreamedRun, _ChunkWriter

netCDF4 = pytest.importorskip("netCDF4")

ARRAYS = ("time", "position", "airspeed", "flight_path_angle", "course", "pitch", "heading",
          "bank", "slot_error", "formation_error", "cross_coupled_error", "wind",
          "ground_speed", "active", "message_age", "min_separation", "closest_pair")  # fmt: skip
SCALARS = ("status", "diverged_at", "diverged_uav", "reason", "settling_time",
           "steady_state_error", "seed")  # fmt: skip


def _conditions() -> Scenario:
    """The paper's formation in a gusty crosswind behind a delayed, lossy radio, with a UAV
    lost and a link down during the run: every per-UAV series of the file is recorded."""
    sc = Scenario.paper()
    sc.duration = 12.0
    sc.record_every = 3
    sc.wind.steady = (2.0, -4.0, 0.0)
    sc.comm.delay, sc.comm.period, sc.comm.loss = 0.05, 0.04, 0.2
    sc.events = [Event(time=4.0, kind="uav_lost", uav=4), Event(time=6.0, kind="link_down",
                                                                edges=[(0, 1)])]  # fmt: skip
    return sc


def _same_run(a: uavform.SimulationResult, b: uavform.SimulationResult) -> None:
    for name in ARRAYS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape, name
        assert np.array_equal(x, y, equal_nan=True), name
    for name in SCALARS:
        assert getattr(a, name) == getattr(b, name), name
    for k in uavform.simulation.LINK_STATS_COLUMNS:
        assert np.array_equal(
            np.asarray(a.link_stats[k]), np.asarray(b.link_stats[k]), equal_nan=True
        ), k
    assert a.scenario == b.scenario
    assert [f.code for f in a.warnings] == [f.code for f in b.warnings]


@pytest.mark.parametrize("chunk", [1, 7, 10_000])
def test_the_streamed_file_is_the_in_memory_run(tmp_path: Path, chunk: int) -> None:
    sc = _conditions()
    mem = uavform.simulate(sc, seed=4)
    streamed = uavform.simulate(sc, seed=4, out=tmp_path / "run.nc", chunk_records=chunk)
    assert isinstance(streamed, StreamedRun)
    records = mem.time.shape[0]
    assert streamed.records == records
    assert streamed.chunks == -(-records // chunk)  # the last one holds the rest
    _same_run(uavform.load_result(tmp_path / "run.nc"), mem)  # type: ignore[arg-type]
    # Whole-run metrics and fleet series, and the last chunk's records.
    assert streamed.steady_state_error == mem.steady_state_error
    assert streamed.settling_time == mem.settling_time
    assert np.array_equal(streamed.formation_error, mem.formation_error)
    tail = streamed.last
    assert np.array_equal(tail.time, mem.time[-tail.time.shape[0] :])
    assert np.array_equal(tail.position, mem.position[-tail.time.shape[0] :])
    # The file to_netcdf writes reads back the same as the streamed one.
    mem.to_netcdf(tmp_path / "whole.nc")
    _same_run(uavform.load_result(tmp_path / "whole.nc"), streamed.load())  # type: ignore[arg-type]
    with streamed.open() as ds:
        assert ds.sizes["time"] == records


def test_a_leader_and_threads_stream_the_same_run(tmp_path: Path) -> None:
    sc = Scenario.mission()
    sc.duration, sc.events = 20.0, []
    mem = uavform.simulate(sc, seed=1)
    streamed = uavform.simulate(sc, seed=1, out=tmp_path / "m.nc", chunk_records=9, threads=2)
    assert mem.leader_position is not None and streamed.leader_position is not None
    assert np.array_equal(streamed.leader_position, mem.leader_position)
    loaded = streamed.load()
    _same_run(loaded, mem)
    assert np.array_equal(loaded.leader_position, mem.leader_position)  # type: ignore[arg-type]


def test_a_diverged_run_streams_up_to_its_last_good_record(tmp_path: Path) -> None:
    sc = Scenario.paper()
    sc.guidance.gamma = 400.0  # far beyond the inner loop
    mem = uavform.simulate(sc)
    assert mem.status == "diverged"
    streamed = uavform.simulate(sc, out=tmp_path / "d.nc", chunk_records=50)
    assert (streamed.status, streamed.diverged_at, streamed.reason) == (
        mem.status,
        mem.diverged_at,
        mem.reason,
    )
    _same_run(streamed.load(), mem)


def test_memory_holds_one_chunk_whatever_the_duration(tmp_path: Path) -> None:
    """A run whose whole output is over the budget is refused in memory, with the bytes it
    needs and a record_every that fits, and runs streamed under the same budget."""
    sc = Scenario.paper()
    sc.duration, sc.record_every = 200.0, 1
    whole = _core.output_bytes(build_spec(sc))
    limit = whole // 4
    with pytest.raises(ConfigError, match=r"record_every: .* would fit") as err:
        uavform.simulate(sc, max_output_bytes=limit)
    assert f"need {whole} bytes, more than the limit of {limit} bytes" in str(err.value)
    run = uavform.simulate(sc, max_output_bytes=limit, out=tmp_path / "long.nc", chunk_records=500)
    assert run.records == 10_001 and run.chunks == 21  # dt 0.02 s: 10,000 steps
    # Even one chunk must fit: the refusal names the field and a chunk that fits.
    with pytest.raises(ConfigError, match=r"chunk_records: .* chunk_records = \d+ \(or fewer\)"):
        uavform.simulate(sc, max_output_bytes=limit, out=tmp_path / "x.nc", chunk_records=10_001)
    assert not (tmp_path / "x.nc").exists()


@pytest.mark.parametrize("failure", [OSError("No space left on device"), KeyboardInterrupt()])
def test_a_run_cut_short_never_replaces_a_good_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: BaseException
) -> None:
    path = tmp_path / "run.nc"
    cache = netCDF4.get_chunk_cache()
    good = uavform.simulate(Scenario.paper(), seed=3)
    good.to_netcdf(path)
    before = path.read_bytes()
    calls = {"n": 0}
    append = _ChunkWriter._append

    def fail_on_third(self: _ChunkWriter, ds: object, first: int) -> None:
        calls["n"] += 1
        if calls["n"] == 2:
            raise failure
        append(self, ds, first)

    monkeypatch.setattr(_ChunkWriter, "_append", fail_on_third)
    with pytest.raises(type(failure)):
        uavform.simulate(_conditions(), out=path, chunk_records=5)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]  # no temporary file left
    assert netCDF4.get_chunk_cache() == cache  # the library's setting given back


def test_the_chunk_cache_is_bounded_while_streaming_and_given_back(tmp_path: Path) -> None:
    """The netCDF library's per-variable chunk cache (64 MiB by default) would hold written
    chunks of every series; bounded during the run, restored after."""
    before = netCDF4.get_chunk_cache()
    seen = []
    write = _ChunkWriter.write

    def spy(self: _ChunkWriter, out: dict) -> object:
        seen.append(netCDF4.get_chunk_cache()[0])
        return write(self, out)

    _ChunkWriter.write = spy  # type: ignore[method-assign]
    try:
        uavform.simulate(Scenario.paper(), out=tmp_path / "c.nc", chunk_records=3000)
    finally:
        _ChunkWriter.write = write  # type: ignore[method-assign]
    assert seen and set(seen) == {STREAM_CHUNK_CACHE}
    assert netCDF4.get_chunk_cache() == before


def test_bad_stream_arguments_are_refused(tmp_path: Path) -> None:
    sc = Scenario.paper()
    for bad in (0, -3, 1.5, True):
        with pytest.raises((TypeError, ValueError), match="chunk_records"):
            uavform.simulate(sc, out=tmp_path / "a.nc", chunk_records=bad)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="chunk_records: only a streamed run"):
        uavform.simulate(sc, chunk_records=10)
    with pytest.raises(TypeError, match="out: expected a path"):
        uavform.simulate(sc, out=3)  # type: ignore[call-overload]
    with pytest.raises(IsADirectoryError, match="directory"):
        uavform.simulate(sc, out=tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_the_cli_streams_a_run_with_events(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The summary's radio and events lines read the last chunk (the mission loses a UAV)."""
    from uavform.cli import main

    path = tmp_path / "mission.nc"
    assert main(["run", "mission", "--out", str(path)]) == 0
    printed = capsys.readouterr().out
    mem = uavform.simulate(Scenario.mission())
    alive = int(mem.active[-1].sum())
    assert f"{alive} of {mem.n} UAVs in the formation at the end" in printed
    _same_run(uavform.load_result(path), mem)  # type: ignore[arg-type]


def test_the_cli_streams_its_out_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from uavform.cli import main

    path = tmp_path / "cli.nc"
    assert main(["run", "--seed", "2", "--out", str(path)]) == 0
    printed = capsys.readouterr().out
    assert f"results streamed to {path}" in printed and "steady-state error" in printed
    mem = uavform.simulate(Scenario.paper(), seed=2)
    _same_run(uavform.load_result(path), mem)  # type: ignore[arg-type]
    # The summary's last row is the run's last record.
    assert f"{mem.slot_error[-1, 4]:13.4f}" in printed
