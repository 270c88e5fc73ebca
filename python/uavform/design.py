"""The design map: the guidance gain γ and the coupling's weight scale (and a virtual leader's
pinning gain) against what a design survives and how precisely it flies, all from the
linearized, sampled loop before a single run (docs/design.md, "The design map").

At each grid point the scenario is copied with ``guidance.gamma = γ``, every weight of the
topology multiplied by the scale (the Monte Carlo override ``topology.weight_scale``) and, when
given, every non-zero leader weight set to the leader gain; then

* ``margin`` [1/s]: the sampled loop's stability margin (:func:`analyze_stability`,
  ``sampled=True``; the radio's delay and period analysed as the simulator runs them) and
  ``time_constant`` = −1/margin [s] (inf when not stable);
* ``delay_margin`` [s]: :func:`delay_margin` with the scenario's placement and dead reckoning;
* ``ms_radius``: the mean-square spectral radius per step under the scenario's packet loss
  (:func:`mean_square_stability`; without loss the sampled loop's radius squared);
* ``formation_error`` and ``slot_error`` [m]: the expected steady-state formation error (the
  metric a Monte Carlo study's ``steady_state_error`` estimates) and the RMS slot error over
  the UAVs under the scenario's noise model — white, Gauss–Markov or with a common part — and
  its loss (:func:`noise_covariance`).

A quantity that does not exist at a point (no steady state, not stable) is NaN there. Where
the covariance does not analyse the scenario (turbulence, a disturbance of the air rather than
a measurement noise, which needs a study) the errors are NaN and the dataset's
``errors_not_analysed`` holds the covariance's reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._extras import require
from .covariance import NotStableError, _lossy, noise_covariance
from .delay import delay_margin
from .errors import ConfigError
from .loss import mean_square_stability
from .montecarlo.overrides import WEIGHT_SCALE, apply_overrides
from .scenario import Scenario
from .stability import analyze_stability

FloatArray = NDArray[np.float64]

#: The variables of the map, with their units.
VARIABLES: dict[str, str] = {
    "stable": "",
    "margin": "1/s",
    "time_constant": "s",
    "delay_margin": "s",
    "ms_radius": "per step",
    "formation_error": "m",
    "slot_error": "m",
}


def _axis(values: Any, name: str, positive: bool) -> FloatArray:
    a = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name}: expected a non-empty list of numbers")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: every value must be finite")
    if positive and not np.all(a > 0.0):
        raise ValueError(f"{name}: every value must be > 0")
    if np.unique(a).size != a.size:
        raise ValueError(f"{name}: the values must be distinct")
    return a


def _point(sc: Scenario, with_delay: bool) -> tuple[dict[str, float], str | None]:
    """The map's values at one design (NaN where a value does not exist), and why the
    covariance does not analyse the scenario's errors (its refusal, naming the field: e.g.
    turbulence, which is not a measurement noise), or None."""
    nan = math.nan
    out = dict.fromkeys(VARIABLES, nan)
    ideal = sc
    if _lossy(sc):  # the margin and the delay margin are those of the loop without loss
        ideal = sc.copy()
        ideal.comm.loss = 0.0
    rep = analyze_stability(ideal, sampled=True)
    out["stable"] = float(rep.stable)
    out["margin"] = rep.max_real_part
    out["time_constant"] = -1.0 / rep.max_real_part if rep.stable else math.inf
    if with_delay and rep.stable:
        try:
            out["delay_margin"] = delay_margin(ideal).tau
        except NotStableError:
            pass
    if _lossy(sc):
        out["ms_radius"] = mean_square_stability(sc).spectral_radius
    else:
        out["ms_radius"] = math.exp(2.0 * rep.max_real_part * sc.dt)
    if out["ms_radius"] < 1.0 and rep.stable:
        try:
            P = noise_covariance(sc)
        except NotStableError:
            return out, None
        except ConfigError as exc:
            return out, str(exc)
        out["formation_error"] = P.formation_error
        out["slot_error"] = float(np.sqrt(np.mean(P.slot_error**2)))
    return out, None


class DesignMap:
    """:func:`design_map`'s result: ``dataset``, an ``xarray.Dataset`` over ``gamma`` ×
    ``weight_scale`` (× ``leader_gain``) with the variables of :data:`VARIABLES`; the
    scenario's own design (its γ, weight scale 1, its leader weights) in ``paper``;
    :meth:`best` picks a design under constraints, :meth:`plot` draws the maps."""

    def __init__(self, dataset: Any, scenario: Scenario, paper: dict[str, float]) -> None:
        self.dataset = dataset
        self.scenario = scenario
        self.paper = paper

    def __getitem__(self, key: str) -> Any:
        return self.dataset[key]

    def __repr__(self) -> str:
        dims = " × ".join(f"{k} ({v})" for k, v in self.dataset.sizes.items())
        return f"<DesignMap over {dims}>"

    def feasible(
        self,
        max_error: float | None = None,
        min_delay_margin: float | None = None,
        min_margin: float | None = None,
    ) -> Any:
        """The boolean DataArray of the stable grid points that meet the constraints:
        ``formation_error ≤ max_error`` [m], ``delay_margin ≥ min_delay_margin`` [s],
        ``−margin ≥ min_margin`` [1/s] (a decay at least that fast); None: not constrained."""
        ds = self.dataset
        ok = ds["stable"] > 0.5
        ok = ok & (ds["ms_radius"] < 1.0)
        if max_error is not None:
            ok = ok & (ds["formation_error"] <= float(max_error))
        if min_delay_margin is not None:
            ok = ok & (ds["delay_margin"] >= float(min_delay_margin))
        if min_margin is not None:
            ok = ok & (-ds["margin"] >= float(min_margin))
        return ok

    def best(
        self,
        max_error: float | None = None,
        min_delay_margin: float | None = None,
        min_margin: float | None = None,
        objective: str = "formation_error",
    ) -> dict[str, float]:
        """The grid point with the smallest ``objective`` (``"formation_error"``,
        ``"slot_error"``, or ``"delay_margin"`` and ``"time_constant"``'s opposite:
        ``"-delay_margin"`` picks the largest delay margin) among those that meet the
        constraints (:meth:`feasible`); its coordinates and every variable. ValueError when
        none does."""
        sign = -1.0 if objective.startswith("-") else 1.0
        key = objective.lstrip("-")
        if key not in VARIABLES or key == "stable":
            raise ValueError(f"objective: expected one of the map's variables, got {objective!r}")
        ok = self.feasible(max_error, min_delay_margin, min_margin)
        score = (sign * self.dataset[key]).where(ok)
        if not bool(np.isfinite(score.values).any()):
            raise ValueError(
                "no design on the grid meets the constraints (max_error="
                f"{max_error}, min_delay_margin={min_delay_margin}, min_margin={min_margin})"
            )
        flat = int(np.nanargmin(np.where(np.isfinite(score.values), score.values, np.nan)))
        idx = np.unravel_index(flat, score.shape)
        at = {d: int(i) for d, i in zip(score.dims, idx, strict=True)}
        point = self.dataset.isel(at)
        out = {d: float(point[d]) for d in score.dims}
        out.update({v: float(point[v]) for v in VARIABLES})
        return out

    def plot(
        self,
        max_error: float | None = None,
        min_delay_margin: float | None = None,
        min_margin: float | None = None,
        leader_gain: float | None = None,
        path: str | None = None,
    ) -> Any:
        """The maps over (γ, weight scale): the formation error, the delay margin, the time
        constant and the mean-square radius, with the constraints' boundaries (contours),
        the scenario's own design (a star) and :meth:`best`'s pick under the constraints
        (a circle). With a leader-gain axis, the slice at ``leader_gain`` (default: the
        first). Returns the matplotlib figure; ``path`` writes it."""
        from .plots._pyplot import pyplot

        plt = pyplot()
        ds = self.dataset
        if "leader_gain" in ds.dims:
            b = float(ds["leader_gain"][0]) if leader_gain is None else float(leader_gain)
            ds = ds.sel(leader_gain=b, method="nearest")
        g, w = ds["gamma"].values, ds["weight_scale"].values
        panels = [
            ("formation_error", "expected formation error [m]", "viridis_r", True),
            ("delay_margin", "delay margin [s]", "magma", False),
            ("time_constant", "time constant [s]", "cividis_r", True),
            ("ms_radius", "mean-square radius per step", "coolwarm", False),
        ]
        fig, axes = plt.subplots(2, 2, figsize=(11, 9), layout="constrained")
        try:
            pick = self.best(max_error, min_delay_margin, min_margin)
        except ValueError:
            pick = None
        for ax, (var, label, cmap, log) in zip(axes.ravel(), panels, strict=True):
            z = np.asarray(ds[var].values, dtype=float).T  # rows: weight scale
            z = np.where(np.isfinite(z), z, np.nan)
            from matplotlib.colors import LogNorm, TwoSlopeNorm

            norm: Any = None
            extend = "neither"
            finite = z[np.isfinite(z)]
            if log and finite.size and finite.min() > 0.0:
                # The interesting range: from the best value to four times it (beyond is
                # the colour of the end, the colour bar's arrow).
                top = min(float(finite.max()), 4.0 * float(finite.min()))
                norm = LogNorm(vmin=float(finite.min()), vmax=max(top, 1.001 * finite.min()))
                extend = "max" if finite.max() > top else "neither"
            elif var == "ms_radius" and finite.size and finite.min() < 1.0 < finite.max():
                norm = TwoSlopeNorm(vcenter=1.0)  # blue: mean-square stable, red: not
            mesh = ax.pcolormesh(g, w, z, shading="nearest", cmap=cmap, norm=norm)
            cb = fig.colorbar(mesh, ax=ax, label=label, extend=extend)
            if isinstance(norm, LogNorm):
                from matplotlib.ticker import FormatStrFormatter

                cb.ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
                cb.ax.yaxis.set_minor_formatter(FormatStrFormatter("%.3g"))
            self._boundaries(ax, ds, max_error, min_delay_margin, min_margin)
            ax.plot(self.paper["gamma"], self.paper["weight_scale"], marker="*", ms=16,
                    color="white", mec="black", ls="none", label="scenario's design")  # fmt: skip
            if pick is not None:
                ax.plot(pick["gamma"], pick["weight_scale"], marker="o", ms=11, mfc="none",
                        mec="red", mew=2.5, ls="none", label="best under constraints")  # fmt: skip
            ax.set_xlabel("guidance gain γ")
            ax.set_ylabel("weight scale")
            if w.size > 1 and w.max() / w.min() > 8:
                from matplotlib.ticker import FormatStrFormatter, NullFormatter

                ax.set_yscale("log")
                ax.set_yticks(w)
                ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
                ax.yaxis.set_minor_formatter(NullFormatter())
            ax.set_title(label)
        from matplotlib.lines import Line2D

        handles, _ = axes[0, 0].get_legend_handles_labels()
        for color, name, on in (("black", "stability boundary", True),
                                ("red", f"max error {max_error} m", max_error is not None),
                                ("orange", f"min delay margin {min_delay_margin} s",
                                 min_delay_margin is not None),
                                ("cyan", f"min decay rate {min_margin} 1/s",
                                 min_margin is not None)):  # fmt: skip
            if on:
                handles.append(Line2D([], [], color=color, lw=1.8, label=name))
        fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=9)
        if path is not None:
            fig.savefig(path, dpi=110)
        return fig

    @staticmethod
    def _boundaries(
        ax: Any,
        ds: Any,
        max_error: float | None,
        min_delay_margin: float | None,
        min_margin: float | None,
    ) -> None:
        g, w = ds["gamma"].values, ds["weight_scale"].values
        if g.size < 2 or w.size < 2:
            return
        lines = [
            ("stable", 0.5, "black", "stability"),
            ("formation_error", max_error, "red", "max error"),
            ("delay_margin", min_delay_margin, "orange", "min delay margin"),
        ]
        if min_margin is not None:
            lines.append(("margin", -float(min_margin), "cyan", "min margin"))
        for var, level, color, _name in lines:
            if level is None:
                continue
            z = np.asarray(ds[var].values, dtype=float).T
            if var != "stable":
                z = np.where(np.isfinite(z), z, np.nanmax(np.where(np.isfinite(z), z, 0)) * 10)
            if np.nanmin(z) < float(level) < np.nanmax(z):
                ax.contour(g, w, z, levels=[float(level)], colors=color, linewidths=1.8,
                           linestyles="solid")  # fmt: skip


def design_map(
    scenario: Scenario,
    gamma: Sequence[float] | FloatArray,
    weight_scale: Sequence[float] | FloatArray,
    leader_gain: Sequence[float] | FloatArray | None = None,
    *,
    delay: bool = True,
    **fields: Any,
) -> DesignMap:
    """The design map of ``scenario`` over ``gamma`` × ``weight_scale`` (× ``leader_gain``)
    (docs/design.md, "The design map"). ``fields``: overrides applied to every point first,
    as in a Monte Carlo variant, with ``__`` for the dots (``noise__model="gauss_markov"``).
    ``delay=False`` leaves the delay margin out (NaN; the costliest column with dead
    reckoning). Returns a :class:`DesignMap` (its ``dataset`` an ``xarray.Dataset``)."""
    xr = require("xarray", "io", "the design map needs xarray")
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario: expected uavform.Scenario, got {type(scenario).__name__}")
    g = _axis(gamma, "gamma", positive=False)
    w = _axis(weight_scale, "weight_scale", positive=True)
    b = None if leader_gain is None else _axis(leader_gain, "leader_gain", positive=True)
    base = scenario
    if fields:
        base = apply_overrides(scenario, {k.replace("__", "."): v for k, v in fields.items()})
    if b is not None and base.guidance.leader is None:
        raise ValueError("leader_gain: the scenario has no virtual leader (guidance.leader)")
    shape = (g.size, w.size) + (() if b is None else (b.size,))
    data = {v: np.full(shape, math.nan) for v in VARIABLES}
    why: str | None = None
    for idx in np.ndindex(*shape):
        over: dict[str, Any] = {"guidance.gamma": float(g[idx[0]]), WEIGHT_SCALE: float(w[idx[1]])}
        sc = apply_overrides(base, over)
        if b is not None:
            lead = sc.guidance.leader
            assert lead is not None
            lead.weights = np.where(np.asarray(lead.weights) > 0.0, float(b[idx[2]]), 0.0)
        values, refused = _point(sc, delay)
        why = why or refused
        for key, value in values.items():
            data[key][idx] = value
    dims = ["gamma", "weight_scale"] + ([] if b is None else ["leader_gain"])
    coords: dict[str, Any] = {"gamma": g, "weight_scale": w}
    if b is not None:
        coords["leader_gain"] = b
    ds = xr.Dataset({k: (dims, v, {"units": VARIABLES[k]}) for k, v in data.items()}, coords=coords)
    ds["stable"] = ds["stable"] > 0.5
    if why is not None:
        ds.attrs["errors_not_analysed"] = why
    ds.attrs.update(
        {
            "title": "uavform design map",
            "placement": base.comm.placement,
            "extrapolate": int(bool(base.comm.extrapolate)),
            "loss": float(base.comm.loss) if _lossy(base) else 0.0,
            "noise_model": base.noise.model,
            "plant": base.plant,
        }
    )
    paper = {"gamma": float(base.guidance.gamma), "weight_scale": 1.0}
    return DesignMap(ds, base, paper)


def parse_range(text: str, name: str) -> FloatArray:
    """``A:B:N`` (N values from A to B, evenly spaced) or a comma-separated list."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            if int(n) < 1:
                raise ValueError
            return np.linspace(float(a), float(b), int(n))
        return np.array([float(x) for x in text.split(",")])
    except ValueError:
        raise ValueError(f"{name}: expected A:B:N or a list a,b,c; got {text!r}") from None


__all__ = ["VARIABLES", "DesignMap", "design_map", "parse_range"]
