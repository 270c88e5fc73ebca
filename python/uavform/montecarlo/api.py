"""``monte_carlo(scenario, runs, ...)``: validate the study, plan its chunks, run them and
assemble the result (docs/montecarlo.md)."""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Mapping
from concurrent.futures import Executor
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..findings import Finding, issue, run_findings
from ..scenario import Scenario
from ..spec import build_spec
from .checkpoint import FORMAT, Checkpoint
from .execution import (
    Interrupt,
    Progress,
    Study,
    executor_slots,
    is_dask_client,
    payload_of_batch,
    plan,
)
from .overrides import apply_overrides, jsonable
from .result import MonteCarloResult, assemble

FloatArray = NDArray[np.float64]

_CHECKPOINT_CHUNKS = 20  # a checkpointed study writes about this many chunks per variant
_SERIES_POINTS = 500  # keep_series=True keeps about this many samples per run


def _series_stride(keep_series: bool | int, scenario: Scenario) -> int:
    if isinstance(keep_series, (bool, np.bool_)):
        if not keep_series:
            return 0
        steps = round(scenario.duration / scenario.dt)
        records = steps // scenario.record_every + 1
        return max(1, math.ceil((records - 1) / _SERIES_POINTS))
    if isinstance(keep_series, (int, np.integer)) and keep_series >= 1:
        return int(keep_series)
    raise ValueError(
        f"keep_series = {keep_series!r}: expected True/False or a decimation stride >= 1 "
        "(keep every k-th recorded sample)"
    )


def _check_int(value: Any, name: str, lo: int, hi: int | None = None) -> int:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} = {value!r} must be an integer")
    if value < lo or (hi is not None and value > hi):
        rng = f">= {lo}" if hi is None else f"in [{lo}, {hi}]"
        raise ValueError(f"{name} = {value} must be {rng}")
    return int(value)


def _check_reproduced(
    loaded: list[dict[str, np.ndarray]],
    specs: list[Any],
    names: list[str],
    seed: int,
    stride: int,
    ckpt: Checkpoint,
) -> None:
    """Refuse a checkpoint whose runs this code does not make. The manifest pins the study
    (scenario, variants, seed), not the code that flew it: a version that computes other
    results would otherwise be mixed in silently. One stored run of each variant (its lowest
    index) is flown again and must match bit for bit, every metric and series (runs are
    bit-identical for a seed whatever the workers or chunks, so any difference is the code)."""
    first: dict[int, tuple[int, dict[str, np.ndarray], int]] = {}
    for p in loaded:
        for v in np.unique(p["variant"]).tolist():
            rows = np.flatnonzero(p["variant"] == v)
            k = int(rows[np.argmin(p["run"][rows])])
            if v not in first or int(p["run"][k]) < first[v][0]:
                first[v] = (int(p["run"][k]), p, k)
    for v, (r, p, k) in sorted(first.items()):
        out = _core.run_batch([specs[v]], seed, r, 1, 1, stride)
        now = payload_of_batch(out, [v])
        for key, stored in p.items():
            if key in ("variant", "run", "series_time"):
                continue
            a = np.asarray(stored[k])
            b = np.asarray(now[key][0]) if key in now else None
            if b is None or not np.array_equal(a, b, equal_nan=a.dtype.kind == "f"):
                raise ValueError(
                    f"checkpoint {ckpt.path}: its runs are not the ones this code makes "
                    f"(written by uavform {ckpt.written_by}, this is {_core.__version__}): "
                    f"variant {names[v]!r}, run {r}: {key} was {a!r}, is now "
                    f"{b!r}; use another checkpoint path, or delete it to start over"
                )


