"""Type parsing of scenario tables: every error is a ConfigError naming the key path.

These check types and shapes a value must have to be stored at all (a number, 3 numbers,
an integer a C ``int`` holds); what the values mean is checked once, in C++
(docs/scenarios.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NoReturn

import numpy as np
from numpy.typing import NDArray

from .._toml import as_float, as_table, check_keys
from ..errors import ConfigError

FloatArray = NDArray[np.float64]

_INT_MIN, _INT_MAX = -(2**31), 2**31 - 1

__all__ = [
    "FloatArray", "angle", "as_float", "as_table", "boolean", "check_keys", "choice", "fail",
    "integer", "number_list", "poles", "rows", "vector",
]  # fmt: skip


def fail(path: str, detail: str) -> NoReturn:
    raise ConfigError(f"{path}: {detail}", path=path)


def _is_sequence(value: Any) -> bool:
    return not isinstance(value, (str, bytes, Mapping)) and hasattr(value, "__len__")


def integer(value: Any, where: str) -> int:
    """An integer a C ``int`` holds (the C++ fields are ``int``)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        fail(where, f"expected an integer, got {type(value).__name__} {value!r}")
    if not _INT_MIN <= int(value) <= _INT_MAX:
        fail(where, f"{value} is outside the integer range [{_INT_MIN}, {_INT_MAX}]")
    return int(value)


def choice(value: Any, where: str, options: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in options:
        fail(where, f"expected one of {', '.join(options)}, got {value!r}")
    return value


def boolean(value: Any, where: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        fail(where, f"expected true or false, got {value!r}")
    return bool(value)


def number_list(value: Any, where: str) -> FloatArray:
    """A list of numbers of any length."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not _is_sequence(value):
        fail(where, f"expected a list of numbers, got {type(value).__name__}")
    return np.array([as_float(v, f"{where}[{k}]") for k, v in enumerate(value)], dtype=np.float64)


def _finite_array(value: Any, shape: tuple[int | None, ...]) -> bool:
    """A real (not bool) numpy array of that shape (None: any length) with finite values:
    taken as it is, without checking it number by number."""
    return (
        isinstance(value, np.ndarray)
        and value.dtype.kind in "fiu"
        and value.ndim == len(shape)
        and all(want is None or got == want for got, want in zip(value.shape, shape, strict=True))
        and bool(np.isfinite(value).all())
    )


def vector(value: Any, where: str, size: int = 3) -> FloatArray:
    if _finite_array(value, (size,)):
        return np.array(value, dtype=np.float64)
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not _is_sequence(value):
        fail(where, f"expected {size} numbers, got {type(value).__name__}")
    if len(value) != size:
        fail(where, f"expected {size} numbers, got {len(value)}")
    return np.array([as_float(v, f"{where}[{k}]") for k, v in enumerate(value)], dtype=np.float64)


def rows(value: Any, where: str, cols: int = 3, count: int | None = None) -> FloatArray:
    """A list of rows of ``cols`` numbers; ``count`` fixes the number of rows (a shape
    the type has, e.g. a 2 × 8 gain), otherwise the C++ check compares it with the UAVs."""
    if _finite_array(value, (count, cols)):
        return np.array(value, dtype=np.float64).reshape(value.shape[0], cols)
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if not _is_sequence(value):
        fail(where, f"expected a list of rows of {cols} numbers")
    if count is not None and len(value) != count:
        fail(where, f"expected {count} rows, got {len(value)}")
    out = [vector(r, f"{where}[{k}]", cols) for k, r in enumerate(value)]
    return np.array(out, dtype=np.float64).reshape(len(out), cols)


def angle(table: Mapping[str, Any], key: str, where: str, default: float | None) -> float:
    """``key`` in radians or ``key_deg`` in degrees (never both)."""
    has_rad, has_deg = key in table, f"{key}_deg" in table
    if has_rad and has_deg:
        fail(f"{where}.{key}", f"give {key} or {key}_deg, not both")
    if has_deg:
        return math.radians(as_float(table[f"{key}_deg"], f"{where}.{key}_deg"))
    if has_rad:
        return as_float(table[key], f"{where}.{key}")
    if default is None:
        fail(f"{where}.{key}", "missing key")
    return default


def poles(value: Any, where: str) -> list[complex]:
    """Poles as ``[re, im]`` pairs or real numbers."""
    if not _is_sequence(value):
        fail(where, "expected a list of poles ([re, im] pairs or numbers)")
    out = []
    for k, p in enumerate(value):
        if isinstance(p, (int, float, np.integer, np.floating)) and not isinstance(p, bool):
            out.append(complex(as_float(p, f"{where}[{k}]"), 0.0))
        elif isinstance(p, complex):
            re, im = as_float(p.real, f"{where}[{k}]"), as_float(p.imag, f"{where}[{k}]")
            out.append(complex(re, im))
        else:
            re, im = vector(p, f"{where}[{k}]", 2)
            out.append(complex(re, im))
    return out
