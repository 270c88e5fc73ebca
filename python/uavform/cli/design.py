"""``uavform design``: the design map over γ × weight scale (docs/design.md, "The design
map"). Exit 0 ok (a design meets the constraints), 1 none does, 2 bad input."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

from ..design import VARIABLES, design_map, parse_range
from ..findings import check
from .common import EXIT_FAILED, EXIT_OK, add_scenario, print_findings, scenario_from


def _num(v: float) -> Any:
    return None if not math.isfinite(v) else float(v)


def cmd_design(args: argparse.Namespace) -> int:
    sc = scenario_from(args)
    print_findings(check(sc))
    g = parse_range(args.gamma, "--gamma")
    w = parse_range(args.weight_scale, "--weight-scale")
    b = None if args.leader_gain is None else parse_range(args.leader_gain, "--leader-gain")
    dm = design_map(sc, g, w, b, delay=not args.no_delay)
    cons = {
        "max_error": args.max_error,
        "min_delay_margin": args.min_delay_margin,
        "min_margin": args.min_margin,
    }
    try:
        best: dict[str, float] | None = dm.best(**cons)
    except ValueError:
        best = None
    if args.plot:
        dm.plot(**cons, path=args.plot)
    ds = dm.dataset
    if args.json:
        grid = []
        for idx in np.ndindex(*[ds.sizes[d] for d in ds["margin"].dims]):
            at = dict(zip(ds["margin"].dims, idx, strict=True))
            pt = ds.isel(at)
            row = {d: float(pt[d]) for d in at}
            row.update({v: _num(float(pt[v])) for v in VARIABLES})
            grid.append(row)
        out = {"grid": grid, "best": best and {k: _num(v) for k, v in best.items()},
               "constraints": cons}  # fmt: skip
        print(json.dumps(out, indent=2))
        return EXIT_OK if best is not None else EXIT_FAILED
    print(f"Design map of {sc.n} UAVs, plant {sc.plant}, noise {sc.noise.model}, "
          f"placement {sc.comm.placement}: {ds.sizes['gamma']} gamma x "
          f"{ds.sizes['weight_scale']} weight scales")  # fmt: skip
    head = f"{'gamma':>7} {'scale':>7} " + (f"{'b':>6} " if b is not None else "")
    print(head + f"{'margin':>9} {'tau_c [s]':>9} {'delay [s]':>9} {'ms rad':>9} "
          f"{'E [m]':>8} {'slot [m]':>8}")  # fmt: skip
    for idx in np.ndindex(*[ds.sizes[d] for d in ds["margin"].dims]):
        at = dict(zip(ds["margin"].dims, idx, strict=True))
        pt = ds.isel(at)
        lead = f"{float(pt['leader_gain']):6.3g} " if b is not None else ""
        print(
            f"{float(pt['gamma']):7.3g} {float(pt['weight_scale']):7.3g} {lead}"
            f"{float(pt['margin']):9.4f} {float(pt['time_constant']):9.3g} "
            f"{float(pt['delay_margin']):9.4g} {float(pt['ms_radius']):9.6f} "
            f"{float(pt['formation_error']):8.4g} {float(pt['slot_error']):8.4g}"
        )
    if best is None:
        print("no design on the grid meets the constraints")
        return EXIT_FAILED
    lead = f", leader gain {best['leader_gain']:.4g}" if "leader_gain" in best else ""
    print(
        f"best: gamma {best['gamma']:.4g}, weight scale {best['weight_scale']:.4g}{lead}: "
        f"formation error {best['formation_error']:.4g} m, delay margin "
        f"{best['delay_margin']:.4g} s, margin {best['margin']:.4g} 1/s"
    )
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser(
        "design",
        help="design map over gamma x weight scale: margins and expected errors "
        "(exit 0 a design meets the constraints, 1 none does, 2 bad input)",
    )
    add_scenario(p, sync=("off", "estimator"), plant=("linear", "point_mass"))
    p.add_argument("--gamma", required=True, metavar="A:B:N", help="guidance gains gamma")
    p.add_argument("--weight-scale", required=True, metavar="A:B:N",
                   help="scales of every topology weight")  # fmt: skip
    p.add_argument("--leader-gain", metavar="A:B:N", help="the virtual leader's pinning gains")
    p.add_argument("--max-error", type=float, metavar="M", help="constraint: formation error [m]")
    p.add_argument("--min-delay-margin", type=float, metavar="S",
                   help="constraint: delay margin [s]")  # fmt: skip
    p.add_argument("--min-margin", type=float, metavar="R",
                   help="constraint: decay rate -margin [1/s]")  # fmt: skip
    p.add_argument("--no-delay", action="store_true", help="leave the delay margin out")
    p.add_argument("--plot", metavar="PNG", help="write the maps to this file")
    p.add_argument("--json", action="store_true", help="print the grid and the pick as JSON")
    p.set_defaults(func=cmd_design)
