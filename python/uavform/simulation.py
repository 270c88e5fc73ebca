"""Running a scenario: ``uavform.simulate(scenario, seed)`` → :class:`SimulationResult`.

Python builds the C++ parameter objects (trim, linearization, servo gains) once per
scenario; the whole run happens in C++ with the GIL released.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from . import _core
from .scenario import Scenario
from .spec import InnerLoop, build_spec, inner_loop

FloatArray = NDArray[np.float64]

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
        from . import __version__
        from ._extras import require

        xr = require("xarray", "io", "to_xarray needs xarray")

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
