"""The outcome of a Monte Carlo study: per-run tables, the summary, xarray and netCDF
(docs/montecarlo.md)."""

from __future__ import annotations

import json
import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from .._extras import require
from .._files import (
    MONTE_CARLO,
    MONTE_CARLO_TITLE,
    WARNINGS_ATTR,
    findings_json,
    format_attrs,
    open_dataset,
    require_attrs,
    require_variables,
    result_kind,
    stored_findings,
    stored_scenario,
    write_atomically,
)
from ..findings import Finding
from ..scenario import Scenario
from .overrides import jsonable
from .schema import METRICS, STATUS_NAMES, UNITS
from .stats import Comparison, mean_ci, welch

FloatArray = NDArray[np.float64]


class MonteCarloResult:
    """The outcome of :func:`monte_carlo`.

    ``runs``: one row per finished (variant, run); ``summary``: mean, std and the 95 %
    interval of the mean per variant and metric; ``dataset``: everything as an xarray
    Dataset (series when kept). Diverged runs have NaN settling time and steady-state
    metrics (their divergence is counted by the ``diverged`` metric of the summary); a run
    that never settles has NaN settling time (``settled`` counts the ones that did).
    ``warnings``: the warning-level findings of the study's variants (:func:`uavform.check`).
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
        warnings: Sequence[Finding] = (),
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
        #: the warning-level findings of the study's variants (uavform.check)
        self.warnings: tuple[Finding, ...] = tuple(warnings)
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
            pd = require("pandas", "io", "Monte Carlo tables need pandas")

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
            pd = require("pandas", "io", "Monte Carlo tables need pandas")

            rows = []
            for v in self.variant_names:
                for m in self._metric_columns():
                    mean, std, lo, hi, n = mean_ci(self._values(v, m))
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

    def plot(self, ax: Any = None, kind: str = "summary", **kwargs: Any) -> Any:
        """Figure of the study (the ``[plot]`` extra): ``kind="summary"`` the metric
        distributions with their 95 % intervals, ``"series"`` the formation error's
        median and quantile band over time (needs ``keep_series``); ``kwargs`` go to
        :func:`uavform.plots.monte_carlo_summary` / ``monte_carlo_series``. Returns the
        figure."""
        from ..plots import plot_monte_carlo

        return plot_monte_carlo(self, kind=kind, ax=ax, **kwargs)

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

        xr = require("xarray", "io", "Monte Carlo datasets need xarray")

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
                "title": MONTE_CARLO_TITLE,
                **format_attrs(MONTE_CARLO),
                "uavform_version": self.version,
                "seed": self.seed,
                "runs_requested": self.requested_runs,
                "complete": int(self.complete),
                "interrupted": int(self.interrupted),
                "resumed_runs": self.resumed,
                "scenario_hash": self.scenario.hash(),
                "scenario_toml": tomli_w.dumps(self.scenario.to_dict()),
                "variants_json": json.dumps(jsonable(self.variants)),
                "variant_hashes": json.dumps(self.variant_hashes),
                WARNINGS_ATTR: findings_json(self.warnings),
            }
        )
        return ds

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write :attr:`dataset` atomically (a temporary file renamed over ``path``); read it
        back with :meth:`from_netcdf` or :func:`uavform.load_result`."""
        write_atomically(path, self.dataset.to_netcdf)

    @classmethod
    def from_netcdf(cls, path: str | os.PathLike[str]) -> MonteCarloResult:
        """The study saved by :meth:`to_netcdf` at ``path``, equal to it (every array bit for
        bit, the scenario ``==``). A file of another kind or a newer format raises a
        ValueError naming it (docs/api.md)."""
        return cls._from_dataset(open_dataset(path), str(path))

    @classmethod
    def _from_dataset(cls, ds: Any, name: str) -> MonteCarloResult:
        """The inverse of :attr:`dataset` for a dataset read from the file ``name``."""
        result_kind(ds, name, expect=MONTE_CARLO)
        metrics = [m for m in METRICS if m != "diverged_uav"]
        vr = ("variant", "run")
        dims: dict[str, tuple[str, ...]] = {m: vr for m in ("status", "diverged_uav", *metrics)}
        dims.update(variant=("variant",), run=("run",), rms_slot_error=(*vr, "uav"))
        require_variables(ds, name, dims)
        require_attrs(ds, name, ("scenario_toml", "variants_json", "variant_hashes", "seed",
                                 "runs_requested"))  # fmt: skip
        scenario = stored_scenario(ds.attrs["scenario_toml"], name)
        variants = json.loads(ds.attrs["variants_json"])
        names = [str(v) for v in ds["variant"].values]
        data: dict[str, np.ndarray] = {
            "status": ds["status"].values.astype(np.int8),
            "diverged_uav": ds["diverged_uav"].values.astype(np.int32),
            "rms_slot_error": ds["rms_slot_error"].values.astype(np.float64),
        }
        for m in metrics:
            data[m] = ds[m].values.astype(np.float64)
        series = "time" in ds.coords
        if series:
            require_variables(ds, name, {"formation_error": (*vr, "time"),
                                         "slot_error": (*vr, "time", "uav")})  # fmt: skip
        return cls(
            scenario=scenario,
            variants={n: variants.get(n, {}) for n in names},
            variant_hashes=json.loads(ds.attrs["variant_hashes"]),
            seed=int(ds.attrs["seed"]),
            requested_runs=int(ds.attrs["runs_requested"]),
            run=ds["run"].values.astype(np.int64),
            data=data,
            series_time=ds["time"].values.astype(np.float64) if series else None,
            formation_error_series=(
                ds["formation_error"].values.astype(np.float64) if series else None
            ),
            slot_error_series=ds["slot_error"].values.astype(np.float64) if series else None,
            resumed=int(ds.attrs.get("resumed_runs", 0)),
            interrupted=bool(ds.attrs.get("interrupted", 0)),
            version=str(ds.attrs.get("uavform_version", "")),
            warnings=stored_findings(ds.attrs, name),
        )


def assemble(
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
