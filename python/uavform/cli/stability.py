"""``uavform stability``: eigen-analysis of the linearized formation (docs/stability.md).
Exit 0 stable (also marginal: stable, but slower than the run), 1 not stable, 2 bad input."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from ..findings import check, duration_text
from ..stability import METHODS, RIGID_MOTION_COUNT, analyze_stability, critical_gamma
from .common import EXIT_FAILED, EXIT_OK, add_scenario, print_findings, scenario_from


def _fmt(z: complex) -> str:
    return f"{z.real:.6g}{'+' if z.imag >= 0 else '-'}{abs(z.imag):.6g}j"


def cmd_stability(args: argparse.Namespace) -> int:
    sc = scenario_from(args)
    print_findings(check(sc))
    rep = analyze_stability(sc, args.method, gamma=args.gamma, sampled=args.sampled)
    crit = critical_gamma(sc, args.low, args.high, sampled=args.sampled)
    if args.json:
        out = rep.to_dict()
        out["verdict"] = rep.verdict
        out["time_constant"] = None if math.isinf(rep.time_constant) else rep.time_constant
        out["duration"] = rep.duration
        out["critical_gamma"] = crit
        out["critical_gamma_range"] = [args.low, args.high]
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
        roots = ", ".join(map(str, rep.spanning_tree_roots)) or "none (no spanning tree)"
        print(f"spanning-tree roots {roots}")
        print(f"rigid-motion eigenvalues: {RIGID_MOTION_COUNT} at 0 (translation, velocity)")
        print("Laplacian eigenvalues: " + ", ".join(_fmt(z) for z in rep.laplacian_eigenvalues))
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
    p.add_argument("--low", type=float, default=0.0, help="critical-gamma search: low end")
    p.add_argument("--high", type=float, default=100.0, help="critical-gamma search: high end")
    p.set_defaults(func=cmd_stability)
