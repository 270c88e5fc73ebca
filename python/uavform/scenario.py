"""Scenarios: a validated, mutable dataclass tree that maps one-to-one onto TOML.

``Scenario.paper()`` is SPEC §9's scenario (shipped as ``uavform/data/paper.toml``).
Angles are radians; a TOML file may say ``course_deg`` / ``flight_path_angle_deg``
instead (never both). Unknown keys and wrong types are errors naming the key path.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._toml import as_float, as_table, check_keys, read_toml, write_toml
from .airframe import Airframe
from .errors import ConfigError
from .topology import Topology

FloatArray = NDArray[np.float64]

PLANTS = ("linear", "nonlinear", "point_mass")
CONVERSIONS = ("kinematic", "integrated")
SYNC_MODES = ("off", "estimator", "acceleration")
FRAMES = ("ground", "velocity")
SERVO_METHODS = ("place", "lqr")

#: Sync gains used when the scenario does not set K3, K4 (SPEC §7).
SYNC_DEFAULT_GAINS = {"estimator": (0.2, 0.01), "acceleration": (0.01, 0.001)}


# --------------------------------------------------------------------------- helpers
def _int(value: Any, where: str, minimum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ConfigError(f"{where}: expected an integer, got {type(value).__name__} {value!r}")
    if minimum is not None and value < minimum:
        raise ConfigError(f"{where} = {value} must be >= {minimum}")
    return int(value)


def _choice(value: Any, where: str, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        raise ConfigError(f"{where}: expected one of {', '.join(options)}, got {value!r}")
    return value


def _bool(value: Any, where: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ConfigError(f"{where}: expected true or false, got {value!r}")
    return bool(value)


def _vector(value: Any, where: str, size: int = 3) -> FloatArray:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ConfigError(f"{where}: expected {size} numbers, got {value!r}")
    if len(value) != size:
        raise ConfigError(f"{where}: expected {size} numbers, got {len(value)}")
    return np.array([as_float(v, f"{where}[{k}]") for k, v in enumerate(value)])


def _rows(value: Any, where: str, rows: int | None, cols: int = 3) -> FloatArray:
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ConfigError(f"{where}: expected a list of rows of {cols} numbers")
    if rows is not None and len(value) != rows:
        raise ConfigError(f"{where}: expected {rows} rows (one per UAV), got {len(value)}")
    out = np.array([_vector(r, f"{where}[{k}]", cols) for k, r in enumerate(value)])
    return out.reshape(len(value), cols)


def _angle(table: Mapping[str, Any], key: str, where: str) -> float:
    has_rad, has_deg = key in table, f"{key}_deg" in table
    if has_rad and has_deg:
        raise ConfigError(f"{where}: give {key} or {key}_deg, not both")
    if has_deg:
        return math.radians(as_float(table[f"{key}_deg"], f"{where}.{key}_deg"))
    if not has_rad:
        raise ConfigError(f"{where}.{key}: missing key")
    return as_float(table[key], f"{where}.{key}")


def _poles_from(value: Any, where: str) -> list[complex]:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
        raise ConfigError(f"{where}: expected a list of poles ([re, im] pairs or numbers)")
    out = []
    for k, p in enumerate(value):
        if isinstance(p, (int, float)) and not isinstance(p, bool):
            out.append(complex(as_float(p, f"{where}[{k}]"), 0.0))
        elif isinstance(p, complex):
            out.append(p)
        else:
            re, im = _vector(p, f"{where}[{k}]", 2)
            out.append(complex(re, im))
    return out


# --------------------------------------------------------------------------- parts
@dataclass
class UavInitial:
    """Initial state of one UAV (Table 1): position in G (north, east, up) [m], airspeed
    [m/s], flight-path angle and course [rad]; trim angle of attack, no rates/bank/sideslip."""

    position: FloatArray
    airspeed: float
    flight_path_angle: float = 0.0
    course: float = 0.0

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=np.float64)


@dataclass
class Formation:
    """Slot offsets ``s_i`` (one row per UAV). ``frame="ground"``: offsets in G (north, east,
    up). ``frame="velocity"``: offsets in formation axes (x forward along the course, y left,
    z up) that turn with the formation's course."""

    offsets: FloatArray
    frame: str = "ground"

    def __post_init__(self) -> None:
        self.offsets = np.asarray(self.offsets, dtype=np.float64)

    @staticmethod
    def axes_to_ground(offsets_fla: Any, heading: float) -> FloatArray:
        """Offsets given in (forward, left, up) axes whose forward axis points at
        ``heading`` [rad from north], expressed in G (north, east, up)."""
        o = np.asarray(offsets_fla, dtype=np.float64)
        c, s = math.cos(heading), math.sin(heading)
        return np.stack([o[:, 0] * c + o[:, 1] * s, o[:, 0] * s - o[:, 1] * c, o[:, 2]], axis=1)


