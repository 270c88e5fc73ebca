"""Optional dependencies behind extras: ``require("xarray", "io")`` imports a module or
raises an ImportError that names the extra to install (docs/api.md lists the extras)."""

from __future__ import annotations

import importlib
from types import ModuleType

#: Extra → what it installs (pyproject.toml's optional dependencies).
EXTRAS = {
    "plot": "matplotlib",
    "io": "xarray, netCDF4, pandas",
    "dask": "dask[distributed]",
    "control": "python-control",
    "graph": "networkx",
    "progress": "tqdm",
    "replay": "plotly",
    "rl": "gymnasium, pettingzoo",
}


def require(module: str, extra: str, feature: str | None = None) -> ModuleType:
    """Import ``module``; when it is missing, an ImportError that names the extra
    (``pip install 'uavform[extra]'``)."""
    if extra not in EXTRAS:  # a programming error in uavform itself
        raise ValueError(f"extra: unknown extra {extra!r} (one of {', '.join(EXTRAS)})")
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        what = feature or f"this feature needs {module.split('.')[0]}"
        raise ImportError(
            f"{what}, which is not installed: pip install 'uavform[{extra}]' "
            f"(or 'uavform[all]'); {exc}",
            name=exc.name,
        ) from exc


__all__ = ["EXTRAS", "require"]
