"""Findings of the stability analysis: a margin too small for the run, an unstable loop."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .finding import Finding, _warning, duration_text

if TYPE_CHECKING:
    from ..scenario import Scenario
    from ..stability import StabilityReport


def stability_of(scenario: Scenario) -> tuple[StabilityReport | None, str]:
    """The continuous-time stability analysis of ``scenario`` where it applies, or None and
    why not (the analysis refuses events, a leader's planned path, ...). The nonlinear plant
    is analysed through its linearization (the ``linear`` plant). A radio that is not ideal
    is left out here: analyze_stability answers it from the lifted loop over the radio,
    whose size grows with the delay over the period (seconds for a few hundred held
    messages), too much to run before every simulation."""
    from ..radio_loop import radio_setting
    from ..stability import analyze_stability

    sc = scenario
    try:
        radio = radio_setting(sc.comm, float(sc.dt))
    except (TypeError, ValueError, ZeroDivisionError) as exc:
        return None, str(exc)
    if radio is not None:
        return None, (
            f"{radio[0]}: {radio[1]}, a radio that is not ideal (its loop is analysed on "
            "request, by uavform.analyze_stability or `uavform stability`, not before every "
            "run)"
        )
    if sc.plant == "nonlinear":
        sc = scenario.copy()
        sc.plant = "linear"
    try:
        return analyze_stability(sc), ""
    except ValueError as exc:
        return None, str(exc)


def _stability_findings(sc: Scenario) -> list[Finding]:
    rep, _ = stability_of(sc)
    if rep is None or not rep.has_spanning_tree:
        return []  # not analysable (skipped), or already a no_spanning_tree finding
    tc = rep.time_constant
    if rep.verdict == "marginal":
        return [
            _warning(
                "marginal_stability",
                "topology",
                f"the formation is only marginally stable: margin {rep.max_real_part:.3g} 1/s, "
                f"a time constant of {duration_text(tc)}, longer than the run "
                f"({sc.duration:g} s), so its errors do not decay within it; add edges "
                "(shortcuts across the graph) or raise the weights, or fly longer",
            )
        ]
    if rep.verdict == "unstable":
        lam = rep.critical_laplacian_eigenvalue
        block = "" if lam is None else f" (block of Laplacian eigenvalue {lam.real:.3g})"
        return [
            _warning(
                "unstable",
                "guidance.gamma",
                f"the linearized formation is not stable: margin {rep.max_real_part:+.3g} 1/s"
                f"{block}, so the UAVs' relative motion grows; change guidance.gamma "
                "(uavform.critical_gamma gives the smallest stable one) or the topology's "
                "weights",
            )
        ]
    return []