@dataclass
class Leader:
    """Optional virtual leader: reference point ``position + velocity t`` pinned into the
    UAVs with ``weights[i] > 0``."""

    position: FloatArray
    velocity: FloatArray
    weights: FloatArray

    def __post_init__(self) -> None:
        self.position = np.asarray(self.position, dtype=np.float64)
        self.velocity = np.asarray(self.velocity, dtype=np.float64)
        self.weights = np.asarray(self.weights, dtype=np.float64)


@dataclass
class Guidance:
    gamma: float = 6.0
    conversion: str = "kinematic"
    speed_min: float = 32.0
    speed_max: float = 46.0
    leader: Leader | None = None


@dataclass
class Noise:
    """Measurement noise: white Gaussian on position (σ per axis) and optionally velocity;
    optional constant position bias per UAV (rows)."""

    position_std: float = 0.0
    velocity_std: float = 0.0
    bias: FloatArray | None = None


@dataclass
class Sync:
    """Synchronization (SPEC §7). ``K3``/``K4`` ``None``: the mode's default."""

    mode: str = "off"
    c: float = 0.2
    d: float = 0.3
    K3: float | None = None
    K4: float | None = None

    def gains(self) -> tuple[float, float]:
        if self.mode == "off":
            return (0.0, 0.0)
        d3, d4 = SYNC_DEFAULT_GAINS[self.mode]
        return (
            d3 if self.K3 is None else float(self.K3),
            d4 if self.K4 is None else float(self.K4),
        )


@dataclass
class ServoSpec:
    """Inner-loop design: pole placement (``poles_*`` None: SPEC §3 defaults) or LQR
    (``Q_*``/``R_*`` None: identity); or explicit gains ``K_lon``/``K_lat`` (2×8)."""

    method: str = "place"
    poles_lon: list[complex] | None = None
    poles_lat: list[complex] | None = None
    Q_lon: FloatArray | None = None
    R_lon: FloatArray | None = None
    Q_lat: FloatArray | None = None
    R_lat: FloatArray | None = None
    K_lon: FloatArray | None = None
    K_lat: FloatArray | None = None
    saturation: bool = True
    anti_windup: bool = True


def _default_airframe() -> Airframe:
    return Airframe.paper_uav()


