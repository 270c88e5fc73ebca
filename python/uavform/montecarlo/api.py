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


def _variant_findings(names: list[str], scs: list[Scenario]) -> list[Finding]:
    """The findings of every variant (:func:`uavform.check`): a finding all variants share
    once, as it is; one that only some have with their names in front of its message."""
    per = []
    for v, sc in zip(names, scs, strict=True):
        try:
            per.append(run_findings(sc))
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

    # Each variant is parsed once (apply_overrides) and checked once in C++ (build_spec);
    # plain dictionaries are made only to ship the variants to remote workers.
    base = scenario.copy()
    names = list(variants)
    scs = [apply_overrides(base, variants[v], v) for v in names]
    dicts = [sc.to_dict() for sc in scs] if executor is not None else []
    specs = []
    for v, sc in zip(names, scs, strict=True):
        try:
            specs.append(build_spec(sc))
        except (ValueError, TypeError) as exc:
            raise ValueError(f"variant {v!r} makes the scenario invalid: {exc}") from None
    n = base.n
    for v, sc in zip(names, scs, strict=True):
        if sc.n != n:
            raise ValueError(f"variant {v!r}: has {sc.n} UAVs but the scenario has {n}")
    found = issue(_variant_findings(names, scs))
    stride = _series_stride(keep_series, scs[0])
    series_time: FloatArray | None = None
    if stride:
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
        series_time = (q * scs[0].record_every).astype(float) * scs[0].dt
    hashes = [sc.hash() for sc in scs]

    ckpt: Checkpoint | None = None
    loaded: list[dict[str, np.ndarray]] = []
    if checkpoint is not None:
        manifest = {
            "format": FORMAT,
            "version": 1,
            "scenario_hash": base.hash(),
            "variants": [{"name": v, "hash": h} for v, h in zip(names, hashes, strict=True)],
            "overrides": jsonable(dict(variants)),
            "seed": seed,
            "runs": runs,
            "uavs": n,
            "series_stride": stride,
            "uavform_version": _core.__version__,
        }
        ckpt = Checkpoint(checkpoint, manifest)
    try:
        if ckpt is not None:
            loaded = ckpt.load(n, len(names), 0 if series_time is None else series_time.size)
            _check_reproduced(loaded, specs, names, seed, stride, ckpt)
        index, data, _, _ = assemble(loaded, len(names), runs, n, None)
        done_mask = np.zeros((len(names), runs), dtype=bool)
        done_mask[:, index] = data["status"] >= 0
        resumed = int(done_mask.sum())
        missing = [np.flatnonzero(~done_mask[v]).astype(np.int64) for v in range(len(names))]

        if executor is not None:
            slots = executor_slots(executor)
            per = max(1, math.ceil(runs / max(1, math.ceil(4 * slots / len(names)))))
            if ckpt is not None:
                per = min(per, max(1, math.ceil(runs / _CHECKPOINT_CHUNKS)))
        else:
            per = runs if ckpt is None else max(1, math.ceil(runs / _CHECKPOINT_CHUNKS))
        chunks = plan(missing, per, split_variants=executor is not None)

        bar = Progress(progress, len(names) * runs, resumed)
        study = Study(names, dicts, specs, seed, stride, ckpt, bar, resumed)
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

    index, data, fe, sl = assemble(study.payloads, len(names), runs, n, series_time)
    result = MonteCarloResult(
        scenario=base,
        variants={v: variants[v] for v in names},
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
            f"Monte Carlo study interrupted: {result.finished} of {len(names) * runs} runs "
            f"finished{where}",
            RuntimeWarning,
            stacklevel=2,
        )
    return result
