"""Streamed output: ``simulate(scenario, seed, out="run.nc")`` writes the recorded series to
a netCDF file chunk by chunk while the run goes on (docs/architecture.md, "Streamed output").

The C++ loop holds one chunk of the per-UAV series (positions, e*, flight variables, slot
errors, and the wind, message ages and in-formation flags of the features that are on) and
hands it to :class:`_ChunkWriter` when it is full; the fleet's series (time, formation error,
minimum separation and its pair, the leader) are a few scalars a record and stay in memory,
so the run's metrics are those of the whole run. Memory is O(n · chunk) for any duration.

The file is written under a temporary name beside ``out`` and renamed over it once the run
has ended: a run cut short (an exception, Ctrl-C, a full disk) never replaces a good file
and leaves no temporary file behind; a killed process can leave its ``.NAME.<hex>.tmp``.
The finished file is the one :meth:`SimulationResult.to_netcdf` writes for the same run, bit
for bit in every array, and :func:`uavform.load_result` reads it back.
"""

from __future__ import annotations

import os
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from ._extras import require
from ._files import replaced_atomically
from .findings import Finding, issue, run_findings
from .scenario import Scenario
from .spec import build_spec

if TYPE_CHECKING:
    from .simulation import FloatArray, SimulationResult

#: A chunk's per-UAV series hold about this many bytes by default (``chunk_records=None``).
DEFAULT_CHUNK_BYTES = 64 * 2**20
#: The netCDF library's cache of file chunks per variable while a run streams [bytes]: its
#: default (64 MiB) would let the seventeen series' caches hold up to a gigabyte of what has
#: been written already; a chunk of the file is one record, written whole.
STREAM_CHUNK_CACHE = 2**20
#: The streamed runs writing now, and the library's cache setting from before the first of
#: them (restored when the last ends: the setting is process-wide).
_streaming_lock = threading.Lock()
_writers = 0
_saved_cache: Any = None
#: The fleet's series: one entry a record, kept whole (SimulationOutput in C++).
_FLEET = ("time", "formation_error", "min_separation", "closest_pair", "leader_position")


@dataclass(frozen=True)
class StreamedRun:
    """A run streamed to ``path`` (:func:`uavform.simulate` with ``out=``): its status and
    metrics (those of the whole run), the fleet's series of every record, and ``last``, the
    run's last chunk as a :class:`~uavform.SimulationResult` (its final state). ``load()``
    reads the whole run back; ``open()`` gives the file as a lazily loaded xarray Dataset."""

    path: Path
    seed: int
    scenario: Scenario = field(repr=False)
    status: str
    diverged_at: float | None
    diverged_uav: int | None
    reason: str
    settling_time: float | None
    steady_state_error: float | None
    records: int
    chunks: int
    time: FloatArray = field(repr=False)
    formation_error: FloatArray = field(repr=False)
    min_separation: FloatArray = field(repr=False)
    closest_pair: Any = field(repr=False)
    leader_position: FloatArray | None = field(repr=False)
    last: SimulationResult = field(repr=False)
    warnings: tuple[Finding, ...] = field(default=(), repr=False)

    @property
    def n(self) -> int:
        return self.last.n

    @property
    def link_stats(self) -> Any:
        """Per link, over the whole run (as :attr:`SimulationResult.link_stats`)."""
        return self.last.link_stats

    def load(self) -> SimulationResult:
        """The whole run, read from the file into memory."""
        from .simulation import SimulationResult

        return SimulationResult.from_netcdf(self.path)

    def open(self) -> Any:
        """The file as an xarray Dataset whose arrays are read when used (close it after)."""
        xr = require("xarray", "io", "reading netCDF needs xarray")
        return xr.open_dataset(self.path, decode_times=False, decode_timedelta=False)


