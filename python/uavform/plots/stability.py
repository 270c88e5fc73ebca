"""Stability figures. The numbers come from :mod:`uavform.stability`
(``stability_margins``, ``analyze_stability``); this module only draws them."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._pyplot import pyplot as _pyplot

if TYPE_CHECKING:  # types only: the figures depend on the analysis, never the reverse
    from ..scenario import Scenario
    from ..stability import StabilityReport


def stability_map(
    scenario: Scenario,
    gammas: Sequence[float] | Any,
    weights_scale: Sequence[float] | Any,
    ax: Any = None,
    *,
    sampled: bool = False,
) -> Any:
    """Stability margin over (γ, weight scale) and the eigenvalues at the scenario's point.

    Left: the largest real part outside the rigid motion, ``max Re λ`` [1/s], for every
    velocity gain γ in ``gammas`` and every factor in ``weights_scale`` applied to all
    weights ``a_ij`` (blue: stable, red: unstable, black line: the boundary), with the
    scenario's own point (its γ, scale 1) marked. Right: the eigenvalues at that point
    (rigid-motion ones as crosses). ``ax``: None (a new figure), or a pair of axes
    ``(map, eigenvalues)``, or one axes (the map only). Returns the figure."""
    plt = _pyplot()
    from matplotlib.colors import TwoSlopeNorm

    from ..stability import analyze_stability, stability_margins

    g = np.asarray(gammas, dtype=np.float64).ravel()
    s = np.asarray(weights_scale, dtype=np.float64).ravel()
    margins = stability_margins(scenario, g, s, sampled=sampled)  # (gammas, scales)
    report = analyze_stability(scenario, sampled=sampled)

    if ax is None:
        fig, (ax_map, ax_eig) = plt.subplots(1, 2, figsize=(12, 4.8))
    elif isinstance(ax, (list, tuple, np.ndarray)):
        ax_map, ax_eig = np.ravel(ax)[:2]
        fig = ax_map.figure
    else:
        ax_map, ax_eig = ax, None
        fig = ax.figure

    finite = margins[np.isfinite(margins)]
    lo = float(finite.min()) if finite.size else -1.0
    hi = float(finite.max()) if finite.size else 1.0
    if not lo < 0.0 < hi:
        bound = max(abs(lo), abs(hi), 1e-12)
        lo, hi = -bound, bound
    norm = TwoSlopeNorm(vmin=lo, vcenter=0.0, vmax=hi)
    mesh = ax_map.pcolormesh(g, s, margins.T, cmap="RdBu_r", norm=norm, shading="auto")
    if g.size > 1 and s.size > 1 and lo < 0.0 < hi:
        ax_map.contour(g, s, margins.T, levels=[0.0], colors="k", linewidths=1.2)
    cb = fig.colorbar(mesh, ax=ax_map)
    cb.set_label("stability margin max Re λ [1/s] (< 0: stable)")
    ax_map.plot([report.gamma], [1.0], marker="*", color="gold", markeredgecolor="k",
                markersize=14, linestyle="none", label="scenario")  # fmt: skip
    if s.size > 1 and s.min() > 0 and s.max() / s.min() > 20:
        ax_map.set_yscale("log")
    ax_map.set_xlabel("velocity gain γ [s]")
    ax_map.set_ylabel("weight scale (factor on every a_ij) [-]")
    kind = f"sampled at dt = {report.dt:g} s" if report.sampled else "continuous time"
    ax_map.set_title(f"formation stability ({scenario.plant}, {kind})")
    ax_map.legend(loc="upper right", fontsize="small")

    if ax_eig is not None:
        stability_eigenvalues(report, ax=ax_eig)
    fig.tight_layout()
    return fig


def stability_eigenvalues(report: StabilityReport, ax: Any = None) -> Any:
    """The eigenvalues of a :class:`~uavform.StabilityReport` in the complex plane
    (symlog real axis; rigid-motion ones as crosses, the others blue if stable, red if
    not) with the verdict and margin as title. Returns the figure."""
    from ..stability import StabilityReport

    if not isinstance(report, StabilityReport):
        raise TypeError(f"report: expected uavform.StabilityReport, got {type(report).__name__}")
    if ax is None:
        fig, ax_eig = _pyplot().subplots(figsize=(6, 4.8))
    else:
        ax_eig, fig = ax, ax.figure
    ev = report.eigenvalues
    rigid = ev[: report.rigid_motion_eigenvalues.size]
    rest = ev[report.rigid_motion_eigenvalues.size :]
    colour = np.where(rest.real < 0, "tab:blue", "tab:red")
    ax_eig.scatter(rest.real, rest.imag, s=12, c=colour, label="eigenvalues")
    ax_eig.scatter(rigid.real, rigid.imag, s=60, marker="x", color="k",
                   label=f"rigid motion ({rigid.size} at 0)")  # fmt: skip
    ax_eig.axvline(0.0, color="k", lw=0.8)
    ax_eig.set_xscale("symlog", linthresh=0.05)
    right = max(0.05, 1.5 * float(ev.real.max())) if ev.size else 0.05
    left = 1.5 * float(ev.real.min()) if ev.size and ev.real.min() < 0 else -0.05
    ax_eig.set_xlim(left, right)
    ax_eig.set_xlabel("Re λ [1/s] (symlog)")
    ax_eig.set_ylabel("Im λ [rad/s]")
    verdict = "stable" if report.stable else "not stable"
    ax_eig.set_title(f"γ = {report.gamma:g} s: {verdict}, margin {report.max_real_part:.3g} 1/s")
    ax_eig.grid(True, alpha=0.3)
    ax_eig.legend(loc="upper left", fontsize="small")
    return fig


__all__ = ["stability_eigenvalues", "stability_map"]
