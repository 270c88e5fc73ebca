"""Running a scenario: ``uavform.simulate(scenario, seed)`` → :class:`SimulationResult`, or
step by step with :class:`Simulation` (``step(k)``, ``time``, ``state``, ``result()``).

Python builds the C++ parameter objects (trim, linearization, servo gains) once per
scenario; the steps happen in C++ with the GIL released. ``simulate`` is a
:class:`Simulation` run to its end, so both give bit-identical arrays.
"""

from __future__ import annotations

import importlib
import math
import os
import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import NDArray

from . import _core
from ._files import (
    SIMULATION,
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
from .errors import GuidanceError
from .findings import Finding, issue, run_findings
from .laws import FlownLaw, GuidanceLaw, Observation
from .scenario import Scenario
from .spec import InnerLoop, build_spec, inner_loop

if TYPE_CHECKING:
    from .streaming import StreamedRun

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

_SERIES_2D = ("airspeed", "flight_path_angle", "course", "pitch", "heading", "bank", "slot_error")
#: What each recorded series is (the ``description`` attribute in :meth:`to_xarray`).
_DESCRIPTIONS = {
    "position": "ground position",
    "airspeed": "airspeed V, relative to the air",
    "flight_path_angle": "flight-path angle of the ground velocity",
    "course": "course of the ground velocity, from north towards east",
    "pitch": "pitch angle theta",
    "heading": "heading psi (yaw angle of the body axes)",
    "bank": "bank angle phi",
    "slot_error": "distance of each UAV from its slot",
    "formation_error": "formation error (docs/metrics.md)",
    "cross_coupled_error": "cross-coupled error of each UAV",
    "wind": "total wind at each UAV (steady, gusts, turbulence), G frame",
    "ground_speed": "norm of the ground velocity",
    "min_separation": "smallest distance between two UAVs in the formation (docs/missions.md)",
    "closest_pair": "the two UAVs at min_separation (-1: fewer than two)",
    "leader_position": "the virtual leader's reference point, G frame",
}


@dataclass(frozen=True)
class SimulationResult:
    """One run. Arrays are recorded every ``record_every`` steps; after a divergence they
    end at the last good record (``status == "diverged"``), never with NaN rows."""

    time: FloatArray
    position: FloatArray  # (N, n, 3), G frame
    airspeed: FloatArray  # (N, n)
    flight_path_angle: FloatArray
    course: FloatArray
    pitch: FloatArray
    heading: FloatArray
    bank: FloatArray
    slot_error: FloatArray  # (N, n)
    formation_error: FloatArray  # (N,)
    cross_coupled_error: FloatArray  # (N, n, 3)
    wind: FloatArray  # (N, n, 3), G frame; zeros in still air
    ground_speed: FloatArray  # (N, n); the airspeed in still air
    status: str
    diverged_at: float | None
    diverged_uav: int | None
    reason: str
    settling_time: float | None
    steady_state_error: float | None  # None: diverged, or no sample in its window (docs/metrics.md)
    seed: int
    scenario: Scenario = field(repr=False)
    # The radio and the events (docs/network.md): whether each UAV is in the formation,
    # the mean age [s] of the neighbour data it used, and the per-link counts.
    active: BoolArray = field(repr=False)  # (N, n)
    message_age: FloatArray = field(repr=False)  # (N, n) [s]
    link_stats: Any = field(repr=False)  # pandas DataFrame, or a dict of arrays
    # Safety and the mission (docs/missions.md): the smallest distance between two UAVs in
    # the formation [m] (inf below two) and that pair (i < j; -1 below two); the virtual
    # leader's reference point in G, None without a leader.
    min_separation: FloatArray = field(repr=False)  # (N,)
    closest_pair: NDArray[np.int64] = field(repr=False)  # (N, 2)
    leader_position: FloatArray | None = field(repr=False)  # (N, 3)
    #: The warning-level findings of the scenario (uavform.check), issued when it was built.
    warnings: tuple[Finding, ...] = field(default=(), repr=False)

    @property
    def n(self) -> int:
        return int(self.position.shape[1])

    def consensus_errors(self) -> dict[str, FloatArray]:
        """Fig. 6 quantities: V_i − mean V, γ_i − mean γ, χ_i − circular mean χ (wrapped)."""
        chi = self.course
        mean_chi = np.arctan2(np.sin(chi).mean(axis=1), np.cos(chi).mean(axis=1))
        return {
            "airspeed": self.airspeed - self.airspeed.mean(axis=1, keepdims=True),
            "flight_path_angle": self.flight_path_angle
            - self.flight_path_angle.mean(axis=1, keepdims=True),
            "course": np.angle(np.exp(1j * (chi - mean_chi[:, None]))),
        }

    def safety(self, radius: float) -> SafetyReport:
        """How close the UAVs came, against ``radius`` [m] (docs/missions.md): the time the
        minimum separation spent below it (each record counts for the interval up to the
        next), how often it went below it (a run that starts below counts once), and the
        closest approach of the run: the pair, when and how close."""
        r = _positive_radius(radius)
        sep = self.min_separation
        below = sep < r
        steps = np.diff(self.time)
        width = np.append(steps, steps[-1] if steps.size else 0.0)
        entries = (
            int(below[0]) + int(np.count_nonzero(below[1:] & ~below[:-1])) if below.size else 0
        )
        if sep.size == 0 or not np.isfinite(sep).any():
            return SafetyReport(r, 0.0, 0, None, None, math.inf)
        k = int(np.argmin(sep))
        pair = (int(self.closest_pair[k, 0]), int(self.closest_pair[k, 1]))
        return SafetyReport(
            radius=r,
            time_below=float(np.sum(width[below])),
            entries=entries,
            closest_pair=pair,
            closest_time=float(self.time[k]),
            closest_distance=float(sep[k]),
        )

    def plot(self, kind: str = "formation_error", ax: Any = None) -> Any:
        """Draw ``kind`` of this run (see :func:`uavform.plots.plot_simulation`); needs the
        ``[plot]`` extra. Returns what the plotting function returns."""
        plots = importlib.import_module("uavform.plots")
        return plots.plot_simulation(self, kind=kind, ax=ax)

    def to_xarray(self) -> Any:
        """The run as an xarray Dataset: the series, the per-link counts and the run's
        scalars and scenario as attributes (what :meth:`to_netcdf` writes)."""
        ds = self._series_dataset()
        ds.attrs.update(self._file_attrs())
        return ds

    def _series_dataset(self) -> Any:
        """The series and the per-link counts with their units, without the attributes."""
        from ._extras import require

        xr = require("xarray", "io", "to_xarray needs xarray")

        coords = {"time": self.time, "uav": np.arange(self.n), "axis": ["x", "y", "z"]}
        data: dict[str, Any] = {
            "position": (("time", "uav", "axis"), self.position),
            "cross_coupled_error": (("time", "uav", "axis"), self.cross_coupled_error),
            "wind": (("time", "uav", "axis"), np.asarray(self.wind)),
            "ground_speed": (("time", "uav"), self.ground_speed),
            "formation_error": (("time",), self.formation_error),
        }
        for name in _SERIES_2D:
            data[name] = (("time", "uav"), getattr(self, name))
        data["active"] = (("time", "uav"), self.active)
        data["min_separation"] = (("time",), self.min_separation)
        data["closest_pair"] = (("time", "pair"), self.closest_pair)
        if self.leader_position is not None:
            data["leader_position"] = (("time", "axis"), self.leader_position)
        data["message_age"] = (("time", "uav"), self.message_age)
        ds = xr.Dataset(data, coords=coords)
        ds["active"].attrs.update(units="1", description="1: the UAV is in the formation")
        ds["message_age"].attrs["units"] = "s"
        stats = {k: np.asarray(self.link_stats[k]) for k in LINK_STATS_COLUMNS}
        if len(stats["sender"]):  # per link, sender → receiver
            for k, v in stats.items():
                ds[f"link_{k}"] = (("link",), v)
            ds["link_mean_age"].attrs["units"] = ds["link_max_age"].attrs["units"] = "s"
        units = {"position": "m", "airspeed": "m/s", "slot_error": "m", "formation_error": "m",
                 "cross_coupled_error": "m", "flight_path_angle": "rad", "course": "rad",
                 "pitch": "rad", "heading": "rad", "bank": "rad", "time": "s",
                 "wind": "m/s", "ground_speed": "m/s", "min_separation": "m",
                 "closest_pair": "1", "leader_position": "m"}  # fmt: skip
        for k, u in units.items():
            if k in ds:
                ds[k].attrs["units"] = u
        for k, text in _DESCRIPTIONS.items():
            if k in ds:
                ds[k].attrs["description"] = text
        ds["position"].attrs["frame"] = "G: x north, y east, z up"
        ds["wind"].attrs["frame"] = "G: x north, y east, z up"
        return ds

    def _file_attrs(self) -> dict[str, Any]:
        """The file's attributes: its kind, the run's scalars, the scenario, the findings."""
        from . import __version__

        return {
            **format_attrs(SIMULATION),
            "uavform_version": __version__,
            "seed": self.seed,
            "scenario_hash": self.scenario.hash(),
            "scenario_toml": _toml_text(self.scenario),
            "status": self.status,
            "diverged_at": -1.0 if self.diverged_at is None else self.diverged_at,
            "diverged_uav": -1 if self.diverged_uav is None else self.diverged_uav,
            "reason": self.reason,
            "settling_time": -1.0 if self.settling_time is None else self.settling_time,
            "steady_state_error": (
                -1.0 if self.steady_state_error is None else self.steady_state_error
            ),
            "plant": self.scenario.plant,
            "sync_mode": self.scenario.sync.mode,
            "conversion": self.scenario.guidance.conversion,
            WARNINGS_ATTR: findings_json(self.warnings),
        }

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write atomically: a temporary file renamed over ``path``, removed if the write
        fails, so a partial file never replaces a good one nor stays behind. Read it back with
        :meth:`from_netcdf` or :func:`uavform.load_result`."""
        ds = self.to_xarray()
        write_atomically(path, ds.to_netcdf)

    def to_html(self, path: str | os.PathLike[str], **options: Any) -> None:
        """Write an interactive 3-D replay of this run as one HTML file that opens without
        a network (docs/replay.md), atomically; ``options`` are those of
        :func:`uavform.replay.write_html` (``max_frames``, ``trail``, ...). Needs the
        ``[replay]`` extra."""
        importlib.import_module("uavform.replay").write_html(self, path, **options)

    @classmethod
    def from_netcdf(cls, path: str | os.PathLike[str]) -> SimulationResult:
        """The run saved by :meth:`to_netcdf` at ``path``, equal to it (every array bit for
        bit, the scenario ``==``). A file of another kind or a newer format raises a
        ValueError naming it (docs/api.md)."""
        return cls._from_dataset(open_dataset(path), str(path))

    @classmethod
    def _from_dataset(cls, ds: Any, name: str) -> SimulationResult:
        """The inverse of :meth:`to_xarray` for a dataset read from the file ``name``."""
        result_kind(ds, name, expect=SIMULATION)
        require_variables(ds, name, _FILE_DIMS)
        if ds.sizes["axis"] != 3:
            raise ValueError(f"{name}: dimension 'axis' has {ds.sizes['axis']} entries, not 3")
        links = None
        if "link_sender" in ds.variables:
            require_variables(ds, name, {f"link_{k}": ("link",) for k in LINK_STATS_COLUMNS})
            links = {k: ds[f"link_{k}"].values for k in LINK_STATS_COLUMNS}
        require_attrs(ds, name, _SCALAR_ATTRS)
        a = ds.attrs
        if a["status"] not in ("ok", "diverged"):
            raise ValueError(f"{name}: status = {a['status']!r} must be 'ok' or 'diverged'")
        floats = (k for k in _FILE_DIMS if k not in ("time", "active", "closest_pair"))
        arrays = {k: np.asarray(ds[k].values, dtype=np.float64) for k in floats}
        leader = None
        if "leader_position" in ds.variables:
            require_variables(ds, name, {"leader_position": ("time", "axis")})
            leader = np.asarray(ds["leader_position"].values, dtype=np.float64)
        return cls(
            time=np.asarray(ds["time"].values, dtype=np.float64),
            **arrays,
            active=np.asarray(ds["active"].values, dtype=bool),
            closest_pair=np.asarray(ds["closest_pair"].values, dtype=np.int64),
            leader_position=leader,
            status=str(a["status"]),
            diverged_at=_optional(a["diverged_at"], float),
            diverged_uav=_optional(a["diverged_uav"], int),
            reason=str(a["reason"]),
            settling_time=_optional(a["settling_time"], float),
            steady_state_error=_optional(a["steady_state_error"], float),
            seed=int(a["seed"]),
            scenario=stored_scenario(a["scenario_toml"], name),
            link_stats=link_stats_table(links),
            warnings=stored_findings(a, name),
        )


def _toml_text(sc: Scenario) -> str:
    import tomli_w

    return tomli_w.dumps(sc.to_dict())


#: The variables of a run's file and their dimensions.
_FILE_DIMS = {
    "time": ("time",),
    "position": ("time", "uav", "axis"),
    "cross_coupled_error": ("time", "uav", "axis"),
    "wind": ("time", "uav", "axis"),
    "formation_error": ("time",),
    "min_separation": ("time",),
    "closest_pair": ("time", "pair"),
    **{k: ("time", "uav") for k in (*_SERIES_2D, "ground_speed", "active", "message_age")},
}
#: The attributes of a run's file that hold its scalars; a None is stored as -1.
_SCALAR_ATTRS = ("status", "diverged_at", "diverged_uav", "reason", "settling_time",
                 "steady_state_error", "seed", "scenario_toml")  # fmt: skip


def _optional(value: Any, kind: type[float] | type[int]) -> Any:
    """A stored scalar: -1 (times, errors and UAV indices are never negative) is None."""
    return None if value == -1 else kind(value)


@dataclass(frozen=True)
class SafetyReport:
    """:meth:`SimulationResult.safety`: the time [s] the minimum separation spent below
    ``radius`` [m], the number of times it went below, and the closest approach: the pair
    (0-based; None when the run has fewer than two UAVs), its time [s] and distance [m]."""

    radius: float
    time_below: float
    entries: int
    closest_pair: tuple[int, int] | None
    closest_time: float | None
    closest_distance: float

    def summary(self) -> str:
        """One line: ``below 5 m for 3.2 s (2 entries); closest U2–U3 1.84 m at 161.4 s``."""
        if self.closest_pair is None:
            return f"below {self.radius:g} m: no pair of UAVs"
        i, j = self.closest_pair
        return (
            f"below {self.radius:g} m for {self.time_below:.3g} s ({self.entries} "
            f"entr{'y' if self.entries == 1 else 'ies'}); closest U{i + 1}–U{j + 1} "
            f"{self.closest_distance:.3g} m at {self.closest_time:.6g} s"
        )


def _positive_radius(radius: Any) -> float:
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating)):
        raise TypeError(f"radius: expected a number [m], got {type(radius).__name__}")
    r = float(radius)
    if not (math.isfinite(r) and r > 0.0):
        raise ValueError(f"radius = {r!r} must be finite and > 0 [m]")
    return r


@dataclass(frozen=True)
class SimulationState:
    """The fleet at ``time``: true positions and velocities in G (x north, y east, z up) and
    the flight variables of every UAV (copies; entries are UAVs)."""

    time: float
    position: FloatArray  # (n, 3) [m]
    velocity: FloatArray  # (n, 3) [m/s]
    airspeed: FloatArray  # (n,) [m/s]
    flight_path_angle: FloatArray  # (n,) [rad]
    course: FloatArray
    heading: FloatArray
    pitch: FloatArray
    bank: FloatArray


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be a non-negative integer")
    return int(seed)


def _check_limit(max_output_bytes: Any) -> int | None:
    if max_output_bytes is None:
        return None
    if (
        isinstance(max_output_bytes, bool)
        or not isinstance(max_output_bytes, (int, np.integer))
        or not 0 <= max_output_bytes < 2**64
    ):
        raise ValueError(
            f"max_output_bytes = {max_output_bytes!r} must be None or an integer in [0, 2**64)"
        )
    return int(max_output_bytes)


class Simulation:
    """One run of ``scenario`` with noise seed ``seed`` that advances on request.

    ``step(k)`` moves k steps of ``dt`` (the GIL released) and returns whether the run can
    go on; ``state`` is the fleet now, ``result()`` what has been recorded so far.
    The scenario's warning-level findings (:func:`uavform.check`) are issued once, as
    :class:`~uavform.UavformWarning`, when the simulation is built, and kept on its results
    (``warnings``). Before anything is allocated the recorded series are sized: beyond
    ``max_output_bytes`` (None: the available memory) a :class:`~uavform.ConfigError`
    starting ``"record_every: "`` names the bytes needed and a ``record_every`` that fits.
    ``threads`` (1 to 1024) run the per-UAV phases of each step; the results are the same bit
    for bit for any number (docs/architecture.md, "Threads"). Worth it from a few thousand
    UAVs; the Monte Carlo batch parallelizes over runs instead.
    """

    def __init__(
        self,
        scenario: Scenario,
        seed: int = 0,
        max_output_bytes: int | None = None,
        *,
        threads: int = 1,
        guidance: GuidanceLaw | None = None,
    ):
        self._seed = _check_seed(seed)
        limit = _check_limit(max_output_bytes)
        threads = _check_threads(threads)
        spec = build_spec(scenario)
        law = None if guidance is None else FlownLaw(guidance, scenario.n)
        self._scenario = scenario.copy()
        self._final: SimulationResult | None = None
        # Scenario errors (the output budget at record_every, an uncountable duration)
        # arrive as ConfigError with their key path.
        self._sim = _take_workspace(spec, self._seed, limit, threads)
        self._sim.set_guidance(law)
        # The scenario's warning-level findings, each issued once, pointing at the caller.
        self._warnings = issue(run_findings(scenario, spec))

    def step(self, k: int = 1) -> bool:
        """Advance ``k`` steps (fewer at the end or a divergence); False once finished. A
        guidance law that fails stops the steps with a :class:`~uavform.GuidanceError`
        whose ``result`` holds the records up to that step (the run stays there)."""
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < 2**63:
            raise ValueError(f"k = {k!r} must be a non-negative integer")
        try:
            return bool(self._sim.step(int(k)))
        except GuidanceError as exc:
            exc.result = self.result()
            raise

    def run(self) -> SimulationResult:
        """Step to the end and return the result."""
        self.step(self.total_steps)
        return self.result()

    def observation(self) -> Observation:
        """What a guidance law sees now, at t_k (docs/own_law.md): copies."""
        return Observation(**self._sim.observation())

    @property
    def time(self) -> float:
        return float(self._sim.time)

    @property
    def steps_done(self) -> int:
        return int(self._sim.steps_done)

    @property
    def total_steps(self) -> int:
        return int(self._sim.total_steps)

    @property
    def finished(self) -> bool:
        return bool(self._sim.finished)

    @property
    def state(self) -> SimulationState:
        st = self._sim.state()
        return SimulationState(time=self.time, **{k: np.asarray(v) for k, v in st.items()})

    def result(self) -> SimulationResult:
        """What has been recorded so far, with the metrics of those samples. Once the run
        has finished, the same result (its arrays not copied) every time."""
        if not self._sim.finished:
            return _result(self._sim.result(), self._scenario.copy(), self._seed, self._warnings)
        if self._final is None:
            self._final = _result(
                self._sim.take_result(), self._scenario, self._seed, self._warnings
            )
        return self._final


@overload
def simulate(
    scenario: Scenario,
    seed: int = 0,
    max_output_bytes: int | None = None,
    *,
    threads: int = 1,
    out: None = None,
    chunk_records: int | None = None,
    guidance: GuidanceLaw | None = None,
) -> SimulationResult: ...
@overload
def simulate(
    scenario: Scenario,
    seed: int = 0,
    max_output_bytes: int | None = None,
    *,
    threads: int = 1,
    out: str | os.PathLike[str],
    chunk_records: int | None = None,
    guidance: GuidanceLaw | None = None,
) -> StreamedRun: ...
def simulate(
    scenario: Scenario,
    seed: int = 0,
    max_output_bytes: int | None = None,
    *,
    threads: int = 1,
    out: str | os.PathLike[str] | None = None,
    chunk_records: int | None = None,
    guidance: GuidanceLaw | None = None,
) -> SimulationResult | StreamedRun:
    """Run ``scenario`` once with noise seed ``seed`` (same seed ⇒ bit-identical arrays).

    A :class:`Simulation` run to its end; ``max_output_bytes`` and ``threads`` as there. The
    scenario's warning-level findings (:func:`uavform.check`) are issued once as
    :class:`~uavform.UavformWarning` and kept in the result's ``warnings``.

    With ``out`` (a ``.nc`` path; the ``[io]`` extra) the run streams: its recorded series go
    to the file in chunks of ``chunk_records`` records (None: about 64 MiB of them) while
    it runs, memory stays that of one chunk for any duration, and a
    :class:`~uavform.streaming.StreamedRun` is returned (metrics, the fleet's series, the
    last chunk). The file is renamed into place when the run ends, so a run cut short never
    replaces a good file; it equals what :meth:`SimulationResult.to_netcdf` writes.

    With ``guidance`` (a callable ``law(obs)``; :mod:`uavform.laws`, docs/own_law.md) the law
    commands the accelerations in place of the built-in law."""
    if out is None:
        if chunk_records is not None:
            raise ValueError("chunk_records: only a streamed run (out=...) has chunks")
        sim = Simulation(
            scenario, seed, max_output_bytes=max_output_bytes, threads=threads, guidance=guidance
        )
        result = sim.run()
        sim._sim.set_guidance(None)
        _spare.sim = sim._sim  # its output taken: the rest of its workspace for the next run
        return result
    from .streaming import stream_run

    return stream_run(
        scenario,
        _check_seed(seed),
        _check_limit(max_output_bytes),
        _check_threads(threads),
        out,
        chunk_records,
        None if guidance is None else FlownLaw(guidance, scenario.n),
    )


#: Per thread, the C++ run that the last ``simulate`` call finished: its workspace (the UAVs,
#: the messages, the radio's state, the thread team) serves the next run of the same thread
#: count on this thread, so repeated calls do not allocate it again.
_spare = threading.local()


def _take_workspace(spec: Any, seed: int, limit: int | None, threads: int) -> Any:
    sim = getattr(_spare, "sim", None)
    _spare.sim = None
    if sim is None or sim.threads != threads:
        return _core.Simulation(spec, seed, 0, limit, threads)
    # The budget is checked against the memory available now, as for a new run.
    sim.reset(spec, seed, 0, _core.available_memory_bytes() if limit is None else limit)
    return sim


def _check_threads(threads: Any) -> int:
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads: expected an integer, got {type(threads).__name__}")
    if not 1 <= int(threads) <= 1024:
        raise ValueError(f"threads = {threads} must be between 1 and 1024")
    return int(threads)


#: The columns of ``SimulationResult.link_stats`` and their dtypes.
LINK_STATS_COLUMNS = {"sender": np.int64, "receiver": np.int64, "sent": np.int64,
                      "delivered": np.int64, "lost": np.int64, "mean_age": np.float64,
                      "max_age": np.float64}  # fmt: skip


def link_stats_table(raw: Any) -> Any:
    """Per link (CSR order: by receiver, then sender): messages sent, delivered, lost and
    the mean and max age [s] of the data used — a pandas DataFrame when pandas is
    installed (the ``[io]`` extra), otherwise a dict of numpy arrays; empty without a
    network (``raw`` None)."""
    cols = {
        k: np.asarray([] if raw is None else raw[k], dtype=t) for k, t in LINK_STATS_COLUMNS.items()
    }
    try:
        import pandas as pd
    except ImportError:
        return cols
    return pd.DataFrame(cols)


def _network(out: dict[str, Any], shape: tuple[int, int]) -> dict[str, Any]:
    active, age = out.get("active"), out.get("message_age")
    return {
        "active": np.ones(shape, dtype=bool) if active is None else np.asarray(active) != 0,
        "message_age": np.zeros(shape) if age is None else np.asarray(age),
        "link_stats": link_stats_table(out.get("link_stats")),
    }


def _air_series(out: dict[str, Any]) -> tuple[FloatArray, FloatArray]:
    """The wind and the ground speed, or (while the air is still, the C++ recording
    neither) zeros and the airspeed, as read-only views that cost no memory."""
    if out["wind"] is not None and out["ground_speed"] is not None:
        return np.asarray(out["wind"]), np.asarray(out["ground_speed"])
    airspeed = np.asarray(out["airspeed"])
    wind = np.broadcast_to(np.zeros((), dtype=np.float64), (*airspeed.shape, 3))
    ground = airspeed.view()
    ground.flags.writeable = False
    return wind, ground


def _result(
    out: dict[str, Any], scenario: Scenario, seed: int, found: tuple[Finding, ...] = ()
) -> SimulationResult:
    slot = np.asarray(out["slot_error"])
    wind, ground_speed = _air_series(out)
    return SimulationResult(
        time=np.asarray(out["time"]),
        position=np.asarray(out["position"]),
        **{k: np.asarray(out[k]) for k in _SERIES_2D},
        formation_error=np.asarray(out["formation_error"]),
        cross_coupled_error=np.asarray(out["cross_coupled_error"]),
        wind=wind,
        ground_speed=ground_speed,
        status="diverged" if out["diverged"] else "ok",
        diverged_at=out["diverged_at"],
        diverged_uav=out["diverged_uav"],
        reason=out["reason"],
        settling_time=out["settling_time"],
        steady_state_error=_steady_state_error(out),
        seed=seed,
        scenario=scenario,
        **_network(out, (slot.shape[0], slot.shape[1])),
        min_separation=np.asarray(out["min_separation"]),
        closest_pair=np.asarray(out["closest_pair"]).astype(np.int64),
        leader_position=None
        if out["leader_position"] is None
        else np.asarray(out["leader_position"]),
        warnings=found,
    )


def _steady_state_error(out: dict[str, Any]) -> float | None:
    """None for a diverged run and for a run whose window holds no sample (a transition of the
    slots that ends after the run): there is no steady state to measure (docs/metrics.md)."""
    value = float(out["steady_state_error"])
    return None if out["diverged"] or not math.isfinite(value) else value


__all__ = [
    "InnerLoop",
    "Simulation",
    "SafetyReport",
    "SimulationResult",
    "SimulationState",
    "build_spec",
    "inner_loop",
    "simulate",
]
