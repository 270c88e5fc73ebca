"""Variants of a scenario: overrides of its fields by dotted path (``sync.mode``,
``uavs[2].airspeed``, ``airframe.mass``, ``comm.delay``, ``events[0].time``) —
docs/montecarlo.md."""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..airframe import FIELDS as _AIRFRAME_FIELDS
from ..airframe import Airframe
from ..scenario import Comm, Event, Link, Scenario

_PART = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[-?\d+\])*)$")
_AIRFRAME_NAMES = {name for name, _, _ in _AIRFRAME_FIELDS}
#: The override that scales every weight of the topology (the topology has no field of it).
WEIGHT_SCALE = "topology.weight_scale"
#: Lists of tables a whole list may replace: (holder class, field) → item class; tables
#: given as mappings are parsed as in a scenario file ({"events": [{"time": 100.0, ...}]}).
_TABLE_LISTS: dict[tuple[type, str], Any] = {(Scenario, "events"): Event, (Comm, "links"): Link}


def _table_list(obj: Any, name: str, value: Any, where: str) -> Any:
    item = _TABLE_LISTS.get((type(obj), name))
    if item is None or not isinstance(value, (list, tuple)):
        return value
    return [
        item.from_dict(x, f"{where}[{k}]") if isinstance(x, Mapping) else x
        for k, x in enumerate(value)
    ]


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
    if key == WEIGHT_SCALE:  # every weight of the graph multiplied (Topology.scaled)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise KeyError(f"{key} takes a number > 0, got {value!r}")
        try:
            root.topology = root.topology.scaled(float(value))
        except ValueError as exc:
            raise KeyError(f"{key}: {exc}") from None
        return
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
            setattr(obj, name, _table_list(obj, name, value, key))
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
                if len(idx) == 1 and isinstance(value, Mapping):
                    value = _table_list(obj, name, [value], f"{where}[{i}]")[0]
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


def jsonable(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (np.integer, np.floating, np.bool_)):
        return v.item()
    if isinstance(v, Mapping):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, complex):
        return [v.real, v.imag]
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    if hasattr(v, "to_dict"):
        return jsonable(v.to_dict())
    return repr(v)


def _flat_keys(overrides: Mapping[str, Any], prefix: str = "") -> set[str]:
    """The dotted paths an override mapping sets, nested mappings flattened
    (``{"turbulence": {"intensity": "light"}}`` sets ``turbulence.intensity``)."""
    keys: set[str] = set()
    for key, value in overrides.items():
        path = f"{prefix}{key}"
        keys.add(path)
        if isinstance(value, Mapping):
            keys |= _flat_keys(value, f"{path}.")
    return keys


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
    # A table intensity set on a scenario with explicit values replaces them; sigma or
    # length set with a table intensity is refused (they would be dropped).
    flat = _flat_keys(overrides)
    if "turbulence.intensity" in flat and not {"turbulence.sigma", "turbulence.length"} & flat:
        if sc.turbulence.intensity != "explicit":
            sc.turbulence.read_tables(sc.turbulence.intensity)
    keys = ", ".join(map(repr, overrides)) or "(none)"
    try:
        sc.turbulence.check_one_source()
        out = Scenario.from_dict(sc.to_dict())
    except (ValueError, TypeError, AttributeError) as exc:
        raise ValueError(f"{label} (overrides {keys}) makes the scenario invalid: {exc}") from None
    return out
