"""Result files: written whole or not at all, and read back by what they hold.

Every netCDF file uavform writes names its kind (``uavform_kind``: ``"simulation"`` for a
:class:`~uavform.SimulationResult`, ``"monte_carlo"`` for a
:class:`~uavform.MonteCarloResult`) and the version of its layout
(``uavform_format_version``); :func:`load_result` reads either back (docs/api.md).
"""

from __future__ import annotations

import contextlib
import errno
import json
import os
import uuid
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from .montecarlo.result import MonteCarloResult
    from .scenario import Scenario
    from .simulation import SimulationResult

#: The attribute naming what a file holds, and the attribute with its layout's version.
KIND_ATTR = "uavform_kind"
FORMAT_ATTR = "uavform_format_version"
#: The layout this code writes; it reads this one and every older one. Version 0 is a file
#: written before the two attributes existed (the same layout, recognised by its contents).
FORMAT_VERSION = 1
SIMULATION, MONTE_CARLO = "simulation", "monte_carlo"
_HOLDS = {SIMULATION: "a single run (SimulationResult)",
          MONTE_CARLO: "a Monte Carlo study (MonteCarloResult)"}  # fmt: skip
#: The ``title`` attribute of a study file (also before version 1).
MONTE_CARLO_TITLE = "uavform Monte Carlo study"


