"""Monte Carlo noise studies (SPEC §10, §11): ``uavform.monte_carlo(scenario, runs, ...)``.

A study runs ``runs`` noise realizations of one scenario, optionally in several variants
(overrides of the scenario: ``{"estimator": {"sync.mode": "estimator"}}``). Run ``k`` of a
variant is the simulation with noise streams of (study seed, run index ``k``), so every
number is the same whatever the worker count, the split into chunks, the executor, or an
interruption and resume in between.

Work is cut into *chunks* (one or more variants × a range of run indices). Locally a chunk
is one call of the C++ batch runner (``_core.run_batch``: a thread pool, GIL released); with
``executor=`` each chunk goes to a worker as a plain scenario dictionary plus run range, and
the worker builds the C++ specification itself.

Checkpoints are directories::

    study.ckpt/manifest.json       what the study is (scenario and variant hashes, seed, ...)
    study.ckpt/chunk-*.npz         the finished runs of one chunk (written to a temporary
                                   name, fsync'ed, then renamed: never partial)

Rerunning the same call with the same checkpoint loads the finished runs and computes the
missing ones only; a checkpoint of another study is refused.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import re
import signal
import sys
import threading
import time
import uuid
import warnings
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from pathlib import Path
from statistics import NormalDist
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .airframe import FIELDS as _AIRFRAME_FIELDS
from .airframe import Airframe
from .scenario import Scenario
from .spec import build_spec

FloatArray = NDArray[np.float64]

#: Per-run scalar metrics, in the column order of :attr:`MonteCarloResult.runs`.
METRICS = (
    "diverged_at",
    "diverged_uav",
    "settling_time",
    "steady_state_error",
    "peak_formation_error",
    "final_formation_error",
)
UNITS = {
    "diverged_at": "s",
    "settling_time": "s",
    "steady_state_error": "m",
    "peak_formation_error": "m",
    "final_formation_error": "m",
    "rms_slot_error": "m",
    "formation_error": "m",
    "slot_error": "m",
    "time": "s",
    "diverged": "1",
    "settled": "1",
}
STATUS_NAMES = {-1: "not_run", 0: "ok", 1: "diverged"}

_MAX_ATTEMPTS = 4  # a chunk whose worker died is tried at most this often
_CHECKPOINT_CHUNKS = 20  # a checkpointed study writes about this many chunks per variant
_SERIES_POINTS = 500  # keep_series=True keeps about this many samples per run
_FORMAT = "uavform-montecarlo-checkpoint"


# --------------------------------------------------------------------------- statistics
def _betainc(a: float, b: float, x: float) -> float:
    """Regularized incomplete beta I_x(a, b) (continued fraction, modified Lentz)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    if x > (a + 1.0) / (a + b + 2.0):  # the fraction converges fast below this point
        return 1.0 - _betainc(b, a, 1.0 - x)
    log_front = (
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 1000):
        m2 = 2 * m
        for num in (
            m * (b - m) * x / ((a + m2 - 1.0) * (a + m2)),
            -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0)),
        ):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + num / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-15:
            break
    return math.exp(log_front) * h / a


def t_quantile(p: float, dof: float) -> float:
    """Quantile of Student's t distribution with ``dof`` (> 0, not necessarily integer)
    degrees of freedom, for 0.5 <= p < 1."""
    if not (0.5 <= p < 1.0) or not dof > 0 or math.isnan(dof):
        return math.nan
    if p == 0.5:
        return 0.0
    if dof > 1e7:  # the normal limit, closer than the bisection can resolve
        return NormalDist().inv_cdf(p)
    # P(|T| > t) = I_x(dof/2, 1/2) with x = dof / (dof + t^2): bisect on x.
    target = 2.0 * (1.0 - p)
    lo, hi = 0.0, 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _betainc(0.5 * dof, 0.5, mid) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-17 + 1e-15 * mid:
            break
    x = 0.5 * (lo + hi)
    return math.sqrt(dof * (1.0 - x) / x)


def _mean_ci(x: FloatArray) -> tuple[float, float, float, float, int]:
    """Mean, sample std, and the 95 % t interval of the mean of the finite values."""
    v = x[np.isfinite(x)]
    n = int(v.size)
    if n == 0:
        return (math.nan, math.nan, math.nan, math.nan, 0)
    mean = float(v.mean())
    if n < 2:
        return (mean, math.nan, math.nan, math.nan, n)
    std = float(v.std(ddof=1))
    half = t_quantile(0.975, n - 1) * std / math.sqrt(n)
    return (mean, std, mean - half, mean + half, n)


@dataclass(frozen=True)
class Comparison:
    """Difference of means ``mean(a) - mean(b)`` with its 95 % Welch interval."""

    a: str
    b: str
    metric: str
    difference: float
    ci_low: float
    ci_high: float
    std_error: float
    dof: float
    n_a: int
    n_b: int

    @property
    def significant(self) -> bool:
        """The interval excludes zero."""
        return bool(self.ci_low > 0.0 or self.ci_high < 0.0)


