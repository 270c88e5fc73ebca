"""The scenario root: the whole tree, its TOML file and its C++ parameters.

Each section is a dataclass in its own module that parses and writes its own table
(``from_dict(table, where)`` / ``to_dict()``) and fills its fields of the C++ spec
(``to_spec(spec, where)``); ``SECTIONS`` lists the optional tables. A new section (wind,
sensors, a network, events, ...) is a new module with such a class, a field of
:class:`Scenario` and an entry in ``SECTIONS``. Types and unknown keys are checked while
parsing; what the values mean (ranges, shapes, consistency) is checked once, by the C++
library, whose errors arrive as :class:`~uavform.ConfigError` with the key path.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

import numpy as np

from .. import _core
from .._toml import read_toml, write_toml
from ..airframe import Airframe
from ..errors import ConfigError
from ..topology import Topology
from ._parse import as_float, as_table, check_keys, fail
from ._strict import Strict
from .avoidance import Avoidance
from .build import SPACING_DEFAULT, build
from .comm import Comm
from .events import Event
from .formation import Formation, topology_from_dict, topology_to_dict, topology_to_spec
from .guidance import Guidance
from .names import AIRFRAME_DEFAULT
from .noise import Noise
from .run import FLOATS, INTS, KEYS, PLANT_DEFAULT, run_from_dict, run_to_dict, run_to_spec
from .servo import ServoSpec
from .sync import Sync
from .turbulence import Turbulence
from .uavs import UavInitial, uavs_from_list, uavs_to_spec
from .uavs import _plain as _plain_uavs
from .wind import Wind

#: The optional tables: name → section class.
SECTIONS: dict[str, Any] = {"guidance": Guidance, "noise": Noise, "sync": Sync, "servo": ServoSpec}
# The radio and the events (docs/network.md). A section whose value has ``is_default()``
# true is left out of ``to_dict`` (a scenario without it keeps its hash); the names in
# ``ARRAY_SECTIONS`` are arrays of tables (``[[events]]``): a list of the class, [] by
# default, left out when empty.
SECTIONS.update({"comm": Comm, "events": Event})
ARRAY_SECTIONS = {"events"}
SECTIONS.update({"wind": Wind, "turbulence": Turbulence, "avoidance": Avoidance})
#: The scenarios shipped in ``uavform/data`` (:meth:`Scenario.builtin`).
BUILTIN_SCENARIOS = ("paper", "paper_crosswind", "paper_turbulence", "mission")
_REQUIRED = {"uavs", "formation", "topology"}
_TOP_KEYS = {*KEYS, "airframe", *_REQUIRED, *SECTIONS}


def _default_airframe() -> Airframe:
    return Airframe.paper_uav()


def _airframe_from(value: Any, where: str) -> Airframe:
    if isinstance(value, str):
        try:
            return Airframe.builtin(value)
        except ConfigError:
            raise
        except ValueError as exc:
            fail(where, str(exc).removeprefix("airframe: "))
    if isinstance(value, Mapping):
        return Airframe.from_dict(value, where=where)
    fail(where, f"expected a built-in name or a table, got {type(value).__name__}")


def _check_array(value: Any, name: str, section: Any) -> None:
    if not isinstance(value, list):
        fail(name, f"expected a list of uavform.scenario.{section.__name__}, got {value!r}")
    for k, x in enumerate(value):
        if not isinstance(x, section):
            fail(f"{name}[{k}]", f"expected uavform.scenario.{section.__name__}, got {x!r}")


def _array_from(value: Any, where: str, section: Any) -> list[Any]:
    if not isinstance(value, list):
        fail(where, f"expected an array of tables [[{where.rsplit('.', 1)[-1]}]]")
    return [section.from_dict(x, f"{where}[{k}]") for k, x in enumerate(value)]


def _digest(*arrays: np.ndarray) -> str:
    """SHA-256 of arrays' shapes, dtypes and bytes."""
    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.shape}{a.dtype.str}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


