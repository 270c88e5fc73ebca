"""``uavform covariance``: the analytic steady-state slot-error covariance under noise
(docs/synchronization.md). Exit 0 ok, 1 no steady state, 2 bad input."""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

import numpy as np

from ..covariance import METHODS, noise_covariance
from ..findings import check
from .common import EXIT_OK, add_scenario, print_findings, scenario_from


def cmd_covariance(args: argparse.Namespace) -> int:
    sc = scenario_from(args)
    print_findings(check(sc))
    if args.loss is not None:  # a lost message is left out (the loop under loss analysed)
        sc.comm.loss, sc.comm.on_loss = float(args.loss), "drop"
    course = None if args.course is None else math.radians(args.course)
    P = noise_covariance(sc, course=course, method=args.method)
    rms = P.slot_error
    fe, fe_se = P.formation_error, P.formation_error_stderr
    if args.json:
        out = {
            "covariance": np.asarray(P).tolist(),
            "rms_slot_error": rms.tolist(),
            "formation_error": fe,
            "formation_error_stderr": fe_se,
            "loss": P.loss,
        }
        print(json.dumps(out, indent=2))
        return EXIT_OK
    print(
        f"Scenario: {sc.n} UAVs, plant {sc.plant}, sync {sc.sync.mode}, position noise sigma "
        f"{sc.noise.position_std:g} m, velocity noise sigma {sc.noise.velocity_std:g} m/s"
    )
    how = (
        f"second moment under Bernoulli loss {P.loss:g}, lost messages dropped"
        if P.loss > 0
        else "discrete Lyapunov"
    )
    print(f"Steady-state slot-error covariance ({how}, sampled linearized loop)")
    print(f"{'UAV':>4} {'RMS [m]':>9} {'std x':>8} {'std y':>8} {'std z':>8} {'corr xy':>8}")
    for i in range(sc.n):
        sd = np.sqrt(np.diag(P[i]))
        corr = P[i, 0, 1] / (sd[0] * sd[1]) if sd[0] * sd[1] > 0 else 0.0
        print(
            f"{'U' + str(i + 1):>4} {rms[i]:9.4f} {sd[0]:8.4f} {sd[1]:8.4f} {sd[2]:8.4f} "
            f"{corr:8.3f}"
        )
    print(f"formation mean-square slot error {np.mean(rms**2):.6g} m^2")
    print(f"expected steady-state formation error {fe:.4g} m (+- {fe_se:.2g}, sampled)")
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser(
        "covariance",
        help="analytic steady-state slot-error covariance under noise "
        "(exit 0 ok, 1 no steady state, 2 bad input)",
    )
    add_scenario(p, sync=("off", "estimator"), plant=None)
    p.add_argument("--course", type=float, metavar="DEG", help="equilibrium course [deg]")
    p.add_argument("--method", choices=METHODS, default="auto")
    p.add_argument("--loss", type=float, metavar="P",
                   help="Bernoulli loss per message, lost messages dropped (comm.loss, "
                   "comm.on_loss = drop)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the covariance as JSON")
    p.set_defaults(func=cmd_covariance)
