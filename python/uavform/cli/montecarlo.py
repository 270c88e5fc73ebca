"""``uavform montecarlo`` (a noise study, prints the summary table) and ``uavform plot``
(the figures of a saved run or study: a netCDF file of ``uavform run --out`` or ``uavform
montecarlo --out``) — docs/montecarlo.md, docs/api.md."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any

from .._extras import require
from .._files import load_result
from ..montecarlo import MonteCarloResult, monte_carlo
from .air import add_air_options, describe_air
from .common import EXIT_FAILED, EXIT_OK, add_scenario, scenario_from, use_file_backend
from .network import add_network

#: ``--variants sync``: the three synchronization modes side by side.
SYNC_VARIANTS: dict[str, dict[str, Any]] = {
    "off": {"sync.mode": "off"},
    "estimator": {"sync.mode": "estimator"},
    "acceleration": {"sync.mode": "acceleration"},
}


def format_summary(mc: MonteCarloResult) -> str:
    """The per-variant table printed by ``uavform montecarlo``."""
    s = mc.summary
    lines = [
        f"{'variant':>14} {'runs':>6} {'diverged':>9} {'settled':>8} "
        f"{'settling time [s]':>24} {'steady-state error [m]':>30}"
    ]

    def ci(v: str, m: str, fmt: str) -> str:
        row = s.loc[(v, m)]
        if not row["n"]:
            return "-"
        if not math.isfinite(row["ci_low"]):
            return f"{row['mean']:{fmt}}"
        half = 0.5 * (row["ci_high"] - row["ci_low"])
        return f"{row['mean']:{fmt}} ± {half:{fmt}}"

    for v in mc.variant_names:
        nrun = int(s.loc[(v, "diverged")]["n"])
        div = s.loc[(v, "diverged")]["mean"] * nrun
        sett = s.loc[(v, "settled")]["mean"] * nrun
        lines.append(
            f"{v:>14} {nrun:6d} {div:9.0f} {sett:8.0f} {ci(v, 'settling_time', '.2f'):>24} "
            f"{ci(v, 'steady_state_error', '.4f'):>30}"
        )
    lines.append("(mean ± half-width of the 95 % confidence interval of the mean)")
    return "\n".join(lines)


def cmd_montecarlo(args: argparse.Namespace) -> int:
    sc = scenario_from(args)
    variants = SYNC_VARIANTS if args.variants == "sync" else None
    client: Any = None
    if args.scheduler:
        distributed = require("distributed", "dask", "--scheduler needs dask.distributed")
        client = distributed.Client(args.scheduler)
    try:
        mc = monte_carlo(
            sc,
            args.runs,
            seed=args.seed,
            variants=variants,
            workers=args.workers,
            executor=client,
            checkpoint=args.checkpoint,
            keep_series=args.keep_series,
            progress=not args.no_progress,
        )
    finally:
        if client is not None:
            client.close()
    print(
        f"Monte Carlo: {sc.n} UAVs, plant {sc.plant}, position noise sigma "
        f"{sc.noise.position_std:g} m, seed {mc.seed}, {mc.requested_runs} runs per variant"
        + (f" ({mc.resumed} from the checkpoint)" if mc.resumed else "")
    )
    air = describe_air(sc)
    if air:
        print(air)
    print(format_summary(mc))
    if args.out:
        mc.to_netcdf(args.out)
        print(f"results written to {args.out}")
    if not mc.complete:
        print(f"study incomplete: {mc.finished} of {len(mc.variant_names) * mc.requested_runs} "
              "runs finished", file=sys.stderr)  # fmt: skip
        return EXIT_FAILED
    return EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    """A single run's figures (every kind of ``plot_simulation``) or a study's (summary, and
    the formation error's band when the series were kept), as PNG files in ``--out``."""
    result = load_result(args.file)  # a file that is neither: ValueError, exit 2
    use_file_backend()
    from ..plots import save_monte_carlo_figures, save_simulation_figures

    if isinstance(result, MonteCarloResult):
        paths = save_monte_carlo_figures(result, args.out)
    else:
        paths = save_simulation_figures(result, args.out)
    for p in paths:
        print(f"wrote {p}")
    return EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser(
        "montecarlo", help="Monte Carlo noise study of a scenario; prints the summary table"
    )
    add_scenario(p)
    add_network(p)
    add_air_options(p)
    p.add_argument("--runs", type=int, required=True, help="noise realizations per variant")
    p.add_argument("--seed", type=int, default=0, help="study seed")
    p.add_argument("--workers", type=int, help="threads (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="dask.distributed scheduler address")
    p.add_argument("--checkpoint", metavar="PATH", help="checkpoint directory (resumable)")
    p.add_argument("--out", metavar="FILE.nc", help="write the study as netCDF")
    p.add_argument(
        "--variants", choices=["baseline", "sync"], default="baseline",
        help="baseline: the scenario as given; sync: sync off / estimator / acceleration",
    )  # fmt: skip
    p.add_argument("--keep-series", action="store_true", help="keep decimated error series")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_montecarlo)

    p = sub.add_parser("plot", help="figures of a saved run or Monte Carlo study (netCDF)")
    p.add_argument(
        "file", metavar="FILE.nc", help="written by uavform run --out or uavform montecarlo --out"
    )
    p.add_argument("--out", metavar="DIR", required=True, help="directory for the figures")
    p.set_defaults(func=cmd_plot)