@dataclass
class Scenario(Strict):
    """One formation-flight scenario. Mutable; :meth:`validate` checks it whole."""

    uavs: list[UavInitial]
    formation: Formation
    topology: Topology
    guidance: Guidance = field(default_factory=Guidance)
    noise: Noise = field(default_factory=Noise)
    sync: Sync = field(default_factory=Sync)
    plant: str = PLANT_DEFAULT
    airframe: Airframe = field(default_factory=_default_airframe)
    servo: ServoSpec = field(default_factory=ServoSpec)
    trim_airspeed: float = FLOATS["trim_airspeed"]
    trim_altitude: float = FLOATS["trim_altitude"]
    duration: float = FLOATS["duration"]
    dt: float = FLOATS["dt"]
    record_every: int = INTS["record_every"]
    substeps: int = INTS["substeps"]
    settle_threshold: float = FLOATS["settle_threshold"]
    max_slot_error: float = FLOATS["max_slot_error"]
    comm: Comm = field(default_factory=Comm)
    events: list[Event] = field(default_factory=list)
    wind: Wind = field(default_factory=Wind)
    turbulence: Turbulence = field(default_factory=Turbulence)
    avoidance: Avoidance = field(default_factory=Avoidance)

    # ---------------------------------------------------------------- construction
    @classmethod
    def paper(cls) -> Scenario:
        """The paper's scenario (docs/scenarios.md): five paper UAVs, Table 1, the assumed
        topology, γ = 6, σ = 1 m, sync off."""
        ref = resources.files("uavform") / "data" / "paper.toml"
        with resources.as_file(ref) as p:
            return cls.from_toml(p)

    @classmethod
    def mission(cls) -> Scenario:
        """The built-in mission (docs/missions.md): the five paper UAVs in the leader's axes
        behind a virtual leader that climbs 50 m, turns 180° at 3°/s and flies on; the
        triangle becomes a line abreast at 150 s over 20 s; U4 is lost at 250 s; frozen
        moderate turbulence, Gauss–Markov GPS error and a radio with a period, a delay and
        loss."""
        return cls.builtin("mission")

    @classmethod
    def builtin(cls, name: str) -> Scenario:
        """A scenario shipped with the package (``BUILTIN_SCENARIOS``): ``"paper"``,
        ``"paper_crosswind"`` (10 m/s across the course), ``"paper_turbulence"`` (moderate,
        frozen); docs/scenarios.md; ``"mission"`` (:meth:`mission`)."""
        if name not in BUILTIN_SCENARIOS:
            raise ConfigError(
                f"scenario: unknown built-in {name!r} (one of {', '.join(BUILTIN_SCENARIOS)})"
            )
        ref = resources.files("uavform") / "data" / f"{name}.toml"
        with resources.as_file(ref) as p:
            return cls.from_toml(p)

    @classmethod
    def build(
        cls,
        shape: Any,
        n: int,
        spacing: float = SPACING_DEFAULT,
        topology: str | tuple[str, int] | Topology = "star",
        **options: Any,
    ) -> Scenario:
        """A formation of ``n`` UAVs in one call (docs/scenarios.md, "Builders"), validated.

        ``shape``: ``"v"``, ``"line_abreast"``, ``"column"``, ``"grid"``, ``"ring"``, or an
        (n, 3) array of slot offsets in formation axes (x forward along ``course``, y left,
        z up) [m]. UAV 0 (the leader; the root of ``"chain"`` and ``"star"``) is at the
        origin of every shape; ``spacing`` [m] is the distance between neighbouring slots
        (along each arm of the V, across a line or a grid's rank, between ranks, along the
        ring's chords); :func:`uavform.scenario.build.shape_offsets` gives each geometry.
        ``half_angle`` [rad, default 30°] is the V's arm angle off the backward axis,
        ``columns`` the grid's UAVs per rank (default ⌈√n⌉); each only with its shape.

        ``topology``: ``"star"`` (default: every UAV hears UAV 0), ``"chain"`` (UAV i hears
        i − 1), ``"ring"`` (i hears i ± 1) or ``("ring", k)`` (i ± 1 … i ± k),
        ``"complete"``, each edge of weight ``weight`` (default 0.02, the paper's); or a
        :class:`Topology` of n UAVs. Which of them the paper's gains keep stable, and up to
        which n, is tabulated in docs/scenarios.md.

        The UAVs start at trim on their slots: ``trim_airspeed``, level, on ``course``
        [rad from north, default 0], the formation's origin at ``origin`` (G: north, east,
        up; default (0, 0, ``trim_altitude``)); ``perturb`` [m] adds a normal position error
        of that standard deviation per axis, drawn from ``seed`` (default 0; same seed ⇒
        same scenario). The offsets are stored in G (``frame="ground"``, default) or in
        formation axes (``frame="velocity"``). Any other keyword sets that top-level field of
        the scenario (``duration``, ``dt``, ``plant``, ``trim_airspeed``, ``guidance``,
        ``noise``, ...; a section may be given as its table, a dict); an unknown name is a
        ConfigError, and so is every bad argument, naming it (``n``, ``shape``,
        ``spacing``, ``topology``, ...).
        """
        return build(cls, shape, n, spacing, topology, **options)

    @property
    def n(self) -> int:
        return len(self.uavs)

    def copy(self) -> Scenario:
        """An independent deep copy (not validated again). A list of UavInitial is copied
        UAV by UAV directly and handed to the generic deep copy of the rest."""
        uavs = self.uavs
        memo: dict[int, Any] = {}
        if isinstance(uavs, list) and all(type(u) is UavInitial for u in uavs):
            memo[id(uavs)] = [u.copied() for u in uavs]
        return copy.deepcopy(self, memo)

    # ---------------------------------------------------------------- validation
    def to_spec(self) -> Any:
        """The C++ ``ScenarioSpec`` of every field, with the inner loop's design request but
        not its design (:func:`uavform.spec.build_spec` adds the trim, linear model and
        gains). Checks the types only; raises ConfigError naming the key path."""
        spec = _core.ScenarioSpec()
        uavs_to_spec(self.uavs, spec, "uavs")
        if not isinstance(self.formation, Formation):
            fail("formation", f"expected uavform.scenario.Formation, got {self.formation!r}")
        self.formation.to_spec(spec)
        topology_to_spec(self.topology, spec)
        for name, section in SECTIONS.items():
            value = getattr(self, name)
            if name in ARRAY_SECTIONS:
                _check_array(value, name, section)
            elif not isinstance(value, section):
                fail(name, f"expected uavform.scenario.{section.__name__}, got {value!r}")
        self.guidance.to_spec(spec)
        self.noise.to_spec(spec)
        self.sync.to_spec(spec)
        self.comm.to_spec(spec)
        spec.events = [e.to_spec(f"events[{k}]") for k, e in enumerate(self.events)]
        self.wind.to_spec(spec)
        self.avoidance.to_spec(spec)
        self.turbulence.to_spec(
            spec,
            as_float(self.trim_altitude, "trim_altitude"),
            as_float(self.trim_airspeed, "trim_airspeed"),
        )
        self.servo.check()
        if not isinstance(self.airframe, Airframe):
            fail("airframe", f"expected uavform.Airframe, got {type(self.airframe).__name__}")
        loop = spec.inner_loop  # what the inner loop is designed from (build_spec designs it)
        loop.airframe = self.airframe.params
        loop.trim_airspeed = as_float(self.trim_airspeed, "trim_airspeed")
        loop.trim_altitude = as_float(self.trim_altitude, "trim_altitude")
        loop.design = self.servo.design_request()
        loop.saturation = bool(self.servo.saturation)
        loop.anti_windup = bool(self.servo.anti_windup)
        run_to_spec(self, spec)
        return spec

    def validate(self, where: str = "scenario") -> Scenario:
        """Check every field (types here, meaning in C++); raises ConfigError whose message
        starts with the key path below ``where``."""
        try:
            self.to_spec().validate()
        except ConfigError as exc:
            raise exc.within(where) from None
        return self

    # ---------------------------------------------------------------- TOML mapping
    def to_dict(self) -> dict[str, Any]:
        return self._as_dict(compact=False)

    def _as_dict(self, compact: bool) -> dict[str, Any]:
        """The TOML layout; ``compact``: the UAVs, the offsets and the edges as digests of
        their arrays (for in-memory caches: the same content gives the same digests, and a
        100,000-UAV scenario costs milliseconds instead of seconds of JSON)."""
        d = run_to_dict(self)
        if not isinstance(self.airframe, Airframe):
            fail("airframe", "expected uavform.Airframe")
        d["airframe"] = (
            AIRFRAME_DEFAULT if self.airframe == Airframe.paper_uav() else self.airframe.to_dict()
        )
        plain = _plain_uavs(self.uavs) if compact and isinstance(self.uavs, list) else None
        if plain is not None:
            d["uavs"] = _digest(*plain)
            d["formation"] = {"frame": self.formation.frame,
                              "offsets": _digest(np.asarray(self.formation.offsets))}  # fmt: skip
        else:
            d["uavs"] = [u.to_dict() for u in self.uavs]
            d["formation"] = self.formation.to_dict()
        if not isinstance(self.topology, Topology):
            fail("topology", "expected uavform.Topology")
        if compact:
            edges = np.asarray(self.topology._core.edge_array(), dtype=np.float64)
            d["topology"] = {"n": self.topology.n, "edges": _digest(edges)}
        else:
            d["topology"] = topology_to_dict(self.topology)
        # A section whose value has ``is_default()`` true (the air, when still) is left out,
        # so that a scenario without it keeps its file and hash.
        for name in SECTIONS:
            value = getattr(self, name)
            if name in ARRAY_SECTIONS:
                if value:
                    d[name] = [x.to_dict() for x in value]
            elif not getattr(value, "is_default", lambda: False)():
                d[name] = value.to_dict()
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "scenario") -> Scenario:
        """Parse the TOML layout (docs/scenarios.md) and validate it."""
        t = as_table(data, where)
        check_keys(t, _TOP_KEYS, _REQUIRED, where)
        uavs = uavs_from_list(t["uavs"], f"{where}.uavs")
        sections: dict[str, Any] = {
            name: _array_from(t.get(name, []), f"{where}.{name}", s)
            if name in ARRAY_SECTIONS
            else s.from_dict(t.get(name, {}), f"{where}.{name}")
            for name, s in SECTIONS.items()
        }
        sc = cls(
            uavs=uavs,
            formation=Formation.from_dict(t["formation"], f"{where}.formation"),
            topology=topology_from_dict(t["topology"], f"{where}.topology", len(uavs)),
            airframe=_airframe_from(t.get("airframe", AIRFRAME_DEFAULT), f"{where}.airframe"),
            **sections,
            **run_from_dict(t, where),
        )
        # The events' offsets are written in the axes of the formation's (stored in G).
        heading = Formation.axes_heading_of(t["formation"], f"{where}.formation")
        if heading is not None:
            for e in sc.events:  # a wrong shape is left to validate(), which names it
                shape = np.shape(e.offsets) if e.offsets is not None else ()
                if e.kind == "set_offsets" and len(shape) == 2 and shape[1] == 3:
                    e.offsets = Formation.axes_to_ground(e.offsets, heading)
        sc.validate(where)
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

    def _content_key(self) -> str:
        """A digest of the content for in-memory caches (never stored; files use
        :meth:`hash`): equal for equal content, the large arrays digested as bytes."""
        blob = json.dumps(self._as_dict(compact=True), sort_keys=True, default=repr).encode()
        return hashlib.sha256(blob).hexdigest()

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.to_dict() == other.to_dict()
