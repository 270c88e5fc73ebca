"""Airframe parameter sets (docs/airframe.md): the built-in paper UAV and TOML files."""

from __future__ import annotations

import os
from collections.abc import Mapping
from importlib import resources
from typing import Any

from . import _core
from ._toml import as_float, as_table, check_keys, read_toml, write_toml
from .errors import ConfigError

#: (name, group, description) of every parameter, in declaration order.
FIELDS: tuple[tuple[str, str, str], ...] = tuple(_core.airframe_fields())
_GROUPS: dict[str, list[str]] = {}
for _name, _group, _ in FIELDS:
    _GROUPS.setdefault(_group, []).append(_name)
_NAMES = {name for name, _, _ in FIELDS}


class Airframe:
    """An immutable, validated airframe parameter set (SI units, radians).

    Parameters are read as attributes (``airframe.mass``); :meth:`replace` returns a
    modified copy. ``Airframe.paper_uav()`` is the paper's 85 kg, 2.4 m UAV with the
    assumed Aerosonde-derived coefficients documented in ``docs/airframe.md``.
    """

    __slots__ = ("_params", "_name")

    def __init__(self, params: _core.AirframeParams, name: str = "custom") -> None:
        if not isinstance(params, _core.AirframeParams):
            raise TypeError("Airframe(params): expected uavform._core.AirframeParams")
        params = _copy_params(params)
        params.validate()
        self._params = params
        self._name = str(name)

    # construction -----------------------------------------------------------------
    @classmethod
    def paper_uav(cls) -> Airframe:
        return cls(_core.paper_uav(), name="paper_uav")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "airframe") -> Airframe:
        """From the nested mapping of the TOML layout (``{"name": ..., "inertia": {...}}``)."""
        table = as_table(data, where)
        check_keys(table, {"name", *_GROUPS}, set(_GROUPS), where)
        name = table.get("name", "custom")
        if not isinstance(name, str):
            raise ConfigError(
                f"{where}.name: expected a string, got {type(name).__name__}", path=f"{where}.name"
            )
        params = _core.AirframeParams()
        for group, names in _GROUPS.items():
            sub = as_table(table[group], f"{where}.{group}")
            check_keys(sub, set(names), set(names), f"{where}.{group}")
            for key in names:
                setattr(params, key, as_float(sub[key], f"{where}.{group}.{key}"))
        try:
            return cls(params, name=name)
        except ValueError as exc:
            # "airframe: mass = -1 must be > 0": the key path is the parameter's.
            msg = str(exc).removeprefix("airframe: ")
            key = msg.split(" ", 1)[0]
            owner = next((g for g, names in _GROUPS.items() if key in names), None)
            path = f"{where}.{owner}.{key}" if owner else where
            raise ConfigError(f"{path}: {msg}", path=path) from None

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> Airframe:
        return cls.from_dict(read_toml(path), where=f"{os.fspath(path)}")

    @classmethod
    def builtin(cls, name: str) -> Airframe:
        """A parameter set shipped in ``uavform/data`` (e.g. ``"paper_uav"``)."""
        ref = resources.files("uavform") / "data" / f"{name}.toml"
        if not ref.is_file():
            raise ValueError(f"airframe: no built-in parameter set named {name!r}")
        with resources.as_file(ref) as p:
            return cls.from_toml(p)

    # export -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"name": self._name}
        for group, names in _GROUPS.items():
            out[group] = {key: float(getattr(self._params, key)) for key in names}
        return out

    def to_toml(self, path: str | os.PathLike[str]) -> None:
        write_toml(path, self.to_dict())

    # access -------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._name

    @property
    def params(self) -> _core.AirframeParams:
        """A copy of the C++ parameter object."""
        return _copy_params(self._params)

    def __getattr__(self, key: str) -> float:
        if key in _NAMES:
            return float(getattr(self._params, key))
        raise AttributeError(f"Airframe has no parameter {key!r}")

    def replace(self, **changes: float) -> Airframe:
        params = _copy_params(self._params)
        for key, value in changes.items():
            if key not in _NAMES:
                raise ValueError(f"airframe: unknown parameter {key!r}")
            setattr(params, key, float(value))
        return Airframe(params, name=self._name)

    # Immutable: copies share the parameters; pickling goes through the TOML mapping.
    def __copy__(self) -> Airframe:
        return self

    def __deepcopy__(self, memo: dict[int, Any]) -> Airframe:
        return self

    def __reduce__(self) -> tuple[Any, ...]:
        return (Airframe.from_dict, (self.to_dict(),))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Airframe):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(tuple(float(getattr(self._params, n)) for n, _, _ in FIELDS))

    def __repr__(self) -> str:
        return f"Airframe(name={self._name!r}, mass={self.mass}, span={self.b})"


def _copy_params(p: _core.AirframeParams) -> _core.AirframeParams:
    q = _core.AirframeParams()
    for key, _, _ in FIELDS:
        setattr(q, key, getattr(p, key))
    return q


__all__ = ["Airframe", "FIELDS"]