def _variant_findings(names: list[str], scs: list[Scenario], specs: list[Any]) -> list[Finding]:
    """The findings of every variant (:func:`uavform.check`), from the specs built already:
    a finding all variants share once, as it is; one that only some have with their names
    in front of its message."""
    per = []
    for v, sc, spec in zip(names, scs, specs, strict=True):
        try:
            per.append(run_findings(sc, spec))
        except (ValueError, TypeError) as exc:
            raise ValueError(f"variant {v!r} makes the scenario invalid: {exc}") from None
    out: list[Finding] = []
    for v, found in zip(names, per, strict=True):
        for f in found:
            if all(f in other for other in per):
                if f not in out:
                    out.append(f)
            else:
                out.append(replace(f, message=f"variant {v!r}: {f.message}"))
    return out


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def _check_arguments(
    scenario: Any,
    runs: Any,
    seed: Any,
    workers: Any,
    executor: Any,
    variants: Any,
) -> tuple[int, int, int | None, Mapping[str, Mapping[str, Any]]]:
    """The arguments of :func:`monte_carlo` checked (types and ranges), with the default
    variant filled in."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    runs = _check_int(runs, "runs", 1)
    seed = _check_int(seed, "seed", 0, 2**64 - 1)
    if workers is not None:
        workers = _check_int(workers, "workers", 1)
    if executor is not None and not (is_dask_client(executor) or isinstance(executor, Executor)):
        raise TypeError(
            "executor: expected a dask.distributed.Client or a concurrent.futures.Executor, "
            f"got {type(executor).__name__}"
        )
    if variants is None:
        variants = {"baseline": {}}
    if not isinstance(variants, Mapping) or not variants:
        raise ValueError("variants: expected a non-empty mapping of names to overrides")
    for name in variants:
        if not isinstance(name, str) or not name:
            raise ValueError(f"variants: names must be non-empty strings, got {name!r}")
    return runs, seed, workers, variants


class _Variants:
    """The variants of a study, each parsed once (apply_overrides) and built once into its
    C++ spec (build_spec), which the findings validate and the local runs fly; plain
    dictionaries are made only to ship the variants to remote workers."""

    def __init__(
        self, scenario: Scenario, variants: Mapping[str, Mapping[str, Any]], remote: bool
    ) -> None:
        self.base = scenario.copy()
        self.names = list(variants)
        self.scenarios = [apply_overrides(self.base, variants[v], v) for v in self.names]
        self.dicts = [sc.to_dict() for sc in self.scenarios] if remote else []
        self.specs: list[Any] = []
        for v, sc in zip(self.names, self.scenarios, strict=True):
            try:
                self.specs.append(build_spec(sc))
            except (ValueError, TypeError) as exc:
                raise ValueError(f"variant {v!r} makes the scenario invalid: {exc}") from None
        for v, sc in zip(self.names, self.scenarios, strict=True):
            if sc.n != self.base.n:
                raise ValueError(
                    f"variant {v!r}: has {sc.n} UAVs but the scenario has {self.base.n}"
                )


def _series_time(stride: int, names: list[str], scs: list[Scenario]) -> FloatArray | None:
    """The times of the kept series samples (None without ``keep_series``); every variant
    must record on the same grid."""
    if not stride:
        return None
    grid = (scs[0].duration, scs[0].dt, scs[0].record_every)
    for v, sc in zip(names, scs, strict=True):
        if (sc.duration, sc.dt, sc.record_every) != grid:
            raise ValueError(
                f"variant {v!r}: keep_series needs the same duration, dt and record_every "
                "in every variant"
            )
    steps = round(scs[0].duration / scs[0].dt)
    records = steps // scs[0].record_every + 1
    q = np.arange(0, records, stride, dtype=np.int64)
    return (q * scs[0].record_every).astype(float) * scs[0].dt


def _open_checkpoint(
    path: str | os.PathLike[str],
    v: _Variants,
    variants: Mapping[str, Mapping[str, Any]],
    hashes: list[str],
    seed: int,
    runs: int,
    stride: int,
) -> Checkpoint:
    """The checkpoint directory of this study, its manifest pinning the study."""
    manifest = {
        "format": FORMAT,
        "version": 1,
        "scenario_hash": v.base.hash(),
        "variants": [{"name": n, "hash": h} for n, h in zip(v.names, hashes, strict=True)],
        "overrides": jsonable(dict(variants)),
        "seed": seed,
        "runs": runs,
        "uavs": v.base.n,
        "series_stride": stride,
        "uavform_version": _core.__version__,
    }
    return Checkpoint(path, manifest)


def _resume(
    ckpt: Checkpoint | None,
    v: _Variants,
    runs: int,
    seed: int,
    stride: int,
    series_time: FloatArray | None,
) -> tuple[list[dict[str, np.ndarray]], int, list[NDArray[np.int64]]]:
    """The runs a checkpoint holds (checked to be this code's), how many, and the run
    indices each variant still misses."""
    loaded: list[dict[str, np.ndarray]] = []
    if ckpt is not None:
        samples = 0 if series_time is None else series_time.size
        loaded = ckpt.load(v.base.n, len(v.names), samples)
        _check_reproduced(loaded, v.specs, v.names, seed, stride, ckpt)
    index, data, _, _ = assemble(loaded, len(v.names), runs, v.base.n, None)
    done_mask = np.zeros((len(v.names), runs), dtype=bool)
    done_mask[:, index] = data["status"] >= 0
    missing = [np.flatnonzero(~done_mask[k]).astype(np.int64) for k in range(len(v.names))]
    return loaded, int(done_mask.sum()), missing


def _chunk_runs(runs: int, n_variants: int, executor: Any, checkpointed: bool) -> int:
    """Runs per chunk: about four chunks per executor slot; about _CHECKPOINT_CHUNKS chunks
    per variant with a checkpoint; otherwise one chunk of all runs."""
    if executor is not None:
        slots = executor_slots(executor)
        per = max(1, math.ceil(runs / max(1, math.ceil(4 * slots / n_variants))))
        if checkpointed:
            per = min(per, max(1, math.ceil(runs / _CHECKPOINT_CHUNKS)))
        return per
    return runs if not checkpointed else max(1, math.ceil(runs / _CHECKPOINT_CHUNKS))


def monte_carlo(
    scenario: Scenario,
    runs: int,
    seed: int = 0,
    variants: Mapping[str, Mapping[str, Any]] | None = None,
    workers: int | None = None,
    executor: Any = None,
    checkpoint: str | os.PathLike[str] | None = None,
    keep_series: bool | int = False,
    progress: bool = True,
) -> MonteCarloResult:
    """Run ``runs`` noise realizations of ``scenario`` in each variant.

    ``variants`` maps a name to overrides of scenario fields by dotted path
    (``{"no sync": {"sync.mode": "off"}, "estimator": {"sync.mode": "estimator"}}``;
    ``uavs[2].airspeed``, ``airframe.mass`` and nested mappings work too); default: one
    variant ``"baseline"`` without overrides. ``workers``: C++ threads (default: one per
    available core; with an executor, threads per chunk, default 1). ``executor``: a
    ``dask.distributed.Client`` or any ``concurrent.futures.Executor``: chunks go to it
    and a chunk whose worker died is retried (up to 4 attempts). ``checkpoint``: a
    directory that receives each finished chunk; the same call resumes from it.
    ``keep_series``: True keeps the formation and slot errors decimated to about 500
    samples per run, an integer k every k-th recorded sample. Ctrl-C stops between runs
    and returns (and checkpoints) the finished runs with ``interrupted`` set. The
    warning-level findings of the variants (:func:`uavform.check`) are issued once, as
    :class:`~uavform.UavformWarning`, before the runs, and kept in ``warnings``.
    """
    runs, seed, workers, variants = _check_arguments(
        scenario, runs, seed, workers, executor, variants
    )
    v = _Variants(scenario, variants, executor is not None)
    found = issue(_variant_findings(v.names, v.scenarios, v.specs))
    stride = _series_stride(keep_series, v.scenarios[0])
    series_time = _series_time(stride, v.names, v.scenarios)
    hashes = [sc.hash() for sc in v.scenarios]
    ckpt = None
    if checkpoint is not None:
        ckpt = _open_checkpoint(checkpoint, v, variants, hashes, seed, runs, stride)
    try:
        loaded, resumed, missing = _resume(ckpt, v, runs, seed, stride, series_time)
        per = _chunk_runs(runs, len(v.names), executor, ckpt is not None)
        chunks = plan(missing, per, split_variants=executor is not None)
        bar = Progress(progress, len(v.names) * runs, resumed)
        study = Study(v.names, v.dicts, v.specs, seed, stride, ckpt, bar, resumed)
        study.payloads.extend(loaded)
        try:
            with Interrupt() as stop:
                if executor is None:
                    interrupted = study.run_local(chunks, workers or _default_workers(), stop)
                else:
                    interrupted = study.run_executor(executor, chunks, workers or 1, stop)
        finally:
            bar.close()
    finally:
        if ckpt is not None:
            ckpt.close()

    index, data, fe, sl = assemble(study.payloads, len(v.names), runs, v.base.n, series_time)
    result = MonteCarloResult(
        scenario=v.base,
        variants={name: variants[name] for name in v.names},
        variant_hashes=hashes,
        seed=seed,
        requested_runs=runs,
        run=index,
        data=data,
        series_time=series_time,
        formation_error_series=fe,
        slot_error_series=sl,
        resumed=resumed,
        interrupted=interrupted,
        warnings=found,
    )
    if interrupted:
        where = f"; the checkpoint {checkpoint} holds them" if checkpoint is not None else ""
        warnings.warn(
            f"Monte Carlo study interrupted: {result.finished} of {len(v.names) * runs} runs "
            f"finished{where}",
            RuntimeWarning,
            stacklevel=2,
        )
    return result
