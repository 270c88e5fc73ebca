"""TOML reading/writing helpers shared by the configuration loaders."""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import tomli_w

from .errors import ConfigError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def read_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{p}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: invalid TOML: {exc}") from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise ConfigError(f"{p}: invalid TOML: arrays or inline tables nested too deeply") from None
    except UnicodeDecodeError as exc:  # TOML is UTF-8 text
        raise ConfigError(
            f"{p}: invalid TOML: not UTF-8 text ({exc.reason} at byte {exc.start})"
        ) from None


def write_toml(path: str | os.PathLike[str], data: Mapping[str, Any]) -> None:
    """Write atomically: a partial file never replaces a good one."""
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp")
    with tmp.open("wb") as fh:
        tomli_w.dump(dict(data), fh)
    os.replace(tmp, p)


def as_float(value: Any, where: str) -> float:
    """A TOML number as float; bools and other types are errors naming `where`."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(
            f"{where}: expected a number, got {type(value).__name__} {value!r}", path=where
        )
    try:
        v = float(value)
    except OverflowError:
        v = math.inf
    if not math.isfinite(v):
        raise ConfigError(f"{where}: expected a finite number, got {value!r}", path=where)
    return v


def check_keys(table: Mapping[str, Any], allowed: set[str], required: set[str], where: str) -> None:
    unknown = sorted((k for k in table if k not in allowed), key=repr)
    if unknown:
        raise ConfigError(
            f"{where}.{unknown[0]}: unknown key (expected one of: {', '.join(sorted(allowed))})",
            path=f"{where}.{unknown[0]}",
        )
    missing = sorted(required - set(table))
    if missing:
        raise ConfigError(f"{where}.{missing[0]}: missing key", path=f"{where}.{missing[0]}")


def as_table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ConfigError(f"{where}: expected a table, got {type(value).__name__}", path=where)
    return value