@contextlib.contextmanager
def replaced_atomically(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A fresh temporary name beside ``path`` to write, renamed over ``path`` when the block
    ends normally: a failed or interrupted write leaves ``path`` as it was and no temporary
    file behind, and two writers never share a temporary name. Creates the parent directory.
    (Only a killed process leaves its ``.NAME.<hex>.tmp`` behind, never in ``path``'s place.)"""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.{uuid.uuid4().hex}.tmp")
    try:
        yield tmp
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def write_atomically(path: str | os.PathLike[str], write: Callable[[Path], None]) -> None:
    """Call ``write`` on a temporary name and rename it over ``path``
    (:func:`replaced_atomically`)."""
    with replaced_atomically(path) as tmp:
        write(tmp)


def format_attrs(kind: str) -> dict[str, Any]:
    """The attributes that mark a dataset as a uavform file of ``kind``."""
    return {KIND_ATTR: kind, FORMAT_ATTR: FORMAT_VERSION}


def open_dataset(path: str | os.PathLike[str]) -> Any:
    """The netCDF file at ``path`` read whole into memory (the file is closed again), its
    values as stored: no time or timedelta decoding. A missing file raises
    FileNotFoundError; a file that is not netCDF a ValueError naming it."""
    from ._extras import require

    xr = require("xarray", "io", "reading netCDF needs xarray")
    p = Path(path)
    if p.is_dir():
        raise IsADirectoryError(errno.EISDIR, "a directory, not a netCDF file", str(p))
    if not p.is_file():
        raise FileNotFoundError(errno.ENOENT, "no such file", str(p))
    try:
        with xr.open_dataset(p, decode_times=False, decode_timedelta=False) as ds:
            return ds.load()
    except PermissionError:
        raise
    except (OSError, ValueError) as exc:
        raise ValueError(f"{p}: not a netCDF file that can be read ({exc})") from None


def result_kind(ds: Any, name: str, expect: str | None = None) -> tuple[str, int]:
    """(kind, format version) of a dataset read from the file ``name``; a ValueError naming
    the file when it is no uavform result, of a kind or a version this code does not read,
    or (``expect`` given) of another kind."""
    kind = ds.attrs.get(KIND_ATTR)
    if kind is None:
        kind, version = _unmarked_kind(ds, name), 0
    else:
        version = ds.attrs.get(FORMAT_ATTR)
        if not isinstance(kind, str) or kind not in _HOLDS:
            raise ValueError(
                f"{name}: a uavform file of kind {kind!r}, which this version of uavform "
                f"does not read ({KIND_ATTR} must be one of {', '.join(_HOLDS)})"
            )
        if isinstance(version, bool) or not _is_integer(version) or int(version) < 1:
            raise ValueError(f"{name}: {FORMAT_ATTR} = {version!r} must be an integer >= 1")
        version = int(version)
        if version > FORMAT_VERSION:
            raise ValueError(
                f"{name}: {_HOLDS[kind]} in file format version {version}, written by uavform "
                f"{ds.attrs.get('uavform_version', '(unknown)')}; this uavform reads versions "
                f"up to {FORMAT_VERSION}: read it with a newer uavform"
            )
    if expect is not None and kind != expect:
        raise ValueError(
            f"{name}: holds {_HOLDS[kind]}, not {_HOLDS[expect]} (uavform.load_result reads either)"
        )
    return kind, version


def _unmarked_kind(ds: Any, name: str) -> str:
    """The kind of a file without the kind attribute: one uavform wrote before it existed
    (recognised by its attributes and variables), or else not a uavform file."""
    attrs = ds.attrs
    if attrs.get("title") == MONTE_CARLO_TITLE:
        return MONTE_CARLO
    if {"uavform_version", "scenario_toml", "status", "seed"} <= set(attrs) and "position" in ds:
        return SIMULATION
    raise ValueError(
        f"{name}: not a uavform result file: a netCDF file without the {KIND_ATTR!r} "
        "attribute that SimulationResult.to_netcdf and MonteCarloResult.to_netcdf write"
    )


def require_variables(ds: Any, name: str, dims: Mapping[str, tuple[str, ...]]) -> None:
    """A ValueError naming the file and the first variable of ``dims`` (name → its
    dimensions) it lacks or holds over other dimensions."""
    for v, want in dims.items():
        if v not in ds.variables:
            raise ValueError(f"{name}: variable {v!r} missing: the file is incomplete")
        got = tuple(ds[v].dims)
        if got != want:
            raise ValueError(f"{name}: variable {v!r} has dimensions {got}, expected {want}")


def require_attrs(ds: Any, name: str, names: Iterable[str]) -> None:
    """A ValueError naming the file and the first attribute of ``names`` it lacks."""
    for a in names:
        if a not in ds.attrs:
            raise ValueError(f"{name}: attribute {a!r} missing: the file is incomplete")


def stored_scenario(text: Any, name: str) -> Scenario:
    """The scenario a file stores as TOML (``scenario_toml``), read with
    ``Scenario.from_dict``; one that does not load raises a ValueError naming the file."""
    from ._toml import tomllib
    from .scenario import Scenario

    try:
        return Scenario.from_dict(tomllib.loads(str(text)))
    except (ValueError, TypeError, tomllib.TOMLDecodeError) as exc:
        raise ValueError(
            f"{name}: the stored scenario (scenario_toml) does not load: {exc}"
        ) from None


def _is_integer(v: Any) -> bool:
    return isinstance(v, (int, np.integer))


def load_result(path: str | os.PathLike[str]) -> SimulationResult | MonteCarloResult:
    """The result saved at ``path``: a :class:`~uavform.SimulationResult` for a file written
    by :meth:`SimulationResult.to_netcdf`, a :class:`~uavform.MonteCarloResult` for one
    written by :meth:`MonteCarloResult.to_netcdf` — equal to what was saved, every array
    bit for bit. Needs the ``[io]`` extra. A file that is not netCDF, not a uavform result,
    of an unknown kind or of a newer format version raises a ValueError naming it."""
    from .montecarlo.result import MonteCarloResult
    from .simulation import SimulationResult

    ds = open_dataset(path)
    kind, _ = result_kind(ds, str(path))
    if kind == SIMULATION:
        return SimulationResult._from_dataset(ds, str(path))
    return MonteCarloResult._from_dataset(ds, str(path))


#: The attribute that holds a result's warning-level findings, as JSON (a list of objects
#: with code, path, severity and message); a file without it has none.
WARNINGS_ATTR = "warnings_json"


def findings_json(findings: Any) -> str:
    """The findings as the JSON text of :data:`WARNINGS_ATTR`."""
    return json.dumps(
        [{"code": f.code, "path": f.path, "severity": f.severity, "message": f.message}
         for f in findings]
    )  # fmt: skip


def stored_findings(attrs: Any, name: str) -> tuple[Any, ...]:
    """The findings a file stores (:data:`WARNINGS_ATTR`), () when it has none; a value that
    does not read raises a ValueError naming the file."""
    from .findings import Finding

    text = attrs.get(WARNINGS_ATTR)
    if text is None:
        return ()
    try:
        return tuple(
            Finding(str(d["code"]), str(d["path"]), str(d["severity"]), str(d["message"]))
            for d in json.loads(str(text))
        )
    except (ValueError, TypeError, KeyError) as exc:
        raise ValueError(
            f"{name}: the stored findings ({WARNINGS_ATTR}) do not read: {exc}"
        ) from None