def welch(a: FloatArray, b: FloatArray) -> tuple[float, float, float, float, float]:
    """(difference, ci_low, ci_high, std_error, dof) of mean(a) - mean(b), Welch's t."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    if a.size < 2 or b.size < 2:
        raise ValueError(
            f"compare: need at least 2 finite values in each group, got {a.size} and {b.size}"
        )
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    diff = float(a.mean() - b.mean())
    se = math.sqrt(va + vb)
    if se == 0.0:
        return (diff, diff, diff, 0.0, math.inf)
    dof = (va + vb) ** 2 / (va**2 / (a.size - 1) + vb**2 / (b.size - 1))
    half = t_quantile(0.975, dof) * se
    return (diff, diff - half, diff + half, se, float(dof))


# --------------------------------------------------------------------------- variants
_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[-?\d+\])*)$")
_AIRFRAME_NAMES = {name for name, _, _ in _AIRFRAME_FIELDS}


def _field_names(obj: Any) -> list[str]:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return [f.name for f in dataclasses.fields(obj)]
    if isinstance(obj, Airframe):
        return sorted(_AIRFRAME_NAMES)
    return []


def _set_path(root: Scenario, key: str, value: Any) -> None:
    """Set the field at dotted path ``key`` (``sync.mode``, ``uavs[2].airspeed``,
    ``airframe.mass``) of ``root``; KeyError with the reason for a path that names no field."""
    if not isinstance(key, str) or not key:
        raise KeyError(f"expected a dotted field path, got {key!r}")
    parts = key.split(".")
    obj: Any = root
    holder: tuple[Any, str] = (root, "")
    where = "scenario"
    for depth, part in enumerate(parts):
        m = _PART.match(part)
        if m is None:
            raise KeyError(f"{part!r} is not a field name (with optional [index])")
        name = m.group(1)
        idx = [int(i) for i in re.findall(r"\[(-?\d+)\]", m.group(2))]
        last = depth == len(parts) - 1
        if isinstance(obj, Airframe):
            if name not in _AIRFRAME_NAMES or idx or not last:
                raise KeyError(f"{where} has no parameter {part!r}")
            parent, attr = holder
            setattr(parent, attr, obj.replace(**{name: value}))
            return
        names = _field_names(obj)
        if name not in names:
            hint = f" (fields: {', '.join(names)})" if names else ""
            raise KeyError(f"{where} has no field {name!r}{hint}")
        if last and not idx:
            if isinstance(value, Mapping) and _field_names(getattr(obj, name)):
                for sub, v in value.items():
                    _set_path(root, f"{key}.{sub}", v)
                return
            setattr(obj, name, value)
            return
        holder = (obj, name)
        child = getattr(obj, name)
        where = f"{where}.{name}" if where != "scenario" else name
        for j, i in enumerate(idx):
            if not isinstance(child, (list, np.ndarray)):
                raise KeyError(f"{where} cannot be indexed")
            if not -len(child) <= i < len(child):
                raise KeyError(f"{where}[{i}] is out of range (length {len(child)})")
            if last and j == len(idx) - 1:
                if isinstance(child, np.ndarray):
                    child = child.astype(float)
                    child[i] = value
                    setattr(obj, name, child)  # the whole array, never a view of a default
                else:
                    child[i] = value
                return
            child = child[i]
            where = f"{where}[{i}]"
        if child is None:
            raise KeyError(f"{where} is not set in the scenario, so {key!r} cannot be changed")
        obj = child


def _jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.integer, np.floating, np.bool_)):
        return v.item()
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, complex):
        return [v.real, v.imag]
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    if hasattr(v, "to_dict"):
        return _jsonable(v.to_dict())
    return repr(v)


def apply_overrides(scenario: Scenario, overrides: Mapping[str, Any], name: str = "") -> Scenario:
    """A validated copy of ``scenario`` with the dotted-path ``overrides`` applied.
    ValueError names the variant and the key for unknown keys and invalid results."""
    label = f"variant {name!r}" if name else "overrides"
    if not isinstance(overrides, Mapping):
        raise ValueError(
            f"{label}: expected a mapping of field paths to values, got {type(overrides).__name__}"
        )
    sc = scenario.copy()
    for key, value in overrides.items():
        try:
            _set_path(sc, key, value)
        except KeyError as exc:
            msg = exc.args[0] if exc.args else ""
            raise ValueError(f"{label}: unknown override key {key!r}: {msg}") from None
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{label}: override {key!r} = {value!r}: {exc}") from None
    keys = ", ".join(map(repr, overrides)) or "(none)"
    try:
        out = Scenario.from_dict(sc.to_dict())
    except (ValueError, TypeError, AttributeError) as exc:
        raise ValueError(f"{label} (overrides {keys}) makes the scenario invalid: {exc}") from None
    return out


# --------------------------------------------------------------------------- chunks
@dataclass(frozen=True)
class _Chunk:
    variants: tuple[int, ...]
    first: int
    count: int

    def label(self, names: Sequence[str]) -> str:
        vs = ", ".join(repr(names[v]) for v in self.variants)
        return f"runs {self.first}..{self.first + self.count - 1} of {vs}"


def _plan(
    missing: Sequence[NDArray[np.int64]], chunk_runs: int, split_variants: bool
) -> list[_Chunk]:
    """Chunks covering the missing run indices of each variant; variants that miss the same
    runs share chunks (unless ``split_variants``)."""
    groups: dict[tuple[int, ...], list[int]] = {}
    for v, m in enumerate(missing):
        if m.size:
            groups.setdefault(tuple(int(r) for r in m), []).append(v)
    chunks: list[_Chunk] = []
    for runs, vs in groups.items():
        r = np.asarray(runs, dtype=np.int64)
        breaks = np.flatnonzero(np.diff(r) != 1) + 1
        for seg in np.split(r, breaks):
            for start in range(0, seg.size, chunk_runs):
                part = seg[start : start + chunk_runs]
                sets = [(v,) for v in vs] if split_variants else [tuple(vs)]
                for s in sets:
                    chunks.append(_Chunk(s, int(part[0]), int(part.size)))
    chunks.sort(key=lambda c: (c.first, c.variants))
    return chunks


def _payload(out: Mapping[str, Any], variants: Sequence[int]) -> dict[str, np.ndarray]:
    """The finished runs of a batch as flat arrays (one entry per run)."""
    st = np.asarray(out["status"])
    vv, kk = np.nonzero(st >= 0)
    p: dict[str, np.ndarray] = {
        "variant": np.asarray(variants, dtype=np.int32)[vv],
        "run": (int(out["first_run"]) + kk).astype(np.int64),
        "status": st[vv, kk].astype(np.int8),
        "diverged_uav": np.asarray(out["diverged_uav"])[vv, kk].astype(np.int32),
        "rms_slot_error": np.array(np.asarray(out["rms_slot_error"])[vv, kk], dtype=float),
    }
    for k in METRICS:
        if k != "diverged_uav":
            p[k] = np.array(np.asarray(out[k])[vv, kk], dtype=float)
    if "series_time" in out:
        p["series_time"] = np.array(out["series_time"], dtype=float)
        p["formation_error_series"] = np.array(np.asarray(out["formation_error_series"])[vv, kk])
        p["slot_error_series"] = np.array(np.asarray(out["slot_error_series"])[vv, kk])
    return p


def _run_chunk(task: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """Run one chunk in a worker process: build the specs from the scenario dictionaries,
    call the C++ batch runner, return the finished runs. Picklable by reference."""
    specs = [build_spec(Scenario.from_dict(d)) for d in task["scenarios"]]
    out = _core.run_batch(
        specs,
        int(task["seed"]),
        int(task["first"]),
        int(task["count"]),
        int(task.get("threads", 1)),
        int(task["series_stride"]),
    )
    return _payload(out, task["variants"])


# --------------------------------------------------------------------------- checkpoint
class _Checkpoint:
    """A checkpoint directory: a manifest plus one ``.npz`` file per finished chunk."""

    def __init__(self, path: str | os.PathLike[str], manifest: dict[str, Any]) -> None:
        self.path = Path(path)
        self._lock_fh: Any = None
        p = self.path
        if p.exists() and not p.is_dir():
            raise ValueError(f"checkpoint {p}: exists and is not a directory")
        p.mkdir(parents=True, exist_ok=True)
        self._lock()
        try:
            self._open(manifest)
        except BaseException:
            self.close()
            raise

    def _open(self, manifest: dict[str, Any]) -> None:
        p = self.path
        mpath = p / "manifest.json"
        if mpath.exists():
            try:
                old = json.loads(mpath.read_text())
            except (OSError, ValueError) as exc:
                raise ValueError(f"checkpoint {p}: unreadable manifest.json ({exc})") from None
            self._check(old, manifest)
            if old.get("runs", 0) < manifest["runs"]:
                self._write_json(mpath, {**old, "runs": manifest["runs"]})
        else:
            others = [
                q.name
                for q in p.iterdir()
                if not q.name.startswith(".") and q.name != "manifest.json"
            ]
            if others:
                raise ValueError(
                    f"checkpoint {p}: directory is not empty and has no manifest.json "
                    f"(not a uavform checkpoint: {others[0]!r})"
                )
            self._write_json(mpath, manifest)
        # Temporary files of a writer that was killed: never complete, safe to drop.
        for q in p.glob(".chunk-*.tmp"):
            with contextlib.suppress(OSError):
                q.unlink()

    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - no advisory locks on this platform
            return
        fh = open(self.path / ".lock", "a+")  # noqa: SIM115 - held until close()
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise ValueError(f"checkpoint {self.path}: in use by another running study") from None
        self._lock_fh = fh

    def close(self) -> None:
        if self._lock_fh is not None:
            self._lock_fh.close()
            self._lock_fh = None

    @staticmethod
    def _check(old: Mapping[str, Any], new: Mapping[str, Any]) -> None:
        if old.get("format") != _FORMAT:
            raise ValueError("checkpoint: manifest.json is not a uavform Monte Carlo manifest")
        if old.get("version") != new["version"]:
            raise ValueError(
                f"checkpoint: format version {old.get('version')} is not supported "
                f"(expected {new['version']})"
            )
        for key, what in (
            ("scenario_hash", "a different scenario"),
            ("variants", "different variants"),
            ("seed", "a different seed"),
            ("series_stride", "a different keep_series setting"),
            ("uavs", "a different number of UAVs"),
        ):
            if old.get(key) != new[key]:
                was, now = old.get(key), new[key]
                if key == "variants":  # names with short content hashes
                    was, now = (
                        [f"{v.get('name')} ({str(v.get('hash'))[:12]})" for v in x or []]
                        for x in (was, now)
                    )
                elif key == "scenario_hash":
                    was, now = str(was)[:16], str(now)[:16]
                raise ValueError(
                    f"checkpoint was written by {what}: {key} {was!r} != {now!r}; use "
                    "another checkpoint path, or delete it to start over"
                )

    def _fsync_dir(self) -> None:
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except OSError:  # pragma: no cover
            return
        try:
            os.fsync(fd)
        except OSError:  # pragma: no cover - e.g. directories on some filesystems
            pass
        finally:
            os.close(fd)

    def _atomic(self, final: Path, write: Callable[[Any], None]) -> None:
        # A fresh name opened exclusively (permissions from the umask, unlike mkstemp).
        tmp = self.path / f".chunk-{uuid.uuid4().hex}.tmp"
        try:
            with open(tmp, "xb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, final)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
        self._fsync_dir()

    def _write_json(self, final: Path, data: Mapping[str, Any]) -> None:
        blob = json.dumps(data, indent=2, sort_keys=True).encode()
        self._atomic(final, lambda fh: fh.write(blob))

    def write(self, chunk: _Chunk, payload: Mapping[str, np.ndarray]) -> None:
        if payload["run"].size == 0:
            return
        vs = "_".join(str(v) for v in chunk.variants)
        name = f"chunk-{chunk.first:010d}-{chunk.count:07d}-v{vs}-{uuid.uuid4().hex[:8]}.npz"
        arrays: dict[str, Any] = dict(payload)
        self._atomic(self.path / name, lambda fh: np.savez(fh, **arrays))

    def load(self, n: int, n_variants: int, series_len: int) -> list[dict[str, np.ndarray]]:
        out = []
        for q in sorted(self.path.glob("chunk-*.npz")):
            try:
                with np.load(q, allow_pickle=False) as z:
                    p = {k: np.array(z[k]) for k in z.files}
                k = p["run"].size
                ok = (
                    p["rms_slot_error"].shape == (k, n)
                    and p["variant"].shape == (k,)
                    and bool(np.all((p["variant"] >= 0) & (p["variant"] < n_variants)))
                    and all(p[m].shape == (k,) for m in METRICS)
                )
                if series_len:
                    ok = ok and p["formation_error_series"].shape == (k, series_len)
                if not ok:
                    raise ValueError("unexpected array shapes")
            except Exception as exc:  # a damaged file: its runs are simply computed again
                aside = q.with_name(f".damaged-{q.name}")
                with contextlib.suppress(OSError):
                    os.replace(q, aside)
                warnings.warn(
                    f"checkpoint {self.path}: ignoring unreadable {q.name} ({exc}); "
                    f"moved aside to {aside.name}, its runs are computed again",
                    RuntimeWarning,
                    stacklevel=3,
                )
                continue
            out.append(p)
        return out


# --------------------------------------------------------------------------- result
class MonteCarloResult:
    """The outcome of :func:`monte_carlo`.

    ``runs``: one row per finished (variant, run); ``summary``: mean, std and the 95 %
    interval of the mean per variant and metric; ``dataset``: everything as an xarray
    Dataset (series when kept). Diverged runs have NaN settling time and steady-state
    metrics (their divergence is counted by the ``diverged`` metric of the summary); a run
    that never settles has NaN settling time (``settled`` counts the ones that did).
    """

    def __init__(
        self,
        *,
        scenario: Scenario,
        variants: Mapping[str, Mapping[str, Any]],
        variant_hashes: Sequence[str],
        seed: int,
        requested_runs: int,
        run: NDArray[np.int64],
        data: Mapping[str, np.ndarray],
        series_time: FloatArray | None = None,
        formation_error_series: FloatArray | None = None,
        slot_error_series: FloatArray | None = None,
        resumed: int = 0,
        interrupted: bool = False,
        version: str | None = None,
    ) -> None:
        self.scenario = scenario
        self.variants = {k: dict(v) for k, v in variants.items()}
        self.variant_names = list(self.variants)
        self.variant_hashes = list(variant_hashes)
        self.seed = int(seed)
        self.requested_runs = int(requested_runs)
        self.run_index = np.asarray(run, dtype=np.int64)
        self._data = {k: np.asarray(v) for k, v in data.items()}
        self.series_time = series_time
        self.formation_error_series = formation_error_series
        self.slot_error_series = slot_error_series
        #: runs loaded from a checkpoint instead of being computed in this call
        self.resumed = int(resumed)
        self.interrupted = bool(interrupted)
        self.version = version if version is not None else _core.__version__
        self._runs: Any = None
        self._summary: Any = None
        self._dataset: Any = None

    # ---------------------------------------------------------------- basic facts
    @property
    def n(self) -> int:
        return int(self._data["rms_slot_error"].shape[2])

    @property
    def status(self) -> NDArray[np.int8]:
        """(variant, run) status codes: 0 ok, 1 diverged, -1 not run."""
        return np.asarray(self._data["status"], dtype=np.int8)

    @property
    def finished(self) -> int:
        return int(np.count_nonzero(self.status >= 0))

    @property
    def complete(self) -> bool:
        """Every requested run of every variant finished."""
        cols = np.searchsorted(self.run_index, np.arange(self.requested_runs))
        if np.any(cols >= self.run_index.size):
            return False
        if not np.array_equal(self.run_index[cols], np.arange(self.requested_runs)):
            return False
        return bool(np.all(self.status[:, cols] >= 0))

    def metric(self, name: str) -> FloatArray:
        """(variant, run) array of a metric (``rms_slot_error``: (variant, run, uav))."""
        if name not in self._data:
            raise ValueError(f"unknown metric {name!r} (one of {', '.join(self._data)})")
        return self._data[name]

    def __repr__(self) -> str:
        return (
            f"MonteCarloResult({len(self.variant_names)} variants "
            f"{self.variant_names}, {self.finished} runs finished of "
            f"{len(self.variant_names) * self.requested_runs}, seed {self.seed})"
        )

    # ---------------------------------------------------------------- tables
    @property
    def runs(self) -> Any:
        """pandas DataFrame: one row per finished (variant, run), ordered by variant then
        run; columns variant, run, seed, status, the metrics, rms_slot_error_<i>."""
        if self._runs is None:
            import pandas as pd

            st = self.status
            vv, kk = np.nonzero(st >= 0)
            cols: dict[str, Any] = {
                "variant": pd.Categorical(
                    [self.variant_names[v] for v in vv], categories=self.variant_names
                ),
                "run": self.run_index[kk],
                "seed": np.full(vv.size, self.seed, dtype=np.uint64),
                "status": [STATUS_NAMES[int(s)] for s in st[vv, kk]],
            }
            for m in METRICS:
                cols[m] = self._data[m][vv, kk]
            rms = self._data["rms_slot_error"][vv, kk]
            for i in range(self.n):
                cols[f"rms_slot_error_{i}"] = rms[:, i]
            self._runs = pd.DataFrame(cols)
        return self._runs

    def _metric_columns(self) -> list[str]:
        return [
            "diverged",
            "settled",
            "settling_time",
            "steady_state_error",
            "peak_formation_error",
            "final_formation_error",
            *(f"rms_slot_error_{i}" for i in range(self.n)),
        ]

    def _values(self, variant: str, metric: str) -> FloatArray:
        df = self.runs
        sub = df[df["variant"] == variant]
        if metric == "diverged":
            return (sub["status"] == "diverged").to_numpy(dtype=float)
        if metric == "settled":
            return np.isfinite(sub["settling_time"].to_numpy(dtype=float)).astype(float)
        if metric not in sub.columns or metric in ("variant", "run", "seed", "status"):
            raise ValueError(
                f"unknown metric {metric!r} (one of {', '.join(self._metric_columns())})"
            )
        return sub[metric].to_numpy(dtype=float)

    @property
    def summary(self) -> Any:
        """pandas DataFrame indexed by (variant, metric): mean, std, ci_low, ci_high (95 %
        t interval of the mean), n (finite values). ``diverged``/``settled`` are fractions."""
        if self._summary is None:
            import pandas as pd

            rows = []
            for v in self.variant_names:
                for m in self._metric_columns():
                    mean, std, lo, hi, n = _mean_ci(self._values(v, m))
                    rows.append((v, m, mean, std, lo, hi, n))
            df = pd.DataFrame(
                rows, columns=["variant", "metric", "mean", "std", "ci_low", "ci_high", "n"]
            )
            self._summary = df.set_index(["variant", "metric"])
        return self._summary

    def compare(self, a: str, b: str, metric: str = "steady_state_error") -> Comparison:
        """mean(a) - mean(b) of ``metric`` with its 95 % Welch interval."""
        for name in (a, b):
            if name not in self.variants:
                raise ValueError(
                    f"compare: unknown variant {name!r} (one of {', '.join(self.variant_names)})"
                )
        xa, xb = self._values(a, metric), self._values(b, metric)
        diff, lo, hi, se, dof = welch(xa, xb)
        return Comparison(
            a, b, metric, diff, lo, hi, se, dof,
            int(np.isfinite(xa).sum()), int(np.isfinite(xb).sum()),
        )  # fmt: skip

    def series_quantiles(self, q: Sequence[float]) -> FloatArray:
        """(variant, len(q), time) quantiles of the formation-error series over the runs
        (NaN where no run has a sample: diverged runs stop at their divergence)."""
        if self.formation_error_series is None:
            raise ValueError("no series in this study: run monte_carlo(..., keep_series=True)")
        fe = self.formation_error_series
        out = np.full((fe.shape[0], len(q), fe.shape[2]), np.nan)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns
            for v in range(fe.shape[0]):
                out[v] = np.nanquantile(fe[v], np.asarray(q, dtype=float), axis=0)
        return out

    # ---------------------------------------------------------------- xarray / files
    @property
    def dataset(self) -> Any:
        """xarray Dataset: dims variant, run, uav (and time with series); attributes carry
        the seed, the scenario (hash and TOML) and the variants."""
        if self._dataset is None:
            self._dataset = self._build_dataset()
        return self._dataset

    def _build_dataset(self) -> Any:
        import tomli_w
        import xarray as xr

        coords: dict[str, Any] = {
            "variant": np.array(self.variant_names, dtype=object),
            "run": self.run_index,
            "uav": np.arange(self.n),
        }
        vr = ("variant", "run")
        data: dict[str, Any] = {
            "status": (vr, self.status),
            "diverged_uav": (vr, self._data["diverged_uav"].astype(np.int32)),
            "rms_slot_error": ((*vr, "uav"), self._data["rms_slot_error"]),
        }
        for m in METRICS:
            if m != "diverged_uav":
                data[m] = (vr, self._data[m])
        if self.series_time is not None:
            coords["time"] = self.series_time
            data["formation_error"] = ((*vr, "time"), self.formation_error_series)
            data["slot_error"] = ((*vr, "time", "uav"), self.slot_error_series)
        ds = xr.Dataset(data, coords=coords)
        for k, u in UNITS.items():
            if k in ds:
                ds[k].attrs["units"] = u
        ds["status"].attrs.update(
            {"flag_values": np.array([-1, 0, 1], dtype=np.int8),
             "flag_meanings": "not_run ok diverged"}
        )  # fmt: skip
        ds["diverged_uav"].attrs["description"] = "UAV index that diverged, -1 if none"
        ds["rms_slot_error"].attrs["description"] = (
            "RMS slot error over the steady-state window (last quarter)"
        )
        ds.attrs.update(
            {
                "title": "uavform Monte Carlo study",
                "uavform_version": self.version,
                "seed": self.seed,
                "runs_requested": self.requested_runs,
                "complete": int(self.complete),
                "interrupted": int(self.interrupted),
                "resumed_runs": self.resumed,
                "scenario_hash": self.scenario.hash(),
                "scenario_toml": tomli_w.dumps(self.scenario.to_dict()),
                "variants_json": json.dumps(_jsonable(self.variants)),
                "variant_hashes": json.dumps(self.variant_hashes),
            }
        )
        return ds

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write :attr:`dataset` atomically (a temporary file renamed over ``path``)."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        tmp = p.with_name(f".{p.name}.{uuid.uuid4().hex}.tmp")
        try:
            self.dataset.to_netcdf(tmp)
            os.replace(tmp, p)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise

    @classmethod
    def from_netcdf(cls, path: str | os.PathLike[str]) -> MonteCarloResult:
        """Read a file written by :meth:`to_netcdf`."""
        import tomllib
        import xarray as xr

        with xr.open_dataset(path) as ds0:
            ds = ds0.load()
        if ds.attrs.get("title") != "uavform Monte Carlo study":
            raise ValueError(f"{path}: not a uavform Monte Carlo netCDF file")
        scenario = Scenario.from_dict(tomllib.loads(ds.attrs["scenario_toml"]))
        variants = json.loads(ds.attrs["variants_json"])
        names = [str(v) for v in ds["variant"].values]
        data: dict[str, np.ndarray] = {
            "status": ds["status"].values.astype(np.int8),
            "diverged_uav": ds["diverged_uav"].values.astype(np.int32),
            "rms_slot_error": ds["rms_slot_error"].values.astype(float),
        }
        for m in METRICS:
            if m != "diverged_uav":
                data[m] = ds[m].values.astype(float)
        series = "time" in ds.coords
        return cls(
            scenario=scenario,
            variants={n: variants.get(n, {}) for n in names},
            variant_hashes=json.loads(ds.attrs["variant_hashes"]),
            seed=int(ds.attrs["seed"]),
            requested_runs=int(ds.attrs["runs_requested"]),
            run=ds["run"].values.astype(np.int64),
            data=data,
            series_time=ds["time"].values.astype(float) if series else None,
            formation_error_series=ds["formation_error"].values if series else None,
            slot_error_series=ds["slot_error"].values if series else None,
            resumed=int(ds.attrs.get("resumed_runs", 0)),
            interrupted=bool(ds.attrs.get("interrupted", 0)),
            version=str(ds.attrs.get("uavform_version", "")),
        )


def _assemble(
    payloads: Sequence[Mapping[str, np.ndarray]],
    n_variants: int,
    runs: int,
    n: int,
    series_time: FloatArray | None,
) -> tuple[NDArray[np.int64], dict[str, np.ndarray], FloatArray | None, FloatArray | None]:
    """Grid (variant, run) arrays from chunk payloads; duplicate runs are kept once."""
    have = [p for p in payloads if p["run"].size]
    var = np.concatenate([p["variant"] for p in have]) if have else np.zeros(0, np.int32)
    run = np.concatenate([p["run"] for p in have]) if have else np.zeros(0, np.int64)
    keep = np.flatnonzero(run < runs)
    # One entry per (variant, run): a run computed twice (a retried chunk) is identical.
    _, first = np.unique(var[keep].astype(np.int64) * (runs + 1) + run[keep], return_index=True)
    sel = keep[first]

    def cat(key: str) -> np.ndarray:
        return np.concatenate([p[key] for p in have])[sel]

    var, run = var[sel], run[sel]
    index = np.unique(run)
    col = np.searchsorted(index, run)
    R = index.size
    data: dict[str, np.ndarray] = {
        "status": np.full((n_variants, R), -1, dtype=np.int8),
        "diverged_uav": np.full((n_variants, R), -1, dtype=np.int32),
        "rms_slot_error": np.full((n_variants, R, n), np.nan),
    }
    for m in METRICS:
        if m != "diverged_uav":
            data[m] = np.full((n_variants, R), np.nan)
    fe = sl = None
    if series_time is not None:
        T = series_time.size
        fe = np.full((n_variants, R, T), np.nan)
        sl = np.full((n_variants, R, T, n), np.nan)
    if sel.size:
        for key, arr in data.items():
            arr[var, col] = cat(key)
        if fe is not None and sl is not None:
            fe[var, col] = cat("formation_error_series")
            sl[var, col] = cat("slot_error_series").reshape(sel.size, -1, n)
    return index, data, fe, sl


# --------------------------------------------------------------------------- execution
class _Progress:
    def __init__(self, enabled: bool, total: int, initial: int) -> None:
        self._bar: Any = None
        if enabled and total > 0 and sys.stderr.isatty():
            try:
                from tqdm import tqdm
            except ImportError:  # pragma: no cover - tqdm is a dependency
                return
            self._bar = tqdm(
                total=total, initial=initial, unit="run", desc="Monte Carlo", mininterval=0.5
            )

    def set(self, value: int) -> None:
        if self._bar is not None and value > self._bar.n:
            self._bar.update(value - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _is_dask_client(obj: Any) -> bool:
    mod = type(obj).__module__
    if not mod.startswith("distributed"):
        return False
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover
        return False
    return isinstance(obj, Client)


def _executor_slots(executor: Any) -> int:
    if _is_dask_client(executor):
        with contextlib.suppress(Exception):
            workers = executor.scheduler_info()["workers"].values()
            return max(1, sum(int(w.get("nthreads", 1)) for w in workers))
    slots = getattr(executor, "_max_workers", None)
    return int(slots) if isinstance(slots, int) and slots > 0 else 4


def _retryable(exc: BaseException) -> bool:
    """Failures of the machinery (a dead worker process, a lost connection), not of the
    study: input errors would fail again the same way."""
    return not isinstance(exc, (ValueError, TypeError, KeyboardInterrupt))


class _Study:
    """One call of monte_carlo: the plan, the finished payloads and the checkpoint."""

    def __init__(
        self,
        names: list[str],
        dicts: list[dict[str, Any]],
        specs: list[Any],
        seed: int,
        stride: int,
        checkpoint: _Checkpoint | None,
        progress: _Progress,
        done: int,
    ) -> None:
        self.names, self.dicts, self.specs = names, dicts, specs
        self.seed, self.stride, self.ckpt = seed, stride, checkpoint
        self.progress = progress
        self.done = done
        self.payloads: list[dict[str, np.ndarray]] = []

    def finish(self, chunk: _Chunk, payload: dict[str, np.ndarray]) -> None:
        if self.ckpt is not None:
            self.ckpt.write(chunk, payload)
        self.payloads.append(payload)
        self.done += int(payload["run"].size)
        self.progress.set(self.done)

    # Local: the C++ batch runs in a helper thread (GIL released) while this thread
    # updates the progress bar and waits for Ctrl-C.
    def run_local(self, chunks: Sequence[_Chunk], workers: int, stop: _Interrupt) -> bool:
        control = _core.BatchControl()
        stop.on_interrupt(control.cancel)
        for chunk in chunks:
            if stop.requested:
                return True
            box: dict[str, Any] = {}

            def target(c: _Chunk = chunk, b: dict[str, Any] = box) -> None:
                try:
                    b["out"] = _core.run_batch(
                        [self.specs[v] for v in c.variants], self.seed, c.first, c.count,
                        workers, self.stride, control,
                    )  # fmt: skip
                except BaseException as exc:  # re-raised in the calling thread
                    b["error"] = exc

            base = self.done - int(control.completed)
            th = threading.Thread(target=target, name="uavform-monte-carlo", daemon=True)
            th.start()
            try:
                while th.is_alive():
                    th.join(0.1)
                    self.progress.set(base + int(control.completed))
            except KeyboardInterrupt:  # a second Ctrl-C: give up at once
                control.cancel()
                raise
            if "error" in box:
                raise box["error"]
            self.finish(chunk, _payload(box["out"], chunk.variants))
            if stop.requested or control.cancelled:
                return True
        return False

    def task(self, chunk: _Chunk, threads: int) -> dict[str, Any]:
        return {
            "scenarios": [self.dicts[v] for v in chunk.variants],
            "variants": list(chunk.variants),
            "first": chunk.first,
            "count": chunk.count,
            "seed": self.seed,
            "series_stride": self.stride,
            "threads": threads,
        }

    def run_executor(
        self, executor: Any, chunks: Sequence[_Chunk], threads: int, stop: _Interrupt
    ) -> bool:
        dask = _is_dask_client(executor)

        def submit(chunk: _Chunk) -> Any:
            if dask:
                return executor.submit(_run_chunk, self.task(chunk, threads), pure=False)
            return executor.submit(_run_chunk, self.task(chunk, threads))

        window = max(2, 2 * _executor_slots(executor))
        queue = list(chunks)
        pending: dict[Any, tuple[_Chunk, int]] = {}
        attempts: dict[_Chunk, list[str]] = {}

        def launch(chunk: _Chunk) -> None:
            try:
                fut = submit(chunk)
            except Exception as exc:
                raise RuntimeError(
                    f"Monte Carlo: the executor refused {chunk.label(self.names)}: "
                    f"{type(exc).__name__}: {exc}. A concurrent.futures pool whose worker died "
                    "is broken for good; use a fresh one (finished chunks are in the "
                    "checkpoint, if any) or a dask.distributed Client, which replaces dead "
                    "workers"
                ) from exc
            pending[fut] = (chunk, len(attempts.setdefault(chunk, [])) + 1)

        try:
            while queue or pending:
                if stop.requested:
                    for fut in pending:
                        with contextlib.suppress(Exception):
                            fut.cancel()
                    return True
                while queue and len(pending) < window:
                    launch(queue.pop(0))
                ready = [f for f in pending if f.done()]
                if not ready:
                    time.sleep(0.02)
                    continue
                for fut in ready:
                    chunk, attempt = pending.pop(fut)
                    try:
                        payload = fut.result()
                    except Exception as exc:
                        if not _retryable(exc):
                            raise
                        attempts[chunk].append(f"{type(exc).__name__}: {exc}")
                        if attempt >= _MAX_ATTEMPTS:
                            raise RuntimeError(
                                f"Monte Carlo: {chunk.label(self.names)} failed {attempt} "
                                f"times (the worker died or was lost each time); last error: "
                                f"{attempts[chunk][-1]}"
                            ) from exc
                        warnings.warn(
                            f"Monte Carlo: {chunk.label(self.names)} failed on attempt "
                            f"{attempt} ({attempts[chunk][-1]}); retrying",
                            RuntimeWarning,
                            stacklevel=4,
                        )
                        queue.insert(0, chunk)
                        continue
                    self.finish(chunk, payload)
        except BaseException:
            for fut in pending:
                with contextlib.suppress(Exception):
                    fut.cancel()
            raise
        return False


class _Interrupt:
    """Ctrl-C during a study: the first SIGINT asks the study to stop between runs (the
    finished runs are returned and checkpointed); a second one raises KeyboardInterrupt.
    Only the main thread can catch signals; elsewhere this does nothing."""

    def __init__(self) -> None:
        self.requested = False
        self._callbacks: list[Callable[[], None]] = []
        self._previous: Any = None
        self._installed = False

    def on_interrupt(self, fn: Callable[[], None]) -> None:
        self._callbacks.append(fn)

    def _handler(self, signum: int, frame: Any) -> None:
        self.requested = True
        for fn in self._callbacks:
            fn()
        signal.signal(signal.SIGINT, self._previous)

    def __enter__(self) -> _Interrupt:
        # Only in place of Python's own handler: an ignored SIGINT or the caller's own
        # handler stay as they are.
        if (
            threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        ):
            self._previous = signal.signal(signal.SIGINT, self._handler)
            self._installed = True
        return self

    def __exit__(self, *exc: object) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)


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
    and returns (and checkpoints) the finished runs with ``interrupted`` set.
    """
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    runs = _check_int(runs, "runs", 1)
    seed = _check_int(seed, "seed", 0, 2**64 - 1)
    if workers is not None:
        workers = _check_int(workers, "workers", 1)
    if executor is not None and not (_is_dask_client(executor) or isinstance(executor, Executor)):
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

    base = Scenario.from_dict(scenario.to_dict())
    names = list(variants)
    scs = [apply_overrides(base, variants[v], v) for v in names]
    dicts = [sc.to_dict() for sc in scs]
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

    ckpt: _Checkpoint | None = None
    loaded: list[dict[str, np.ndarray]] = []
    if checkpoint is not None:
        manifest = {
            "format": _FORMAT,
            "version": 1,
            "scenario_hash": base.hash(),
            "variants": [{"name": v, "hash": h} for v, h in zip(names, hashes, strict=True)],
            "overrides": _jsonable(dict(variants)),
            "seed": seed,
            "runs": runs,
            "uavs": n,
            "series_stride": stride,
            "uavform_version": _core.__version__,
        }
        ckpt = _Checkpoint(checkpoint, manifest)
    try:
        if ckpt is not None:
            loaded = ckpt.load(n, len(names), 0 if series_time is None else series_time.size)
        index, data, _, _ = _assemble(loaded, len(names), runs, n, None)
        done_mask = np.zeros((len(names), runs), dtype=bool)
        done_mask[:, index] = data["status"] >= 0
        resumed = int(done_mask.sum())
        missing = [np.flatnonzero(~done_mask[v]).astype(np.int64) for v in range(len(names))]

        if executor is not None:
            slots = _executor_slots(executor)
            per = max(1, math.ceil(runs / max(1, math.ceil(4 * slots / len(names)))))
            if ckpt is not None:
                per = min(per, max(1, math.ceil(runs / _CHECKPOINT_CHUNKS)))
        else:
            per = runs if ckpt is None else max(1, math.ceil(runs / _CHECKPOINT_CHUNKS))
        chunks = _plan(missing, per, split_variants=executor is not None)

        bar = _Progress(progress, len(names) * runs, resumed)
        study = _Study(names, dicts, specs, seed, stride, ckpt, bar, resumed)
        study.payloads.extend(loaded)
        try:
            with _Interrupt() as stop:
                if executor is None:
                    interrupted = study.run_local(chunks, workers or _default_workers(), stop)
                else:
                    interrupted = study.run_executor(executor, chunks, workers or 1, stop)
        finally:
            bar.close()
    finally:
        if ckpt is not None:
            ckpt.close()

    index, data, fe, sl = _assemble(study.payloads, len(names), runs, n, series_time)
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


