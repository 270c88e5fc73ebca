"""matplotlib's pyplot, imported on first use (the ``[plot]`` extra). The backend is left
as the user chose it: the library never calls ``matplotlib.use``."""

from __future__ import annotations

from typing import Any

from .._extras import require


def pyplot() -> Any:
    return require("matplotlib.pyplot", "plot", "plotting needs matplotlib")
