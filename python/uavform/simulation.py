"""Running a scenario: ``uavform.simulate(scenario, seed)`` → :class:`SimulationResult`.

Python builds the C++ parameter objects (trim, linearization, servo gains) once per
scenario; the whole run happens in C++ with the GIL released.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .errors import ConfigError
from .flight import LinearModel, TrimPoint, linearize, trim
from .scenario import Scenario
from .servo import ServoGains, augmented_pairs, design_servo

FloatArray = NDArray[np.float64]

_PLANT = {"linear": _core.SimPlant.linear, "nonlinear": _core.SimPlant.nonlinear,
          "point_mass": _core.SimPlant.point_mass}  # fmt: skip
_CONVERSION = {"kinematic": _core.Conversion.kinematic, "integrated": _core.Conversion.integrated}
_SYNC = {"off": _core.SyncMode.off, "estimator": _core.SyncMode.estimator,
         "acceleration": _core.SyncMode.acceleration}  # fmt: skip
_FRAME = {"ground": _core.FormationFrame.ground, "velocity": _core.FormationFrame.velocity}


@dataclass(frozen=True)
class InnerLoop:
    """Trim, linearization and servo gains a scenario flies with."""

    trim_point: TrimPoint
    linear_model: LinearModel
    gains: ServoGains


def _servo_key(sc: Scenario) -> tuple[Any, ...]:
    sv = sc.servo

    def freeze(v: Any) -> Any:
        return None if v is None else tuple(np.asarray(v, dtype=complex).ravel().tolist())

    return (
        sc.airframe, float(sc.trim_airspeed), float(sc.trim_altitude), sv.method,
        freeze(sv.poles_lon), freeze(sv.poles_lat), freeze(sv.Q_lon), freeze(sv.R_lon),
        freeze(sv.Q_lat), freeze(sv.R_lat), freeze(sv.K_lon), freeze(sv.K_lat),
    )  # fmt: skip


@lru_cache(maxsize=64)
def _inner_loop_cached(key: tuple[Any, ...]) -> InnerLoop:
    (airframe, v, h, method, pl, pt, ql, rl, qt, rt, kl, kt) = key
    tp = trim(airframe, v, h)
    lin = linearize(airframe, tp)

    def mat(x: Any, shape: tuple[int, int]) -> Any:
        return None if x is None else np.real(np.array(x, dtype=complex)).reshape(shape)

    if kl is not None:
        a_lon, b_lon, a_lat, b_lat = augmented_pairs(lin)
        g = ServoGains(
            K_lon=mat(kl, (2, 8)), K_lat=mat(kt, (2, 8)),
            poles_lon=np.linalg.eigvals(a_lon - b_lon @ mat(kl, (2, 8))),
            poles_lat=np.linalg.eigvals(a_lat - b_lat @ mat(kt, (2, 8))),
            method="given", linear_model=lin,
        )  # fmt: skip
    elif method == "place":
        g = design_servo(
            lin,
            poles_lon=None if pl is None else np.array(pl),
            poles_lat=None if pt is None else np.array(pt),
        )
    else:
        g = design_servo(
            lin, method="lqr", Q_lon=mat(ql, (8, 8)), R_lon=mat(rl, (2, 2)),
            Q_lat=mat(qt, (8, 8)), R_lat=mat(rt, (2, 2)),
        )  # fmt: skip
    return InnerLoop(tp, lin, g)


def inner_loop(scenario: Scenario) -> InnerLoop:
    """The trim, linear model and gains of ``scenario`` (cached per design)."""
    return _inner_loop_cached(_servo_key(scenario))


def build_spec(scenario: Scenario) -> Any:
    """Validate ``scenario`` and build the C++ ``ScenarioSpec`` (shared by every run)."""
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    scenario.validate()
    spec = _core.ScenarioSpec()
    uavs = []
    for u in scenario.uavs:
        ui = _core.UavInit()
        ui.position = np.asarray(u.position, dtype=float)
        ui.airspeed = float(u.airspeed)
        ui.flight_path_angle = float(u.flight_path_angle)
        ui.course = float(u.course)
        uavs.append(ui)
    spec.uavs = uavs
    spec.offsets = np.ascontiguousarray(np.asarray(scenario.formation.offsets, dtype=float).T)
    spec.frame = _FRAME[scenario.formation.frame]
    spec.topology = scenario.topology._core
    g = scenario.guidance
    spec.gamma = float(g.gamma)
    spec.conversion = _CONVERSION[g.conversion]
    spec.speed_min = float(g.speed_min)
    spec.speed_max = float(g.speed_max)
    if g.leader is not None:
        spec.set_leader(g.leader.position, g.leader.velocity, list(map(float, g.leader.weights)))
    bias = (
        np.zeros((3, 0))
        if scenario.noise.bias is None
        else np.ascontiguousarray(np.asarray(scenario.noise.bias, dtype=float).T)
    )
    spec.set_noise(float(scenario.noise.position_std), float(scenario.noise.velocity_std), bias)
    K3, K4 = scenario.sync.gains()
    spec.set_sync(_SYNC[scenario.sync.mode], float(scenario.sync.c), float(scenario.sync.d), K3, K4)
    spec.plant = _PLANT[scenario.plant]
    if scenario.plant != "point_mass":
        loop = inner_loop(scenario)
        spec.servo = _core.ServoConfig(
            scenario.airframe.params, loop.trim_point._to_core(), loop.gains.K_lon,
            loop.gains.K_lat, bool(scenario.servo.saturation), bool(scenario.servo.anti_windup),
        )  # fmt: skip
        spec.linear = loop.gains._core_linear()
    spec.duration = float(scenario.duration)
    spec.dt = float(scenario.dt)
    spec.substeps = int(scenario.substeps)
    spec.record_every = int(scenario.record_every)
    spec.settle_threshold = float(scenario.settle_threshold)
    spec.max_slot_error = float(scenario.max_slot_error)
    try:
        spec.validate()
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    return spec


_SERIES_2D = ("airspeed", "flight_path_angle", "course", "pitch", "heading", "bank", "slot_error")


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
    status: str
    diverged_at: float | None
    diverged_uav: int | None
    reason: str
    settling_time: float | None
    steady_state_error: float
    seed: int
    scenario: Scenario = field(repr=False)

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

    def to_xarray(self) -> Any:
        import xarray as xr

        from . import __version__

        coords = {"time": self.time, "uav": np.arange(self.n), "axis": ["x", "y", "z"]}
        data = {
            "position": (("time", "uav", "axis"), self.position),
            "cross_coupled_error": (("time", "uav", "axis"), self.cross_coupled_error),
            "formation_error": (("time",), self.formation_error),
        }
        for name in _SERIES_2D:
            data[name] = (("time", "uav"), getattr(self, name))
        ds = xr.Dataset(data, coords=coords)
        units = {"position": "m", "airspeed": "m/s", "slot_error": "m", "formation_error": "m",
                 "cross_coupled_error": "m", "flight_path_angle": "rad", "course": "rad",
                 "pitch": "rad", "heading": "rad", "bank": "rad", "time": "s"}  # fmt: skip
        for k, u in units.items():
            ds[k].attrs["units"] = u
        ds["position"].attrs["frame"] = "G: x north, y east, z up"
        ds.attrs.update(
            {
                "uavform_version": __version__,
                "seed": self.seed,
                "scenario_hash": self.scenario.hash(),
                "scenario_toml": _toml_text(self.scenario),
                "status": self.status,
                "diverged_at": -1.0 if self.diverged_at is None else self.diverged_at,
                "diverged_uav": -1 if self.diverged_uav is None else self.diverged_uav,
                "reason": self.reason,
                "settling_time": -1.0 if self.settling_time is None else self.settling_time,
                "steady_state_error": self.steady_state_error,
                "plant": self.scenario.plant,
                "sync_mode": self.scenario.sync.mode,
                "conversion": self.scenario.guidance.conversion,
            }
        )
        return ds

    def to_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write atomically (a partial file never replaces a good one)."""
        p = os.fspath(path)
        tmp = p + ".tmp"
        self.to_xarray().to_netcdf(tmp)
        os.replace(tmp, p)