# --------------------------------------------------------------------------- CLI
SYNC_VARIANTS: dict[str, dict[str, Any]] = {
    "off": {"sync.mode": "off"},
    "estimator": {"sync.mode": "estimator"},
    "acceleration": {"sync.mode": "acceleration"},
}


def _load_scenario(spec: str) -> Scenario:
    return Scenario.paper() if spec == "paper" else Scenario.from_toml(spec)


def format_summary(mc: MonteCarloResult) -> str:
    """The per-variant table printed by ``uavform montecarlo``."""
    s = mc.summary
    lines = [
        f"{'variant':>14} {'runs':>6} {'diverged':>9} {'settled':>8} "
        f"{'settling time [s]':>24} {'steady-state error [m]':>30}"
    ]

    def ci(v: str, m: str, fmt: str) -> str:
        row = s.loc[(v, m)]
        if not row["n"]:
            return "-"
        if not math.isfinite(row["ci_low"]):
            return f"{row['mean']:{fmt}}"
        half = 0.5 * (row["ci_high"] - row["ci_low"])
        return f"{row['mean']:{fmt}} ± {half:{fmt}}"

    for v in mc.variant_names:
        nrun = int(s.loc[(v, "diverged")]["n"])
        div = s.loc[(v, "diverged")]["mean"] * nrun
        sett = s.loc[(v, "settled")]["mean"] * nrun
        lines.append(
            f"{v:>14} {nrun:6d} {div:9.0f} {sett:8.0f} {ci(v, 'settling_time', '.2f'):>24} "
            f"{ci(v, 'steady_state_error', '.4f'):>30}"
        )
    lines.append("(mean ± half-width of the 95 % confidence interval of the mean)")
    return "\n".join(lines)