@dataclass
class Scenario:
    """One formation-flight scenario. Mutable; :meth:`validate` checks it whole."""

    uavs: list[UavInitial]
    formation: Formation
    topology: Topology
    guidance: Guidance = field(default_factory=Guidance)
    noise: Noise = field(default_factory=Noise)
    sync: Sync = field(default_factory=Sync)
    plant: str = "linear"
    airframe: Airframe = field(default_factory=_default_airframe)
    servo: ServoSpec = field(default_factory=ServoSpec)
    trim_airspeed: float = 38.0
    trim_altitude: float = 500.0
    duration: float = 200.0
    dt: float = 0.02
    record_every: int = 1
    substeps: int = 1
    settle_threshold: float = 1.0
    max_slot_error: float = 1000.0

    # ---------------------------------------------------------------- construction
    @classmethod
    def paper(cls) -> Scenario:
        """SPEC §9: five paper UAVs, Table 1, the assumed topology, γ = 6, σ = 1 m, sync off."""
        ref = resources.files("uavform") / "data" / "paper.toml"
        with resources.as_file(ref) as p:
            return cls.from_toml(p)

    @property
    def n(self) -> int:
        return len(self.uavs)

    def copy(self) -> Scenario:
        """An independent deep copy."""
        return copy.deepcopy(self)

    # ---------------------------------------------------------------- validation
    def validate(self) -> Scenario:
        """Check every field; raises ValueError (ConfigError) naming the key path."""
        self.from_dict(self.to_dict())
        return self

    # ---------------------------------------------------------------- TOML mapping
    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "plant": self.plant,
            "trim_airspeed": float(self.trim_airspeed),
            "trim_altitude": float(self.trim_altitude),
            "duration": float(self.duration),
            "dt": float(self.dt),
            "record_every": self.record_every,
            "substeps": self.substeps,
            "settle_threshold": float(self.settle_threshold),
            "max_slot_error": float(self.max_slot_error),
        }
        if not isinstance(self.airframe, Airframe):
            raise ConfigError("airframe: expected uavform.Airframe")
        d["airframe"] = (
            "paper_uav" if self.airframe == Airframe.paper_uav() else self.airframe.to_dict()
        )
        d["uavs"] = [
            {
                "position": [float(x) for x in np.asarray(u.position).ravel()],
                "airspeed": float(u.airspeed),
                "flight_path_angle": float(u.flight_path_angle),
                "course": float(u.course),
            }
            for u in self.uavs
        ]
        d["formation"] = {
            "frame": self.formation.frame,
            "offsets": np.asarray(self.formation.offsets, dtype=float).tolist(),
        }
        if not isinstance(self.topology, Topology):
            raise ConfigError("topology: expected uavform.Topology")
        d["topology"] = {
            "n": self.topology.n,
            "edges": [[j, i, w] for j, i, w in self.topology.edges],
        }
        g = self.guidance
        gd: dict[str, Any] = {
            "gamma": float(g.gamma),
            "conversion": g.conversion,
            "speed_min": float(g.speed_min),
            "speed_max": float(g.speed_max),
        }
        if g.leader is not None:
            gd["leader"] = {
                "position": np.asarray(g.leader.position, dtype=float).tolist(),
                "velocity": np.asarray(g.leader.velocity, dtype=float).tolist(),
                "weights": np.asarray(g.leader.weights, dtype=float).tolist(),
            }
        d["guidance"] = gd
        nd: dict[str, Any] = {
            "position_std": float(self.noise.position_std),
            "velocity_std": float(self.noise.velocity_std),
        }
        if self.noise.bias is not None:
            nd["bias"] = np.asarray(self.noise.bias, dtype=float).tolist()
        d["noise"] = nd
        sd: dict[str, Any] = {
            "mode": self.sync.mode,
            "c": float(self.sync.c),
            "d": float(self.sync.d),
        }
        if self.sync.K3 is not None:
            sd["K3"] = float(self.sync.K3)
        if self.sync.K4 is not None:
            sd["K4"] = float(self.sync.K4)
        d["sync"] = sd
        sv = self.servo
        svd: dict[str, Any] = {
            "method": sv.method,
            "saturation": bool(sv.saturation),
            "anti_windup": bool(sv.anti_windup),
        }
        for key in ("poles_lon", "poles_lat"):
            val = getattr(sv, key)
            if val is not None:
                svd[key] = [[float(complex(p).real), float(complex(p).imag)] for p in val]
        for key in ("Q_lon", "R_lon", "Q_lat", "R_lat", "K_lon", "K_lat"):
            val = getattr(sv, key)
            if val is not None:
                svd[key] = np.asarray(val, dtype=float).tolist()
        d["servo"] = svd
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "scenario") -> Scenario:
        t = as_table(data, where)
        top_keys = {
            "plant", "trim_airspeed", "trim_altitude", "duration", "dt", "record_every",
            "substeps", "settle_threshold", "max_slot_error", "airframe", "uavs", "formation",
            "topology", "guidance", "noise", "sync", "servo",
        }  # fmt: skip
        check_keys(t, top_keys, {"uavs", "formation", "topology"}, where)

        raw_uavs = t["uavs"]
        if not isinstance(raw_uavs, list) or not raw_uavs:
            raise ConfigError(f"{where}.uavs: expected a non-empty list of tables")
        uavs = []
        for k, u in enumerate(raw_uavs):
            w = f"{where}.uavs[{k}]"
            ut = as_table(u, w)
            check_keys(
                ut,
                {"position", "airspeed", "flight_path_angle", "flight_path_angle_deg", "course",
                 "course_deg"},
                {"position", "airspeed"},
                w,
            )  # fmt: skip
            airspeed = as_float(ut["airspeed"], f"{w}.airspeed")
            if airspeed <= 0:
                raise ConfigError(f"{w}.airspeed = {airspeed} must be > 0")
            gam = _angle(ut, "flight_path_angle", w) if (
                "flight_path_angle" in ut or "flight_path_angle_deg" in ut) else 0.0  # fmt: skip
            chi = _angle(ut, "course", w) if ("course" in ut or "course_deg" in ut) else 0.0
            if abs(gam) >= math.pi / 2:
                raise ConfigError(f"{w}.flight_path_angle = {gam} rad must be within ±90°")
            uavs.append(UavInitial(_vector(ut["position"], f"{w}.position"), airspeed, gam, chi))
        n = len(uavs)

        ft = as_table(t["formation"], f"{where}.formation")
        check_keys(ft, {"frame", "offsets", "axes_heading", "axes_heading_deg"}, {"offsets"},
                   f"{where}.formation")  # fmt: skip
        frame = _choice(ft.get("frame", "ground"), f"{where}.formation.frame", FRAMES)
        offsets = _rows(ft["offsets"], f"{where}.formation.offsets", n)
        if "axes_heading" in ft or "axes_heading_deg" in ft:
            if frame != "ground":
                raise ConfigError(f"{where}.formation.axes_heading: only with frame = 'ground'")
            offsets = Formation.axes_to_ground(
                offsets, _angle(ft, "axes_heading", f"{where}.formation")
            )
        formation = Formation(offsets, frame)

        tt = as_table(t["topology"], f"{where}.topology")
        check_keys(tt, {"n", "edges", "weight"}, {"n", "edges"}, f"{where}.topology")
        tn = _int(tt["n"], f"{where}.topology.n", 1)
        if tn != n:
            raise ConfigError(f"{where}.topology.n = {tn} but uavs has {n} entries")
        edges_raw = tt["edges"]
        if not isinstance(edges_raw, list):
            raise ConfigError(f"{where}.topology.edges: expected a list of [j, i] or [j, i, w]")
        default_w = as_float(tt.get("weight", 1.0), f"{where}.topology.weight")
        edges = []
        for k, e in enumerate(edges_raw):
            we = f"{where}.topology.edges[{k}]"
            if not isinstance(e, list) or len(e) not in (2, 3):
                raise ConfigError(f"{we}: expected [j, i] or [j, i, weight] (i hears j)")
            edges.append((_int(e[0], f"{we}[0]"), _int(e[1], f"{we}[1]"),
                          as_float(e[2], f"{we}[2]") if len(e) == 3 else default_w))  # fmt: skip
        try:
            topology = Topology.from_edges(n, edges)
        except ValueError as exc:
            raise ConfigError(f"{where}.topology: {exc}") from None

        gt = as_table(t.get("guidance", {}), f"{where}.guidance")
        check_keys(gt, {"gamma", "conversion", "speed_min", "speed_max", "leader"}, set(),
                   f"{where}.guidance")  # fmt: skip
        gd = Guidance()
        guidance = Guidance(
            gamma=as_float(gt.get("gamma", gd.gamma), f"{where}.guidance.gamma"),
            conversion=_choice(
                gt.get("conversion", gd.conversion), f"{where}.guidance.conversion", CONVERSIONS
            ),  # fmt: skip
            speed_min=as_float(gt.get("speed_min", gd.speed_min), f"{where}.guidance.speed_min"),
            speed_max=as_float(gt.get("speed_max", gd.speed_max), f"{where}.guidance.speed_max"),
        )
        if not 0 < guidance.speed_min < guidance.speed_max:
            raise ConfigError(
                f"{where}.guidance.speed_min/speed_max: need 0 < speed_min < speed_max, got "
                f"{guidance.speed_min}, {guidance.speed_max}"
            )
        if "leader" in gt:
            lw = f"{where}.guidance.leader"
            lt = as_table(gt["leader"], lw)
            check_keys(
                lt, {"position", "velocity", "weights"}, {"position", "velocity", "weights"}, lw
            )
            weights = _vector(lt["weights"], f"{lw}.weights", n)
            if np.any(weights < 0):
                raise ConfigError(f"{lw}.weights: entries must be >= 0")
            guidance.leader = Leader(
                _vector(lt["position"], f"{lw}.position"),
                _vector(lt["velocity"], f"{lw}.velocity"),
                weights,
            )

        nt = as_table(t.get("noise", {}), f"{where}.noise")
        check_keys(nt, {"position_std", "velocity_std", "bias"}, set(), f"{where}.noise")
        noise = Noise(
            position_std=as_float(nt.get("position_std", 0.0), f"{where}.noise.position_std"),
            velocity_std=as_float(nt.get("velocity_std", 0.0), f"{where}.noise.velocity_std"),
            bias=_rows(nt["bias"], f"{where}.noise.bias", n) if "bias" in nt else None,
        )
        for key in ("position_std", "velocity_std"):
            if getattr(noise, key) < 0:
                raise ConfigError(f"{where}.noise.{key} = {getattr(noise, key)} must be >= 0")

        st = as_table(t.get("sync", {}), f"{where}.sync")
        check_keys(st, {"mode", "c", "d", "K3", "K4"}, set(), f"{where}.sync")
        sync = Sync(
            mode=_choice(st.get("mode", "off"), f"{where}.sync.mode", SYNC_MODES),
            c=as_float(st.get("c", 0.2), f"{where}.sync.c"),
            d=as_float(st.get("d", 0.3), f"{where}.sync.d"),
            K3=as_float(st["K3"], f"{where}.sync.K3") if "K3" in st else None,
            K4=as_float(st["K4"], f"{where}.sync.K4") if "K4" in st else None,
        )
        if not 0 < sync.c < 1:
            raise ConfigError(f"{where}.sync.c = {sync.c} must be in (0, 1)")
        if sync.d <= 0:
            raise ConfigError(f"{where}.sync.d = {sync.d} must be > 0")
        for key in ("K3", "K4"):
            v = getattr(sync, key)
            if v is not None and v < 0:
                raise ConfigError(f"{where}.sync.{key} = {v} must be >= 0")

        svt = as_table(t.get("servo", {}), f"{where}.servo")
        svw = f"{where}.servo"
        check_keys(
            svt,
            {"method", "poles_lon", "poles_lat", "Q_lon", "R_lon", "Q_lat", "R_lat", "K_lon",
             "K_lat", "saturation", "anti_windup"},
            set(),
            svw,
        )  # fmt: skip
        servo = ServoSpec(
            method=_choice(svt.get("method", "place"), f"{svw}.method", SERVO_METHODS),
            saturation=_bool(svt.get("saturation", True), f"{svw}.saturation"),
            anti_windup=_bool(svt.get("anti_windup", True), f"{svw}.anti_windup"),
        )
        for key in ("poles_lon", "poles_lat"):
            if key in svt:
                setattr(servo, key, _poles_from(svt[key], f"{svw}.{key}"))
        for key, shape in (("Q_lon", (8, 8)), ("R_lon", (2, 2)), ("Q_lat", (8, 8)),
                           ("R_lat", (2, 2)), ("K_lon", (2, 8)), ("K_lat", (2, 8))):  # fmt: skip
            if key in svt:
                setattr(servo, key, _rows(svt[key], f"{svw}.{key}", shape[0], shape[1]))
        if (servo.K_lon is None) != (servo.K_lat is None):
            raise ConfigError(f"{svw}: give both K_lon and K_lat, or neither")

        af_raw = t.get("airframe", "paper_uav")
        if isinstance(af_raw, str):
            try:
                airframe = Airframe.builtin(af_raw)
            except ValueError as exc:
                raise ConfigError(f"{where}.airframe: {exc}") from None
        elif isinstance(af_raw, Mapping):
            airframe = Airframe.from_dict(af_raw, where=f"{where}.airframe")
        else:
            raise ConfigError(f"{where}.airframe: expected a built-in name or a table")

        sc = cls(
            uavs=uavs,
            formation=formation,
            topology=topology,
            guidance=guidance,
            noise=noise,
            sync=sync,
            plant=_choice(t.get("plant", "linear"), f"{where}.plant", PLANTS),
            airframe=airframe,
            servo=servo,
            trim_airspeed=as_float(t.get("trim_airspeed", 38.0), f"{where}.trim_airspeed"),
            trim_altitude=as_float(t.get("trim_altitude", 500.0), f"{where}.trim_altitude"),
            duration=as_float(t.get("duration", 200.0), f"{where}.duration"),
            dt=as_float(t.get("dt", 0.02), f"{where}.dt"),
            record_every=_int(t.get("record_every", 1), f"{where}.record_every", 1),
            substeps=_int(t.get("substeps", 1), f"{where}.substeps", 1),
            settle_threshold=as_float(t.get("settle_threshold", 1.0), f"{where}.settle_threshold"),
            max_slot_error=as_float(t.get("max_slot_error", 1000.0), f"{where}.max_slot_error"),
        )
        for key in ("trim_airspeed", "dt", "duration", "settle_threshold", "max_slot_error"):
            if getattr(sc, key) <= 0:
                raise ConfigError(f"{where}.{key} = {getattr(sc, key)} must be > 0")
        steps = sc.duration / sc.dt
        if abs(steps - round(steps)) > 1e-6 * max(1.0, steps) or round(steps) < 1:
            raise ConfigError(
                f"{where}.duration = {sc.duration} must be a positive multiple of dt = {sc.dt}"
            )
        return sc

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Scenario:
        return cls.from_dict(read_toml(path), where=os.fspath(path))

    def to_toml(self, path: str | os.PathLike[str]) -> None:
        self.validate()
        write_toml(path, self.to_dict())

    def hash(self) -> str:
        """A stable SHA-256 of the scenario's content (for checkpoints and result files)."""
        blob = json.dumps(self.to_dict(), sort_keys=True, default=repr).encode()
        return hashlib.sha256(blob).hexdigest()

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.to_dict() == other.to_dict()


__all__ = [
    "Formation", "Guidance", "Leader", "Noise", "Scenario", "ServoSpec", "Sync", "UavInitial",
]  # fmt: skip
