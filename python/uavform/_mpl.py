"""matplotlib's pyplot with a non-interactive backend (shared by the plotting modules)."""

from __future__ import annotations

from typing import Any


def pyplot() -> Any:
    """Import pyplot, switching to the Agg backend unless one that renders to files or to a
    notebook is already selected (figures are written as PNG; no display is needed)."""
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            matplotlib.use("Agg")
        except Exception:  # pragma: no cover - a GUI backend already in use
            pass
    import matplotlib.pyplot as plt

    return plt