def cmd_montecarlo(args: argparse.Namespace) -> int:
    sc = _load_scenario(args.scenario)
    if args.noise is not None:
        sc.noise.position_std = args.noise
    if args.plant is not None:
        sc.plant = args.plant
    if args.sync is not None:
        sc.sync.mode = args.sync
    variants = SYNC_VARIANTS if args.variants == "sync" else None
    client: Any = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    try:
        mc = monte_carlo(
            sc,
            args.runs,
            seed=args.seed,
            variants=variants,
            workers=args.workers,
            executor=client,
            checkpoint=args.checkpoint,
            keep_series=args.keep_series,
            progress=not args.no_progress,
        )
    finally:
        if client is not None:
            client.close()
    print(
        f"Monte Carlo: {sc.n} UAVs, plant {sc.plant}, position noise sigma "
        f"{sc.noise.position_std:g} m, seed {mc.seed}, {mc.requested_runs} runs per variant"
        + (f" ({mc.resumed} from the checkpoint)" if mc.resumed else "")
    )
    print(format_summary(mc))
    if args.out:
        mc.to_netcdf(args.out)
        print(f"results written to {args.out}")
    if not mc.complete:
        print(f"study incomplete: {mc.finished} of {len(mc.variant_names) * mc.requested_runs} "
              "runs finished", file=sys.stderr)  # fmt: skip
        return 1
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    from .plots_montecarlo import save_monte_carlo_figures

    mc = MonteCarloResult.from_netcdf(args.file)
    for p in save_monte_carlo_figures(mc, args.out):
        print(f"wrote {p}")
    return 0