def _toml_text(sc: Scenario) -> str:
    import tomli_w

    return tomli_w.dumps(sc.to_dict())


def simulate(scenario: Scenario, seed: int = 0) -> SimulationResult:
    """Run ``scenario`` once with noise seed ``seed`` (same seed ⇒ bit-identical arrays)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be a non-negative integer")
    spec = build_spec(scenario)
    out = _core.simulate(spec, int(seed), 0)
    return _result(out, scenario.copy(), int(seed))


def _result(out: dict[str, Any], scenario: Scenario, seed: int) -> SimulationResult:
    return SimulationResult(
        time=np.asarray(out["time"]),
        position=np.asarray(out["position"]),
        **{k: np.asarray(out[k]) for k in _SERIES_2D},
        formation_error=np.asarray(out["formation_error"]),
        cross_coupled_error=np.asarray(out["cross_coupled_error"]),
        status="diverged" if out["diverged"] else "ok",
        diverged_at=out["diverged_at"],
        diverged_uav=out["diverged_uav"],
        reason=out["reason"],
        settling_time=out["settling_time"],
        steady_state_error=float(out["steady_state_error"]),
        seed=seed,
        scenario=scenario,
    )


__all__ = ["InnerLoop", "SimulationResult", "build_spec", "inner_loop", "simulate"]
