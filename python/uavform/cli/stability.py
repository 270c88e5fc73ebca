"""``uavform stability``: eigen-analysis of the linearized formation (docs/stability.md).
Exit 0 stable (also marginal: stable, but slower than the run), 1 not stable, 2 bad input."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

from ..findings import check, duration_text
from ..scenario.comm import Comm
from ..stability import METHODS, RIGID_MOTION_COUNT, analyze_stability, critical_gamma
from .common import EXIT_FAILED, EXIT_OK, add_scenario, print_findings, scenario_from


def _fmt(z: complex) -> str:
    return f"{z.real:.6g}{'+' if z.imag >= 0 else '-'}{abs(z.imag):.6g}j"


def cmd_stability(args: argparse.Namespace) -> int:
    sc = scenario_from(args)
    print_findings(check(sc))
    margin_of = None
    if args.delay_margin:
        from ..delay import delay_margin

        if args.gamma is not None:
            sc.guidance.gamma = args.gamma
        # The margin is that of the ideal loop with a delay added: the scenario's own radio
        # (its delay, loss, period) is left out of the analysis, as delay_margin does.
        margin_of = delay_margin(sc, placement=args.placement)
        sc = sc.copy()
        sc.comm = Comm(placement=sc.comm.placement, extrapolate=sc.comm.extrapolate)
    rep = analyze_stability(sc, args.method, gamma=args.gamma, sampled=args.sampled)
    crit = critical_gamma(sc, args.low, args.high, sampled=args.sampled)
    lead_gain = None
    if sc.guidance.leader is not None and rep.has_spanning_tree:
        from ..stability import critical_leader_gain

        largest = float(np.max(sc.guidance.leader.weights))
        lead_gain = (critical_leader_gain(sc, sampled=args.sampled), largest)
    if args.json:
        out = rep.to_dict()
        out["verdict"] = rep.verdict
        out["time_constant"] = None if math.isinf(rep.time_constant) else rep.time_constant
        out["duration"] = rep.duration
        out["critical_gamma"] = crit
        out["critical_gamma_range"] = [args.low, args.high]
        if lead_gain is not None:
            out["critical_leader_gain"] = lead_gain[0]
        if margin_of is not None:
            mu = margin_of.laplacian_eigenvalue
            out["delay_margin"] = {
                "tau": None if math.isinf(margin_of.tau) else margin_of.tau,
                "frequency": margin_of.frequency,
                "laplacian_eigenvalue": None if mu is None else [mu.real, mu.imag],
                "placement": margin_of.placement,
                "extrapolate": margin_of.extrapolate,
            }
        print(json.dumps(out, indent=2))
    else:
        print(
            f"Scenario: {rep.n} UAVs, plant {rep.plant}, conversion {rep.conversion}, "
            f"sync {rep.sync_mode}, gamma {rep.gamma:g} s, method {rep.method}"
            + (f", sampled at dt = {rep.dt:g} s" if rep.sampled else ", continuous time")
        )
        verdict = {"stable": "stable", "marginal": "marginal", "unstable": "NOT stable"}
        print(f"verdict             {verdict[rep.verdict]}")
        print(f"reason              {rep.reason}")
        margin = "n/a" if math.isinf(rep.max_real_part) else f"{rep.max_real_part:.6g} 1/s"
        print(f"stability margin    {margin} (largest real part outside the rigid motion)")
        if rep.max_real_part < 0 and not math.isinf(rep.max_real_part):
            slow = rep.verdict == "marginal" and rep.stable
            print(
                f"time constant       {duration_text(rep.time_constant)} (1/|margin|"
                + (f"; longer than the run's {rep.duration:g} s: errors do not decay within it)"
                   if slow else ")")
            )  # fmt: skip
        if rep.critical_eigenvalue is not None:
            print(f"critical eigenvalue {_fmt(rep.critical_eigenvalue)}")
        cg = "none" if crit is None else f"{crit:.6g} s"
        print(f"critical gamma      {cg} (smallest stable gamma in [{args.low:g}, {args.high:g}])")
        if lead_gain is not None:
            b = "none up to 2" if lead_gain[0] is None else f"{lead_gain[0]:.6g}"
            print(f"critical leader gain {b} (largest stable pinning gain; the weights' largest is "
                  f"{lead_gain[1]:g})")  # fmt: skip
        roots = ", ".join(map(str, rep.spanning_tree_roots)) or "none (no spanning tree)"
        print(f"spanning-tree roots {roots}")
        rigid = rep.rigid_motion_eigenvalues.size
        if sc.guidance.leader is not None:
            print("rigid-motion eigenvalues: none (the virtual leader pins the formation)")
        elif rigid == RIGID_MOTION_COUNT:
            print(f"rigid-motion eigenvalues: {rigid} at 0 (translation, velocity)")
        else:  # the radio without dead reckoning: a velocity change is seen late, not rigid
            print(f"rigid-motion eigenvalues: {rigid} at 0 (translation)")
        if rep.radio is not None:
            print(f"radio               {rep.radio}")
        print("Laplacian eigenvalues: " + ", ".join(_fmt(z) for z in rep.laplacian_eigenvalues))
        if margin_of is not None:
            print(margin_of.summary())
    return EXIT_OK if rep.stable else EXIT_FAILED


def register(sub: Any) -> None:
    p = sub.add_parser(
        "stability",
        help="eigen-analysis of the linearized formation (exit 0 stable, 1 not, 2 bad input)",
    )
    add_scenario(p, sync=None, noise=False, plant=None)
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--method", choices=METHODS, default="decomposed")
    p.add_argument("--gamma", type=float, help="override the scenario's gamma [s]")
    p.add_argument(
        "--sampled", action="store_true", help="analyse the sampled loop at the scenario's dt"
    )
    p.add_argument(
        "--delay-margin",
        action="store_true",
        help="also the delay margin: the smallest uniform message delay that destabilizes "
        "the ideal loop (docs/design.md); the scenario's own radio is left out",
    )
    p.add_argument(
        "--placement",
        choices=("transmitted", "all"),
        help="what the delay holds back (default: the scenario's comm.placement)",
    )
    p.add_argument("--low", type=float, default=0.0, help="critical-gamma search: low end")
    p.add_argument("--high", type=float, default=100.0, help="critical-gamma search: high end")
    p.set_defaults(func=cmd_stability)
