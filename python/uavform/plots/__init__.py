"""Figures (the ``[plot]`` extra: matplotlib). Every function takes optional axes (``ax=``)
and returns the figure; the numbers come from the library, never from here. Importing this
package does not import matplotlib and nothing here changes the matplotlib backend.

``simulation``: one run (:func:`plot_simulation`, :func:`paper_figures`, ...);
``montecarlo``: studies; ``stability``: the formation's eigenvalues and margin map.
Result objects have ``.plot(...)`` methods that call these.
"""

from __future__ import annotations

from .montecarlo import (
    monte_carlo_series,
    monte_carlo_summary,
    plot_monte_carlo,
    save_monte_carlo_figures,
)
from .simulation import (
    SHAPE_FRACTIONS,
    SIMULATION_KINDS,
    formation_error,
    formation_shape,
    open_loop_response,
    paper_figures,
    plot_simulation,
    save_simulation_figures,
    trajectory_3d,
)
from .stability import stability_eigenvalues, stability_map

__all__ = [
    "SHAPE_FRACTIONS",
    "SIMULATION_KINDS",
    "formation_error",
    "formation_shape",
    "monte_carlo_series",
    "monte_carlo_summary",
    "open_loop_response",
    "paper_figures",
    "plot_monte_carlo",
    "plot_simulation",
    "save_monte_carlo_figures",
    "save_simulation_figures",
    "stability_eigenvalues",
    "stability_map",
    "trajectory_3d",
]