def chunk_records(spec: Any, requested: Any) -> int:
    """Records a chunk holds: ``requested`` (a positive integer), or by default what fits in
    :data:`DEFAULT_CHUNK_BYTES`."""
    if requested is not None:
        if isinstance(requested, bool) or not isinstance(requested, (int, np.integer)):
            raise TypeError(f"chunk_records: expected an integer, got {type(requested).__name__}")
        if not 1 <= int(requested) < 2**62:
            raise ValueError(f"chunk_records = {requested} must be a positive integer")
        return int(requested)
    records = round(spec.duration / spec.dt) // spec.record_every + 1
    row_bytes = max(1, _core.output_bytes(spec) // records)
    return int(max(1, min(records, DEFAULT_CHUNK_BYTES // row_bytes)))


def _bound_chunk_cache(netCDF4: Any, change: int) -> None:
    """One more (+1) or one fewer (−1) streamed run writing: the first bounds the library's
    chunk cache, the last gives the setting from before back."""
    global _writers, _saved_cache
    with _streaming_lock:
        if change > 0 and _writers == 0:
            _saved_cache = netCDF4.get_chunk_cache()
            netCDF4.set_chunk_cache(STREAM_CHUNK_CACHE, *_saved_cache[1:])
        _writers += change
        if change < 0 and _writers == 0:
            netCDF4.set_chunk_cache(*_saved_cache)


class _ChunkWriter:
    """Writes the chunks the C++ loop hands over into the netCDF file at ``tmp``: the first
    through xarray (the layout of :meth:`SimulationResult.to_netcdf`, ``time`` unlimited),
    the next ones appended in place, and at the end the last chunk, the per-link counts over
    the whole run and the run's attributes."""

    def __init__(self, tmp: Path, scenario: Scenario, seed: int, found: tuple[Finding, ...]):
        self.tmp, self.scenario, self.seed, self.found = tmp, scenario, seed, found
        self.chunks = 0
        self._nc: Any = None
        self._netCDF4 = require("netCDF4", "io", "streamed output needs netCDF4")
        # The library's chunk cache (a process-wide setting) bounded while runs stream.
        _bound_chunk_cache(self._netCDF4, +1)
        self._counted = True

    def chunk_result(self, out: dict[str, Any]) -> SimulationResult:
        """The records of the chunk as a SimulationResult: a handed-over chunk holds only its
        records; the run's end holds the fleet's series whole, cut here to the chunk's."""
        from .simulation import _result

        rows = np.asarray(out["position"]).shape[0]
        part = dict(out)
        for k in _FLEET:
            if part[k] is not None:
                series = np.asarray(part[k])
                part[k] = series[series.shape[0] - rows :]
        return _result(part, self.scenario, self.seed, self.found)

    def write(self, out: dict[str, Any]) -> SimulationResult:
        res = self.chunk_result(out)
        first = int(out["first"])
        ds = res._series_dataset()
        if self._nc is None:
            if first != 0:
                raise RuntimeError("the first chunk of a streamed run must start at record 0")
            ds.attrs.update(res._file_attrs())
            ds.to_netcdf(self.tmp, unlimited_dims=["time"])
            self._nc = self._netCDF4.Dataset(self.tmp, "a")
        else:
            self._append(ds, first)
        self.chunks += 1
        return res

    def _append(self, ds: Any, first: int) -> None:
        stop = first + ds.sizes["time"]
        if self._nc.dimensions["time"].size != first:
            raise RuntimeError(
                f"streamed output: chunk starts at record {first}, the file holds "
                f"{self._nc.dimensions['time'].size}"
            )
        for name, var in ds.variables.items():
            if var.dims and var.dims[0] == "time":
                values = np.asarray(var.values)
                if values.dtype == np.bool_:
                    values = values.astype(np.int8)  # as xarray stores booleans
                self._nc.variables[name][first:stop] = values

    def finish(self, tail: dict[str, Any]) -> SimulationResult:
        """The last chunk (its records after the last hand-over), then the per-link counts
        and the run's attributes, which only the end of the run knows."""
        res = self.write(tail)
        ds = res._series_dataset()
        for name, var in ds.variables.items():
            if var.dims == ("link",):
                self._nc.variables[name][:] = np.asarray(var.values)
        self._nc.setncatts(res._file_attrs())
        self.close()
        return res

    def close(self) -> None:
        if self._nc is not None:
            self._nc.close()
            self._nc = None
        if self._counted:
            self._counted = False
            _bound_chunk_cache(self._netCDF4, -1)


def stream_run(
    scenario: Scenario,
    seed: int,
    max_output_bytes: int | None,
    threads: int,
    out: str | os.PathLike[str],
    records_per_chunk: Any = None,
    law: Any = None,
) -> StreamedRun:
    """``simulate(..., out=...)``: the arguments checked there."""
    require("xarray", "io", "streamed output needs xarray")
    require("netCDF4", "io", "streamed output needs netCDF4")
    if not isinstance(out, (str, os.PathLike)):
        raise TypeError(f"out: expected a path, got {type(out).__name__}")
    path = Path(out)
    if path.is_dir():
        raise IsADirectoryError(f"out = {str(path)!r} is a directory, not a file name")
    spec = build_spec(scenario)
    rows = chunk_records(spec, records_per_chunk)
    sc = scenario.copy()
    found = issue(run_findings(scenario, spec))
    with replaced_atomically(path) as tmp:
        writer = _ChunkWriter(tmp, sc, seed, found)
        try:
            sim = _core.Simulation(spec, seed, 0, max_output_bytes, threads, rows, writer.write)
            sim.set_guidance(law)  # a FlownLaw (docs/own_law.md), or None: the built-in law
            sim.run()
            tail = sim.take_result()
            last = writer.finish(tail)
        finally:
            writer.close()
    return StreamedRun(
        path=path,
        seed=seed,
        scenario=sc,
        status=last.status,
        diverged_at=last.diverged_at,
        diverged_uav=last.diverged_uav,
        reason=last.reason,
        settling_time=last.settling_time,
        steady_state_error=last.steady_state_error,
        records=int(np.asarray(tail["time"]).shape[0]),
        chunks=writer.chunks,
        time=np.asarray(tail["time"]),
        formation_error=np.asarray(tail["formation_error"]),
        min_separation=np.asarray(tail["min_separation"]),
        closest_pair=np.asarray(tail["closest_pair"]).astype(np.int64),
        leader_position=None
        if tail["leader_position"] is None
        else np.asarray(tail["leader_position"]),
        last=last,
        warnings=found,
    )


__all__ = ["DEFAULT_CHUNK_BYTES", "StreamedRun", "chunk_records", "stream_run"]