def add_montecarlo_commands(subparsers: Any) -> None:
    """Register ``uavform montecarlo`` and ``uavform plot`` on an argparse subparsers set."""
    p = subparsers.add_parser(
        "montecarlo", help="Monte Carlo noise study of a scenario; prints the summary table"
    )
    p.add_argument("scenario", nargs="?", default="paper", help="paper or a scenario TOML file")
    p.add_argument("--runs", type=int, required=True, help="noise realizations per variant")
    p.add_argument("--seed", type=int, default=0, help="study seed")
    p.add_argument("--workers", type=int, help="threads (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler address")
    p.add_argument("--checkpoint", metavar="PATH", help="checkpoint directory (resumable)")
    p.add_argument("--out", metavar="FILE.nc", help="write the study as netCDF")
    p.add_argument(
        "--variants", choices=["baseline", "sync"], default="baseline",
        help="baseline: the scenario as given; sync: sync off / estimator / acceleration",
    )  # fmt: skip
    p.add_argument("--sync", choices=["off", "estimator", "acceleration"])
    p.add_argument("--noise", type=float, metavar="SIGMA", help="position noise sigma [m]")
    p.add_argument("--plant", choices=["linear", "nonlinear", "point_mass"])
    p.add_argument("--keep-series", action="store_true", help="keep decimated error series")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_montecarlo)

    p = subparsers.add_parser("plot", help="figures of a Monte Carlo netCDF file")
    p.add_argument("file", metavar="FILE.nc", help="written by uavform montecarlo --out")
    p.add_argument("--out", metavar="DIR", required=True, help="directory for the figures")
    p.set_defaults(func=cmd_plot)


__all__ = [
    "Comparison",
    "MonteCarloResult",
    "add_montecarlo_commands",
    "apply_overrides",
    "monte_carlo",
    "t_quantile",
]
