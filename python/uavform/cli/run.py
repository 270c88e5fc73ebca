"""``uavform run``: simulate a scenario once and print a summary."""

from __future__ import annotations

import argparse
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from ..findings import stability_of
from ..simulation import SimulationResult, simulate
from ..streaming import StreamedRun
from .air import add_air_options, describe_air
from .common import EXIT_FAILED, EXIT_OK, add_scenario, scenario_from, use_file_backend
from .network import add_network, network_summary
from .view import add_replay_options, write_replay


def mission_summary(r: SimulationResult | StreamedRun) -> list[str]:
    """The leader's plan and the closest approach of the run (docs/missions.md)."""
    lines = []
    lead = r.scenario.guidance.leader
    if lead is not None and lead.trajectory:
        kinds = ", ".join(g.kind for g in lead.trajectory)
        frame = r.scenario.formation.frame
        lines.append(f"leader              {len(lead.trajectory)} segments ({kinds}), "
                     f"feed-forward {lead.feedforward}, frame {frame}")  # fmt: skip
    if r.n >= 2 and r.min_separation.size:
        k = int(np.argmin(r.min_separation))
        i, j = (int(x) for x in r.closest_pair[k])
        lines.append(f"closest approach    {r.min_separation[k]:.2f} m, U{i + 1}–U{j + 1} at "
                     f"t = {r.time[k]:g} s")  # fmt: skip
    return lines


def _print_summary(r: SimulationResult | StreamedRun) -> None:
    """The run's summary; of a streamed run, the UAVs' last row from its last chunk."""
    sc = r.scenario
    final = r.last if isinstance(r, StreamedRun) else r
    print(
        f"Scenario: {sc.n} UAVs, plant {sc.plant}, conversion {sc.guidance.conversion}, "
        f"sync {sc.sync.mode}, position noise sigma {sc.noise.position_std:g} m, seed {r.seed}"
    )
    air = describe_air(sc)
    if air:
        print(air)
    print(f"status              {r.status}" + (f" at t = {r.diverged_at:g} s: {r.reason}"
                                                if r.status != "ok" else ""))  # fmt: skip
    st = "not settled" if r.settling_time is None else f"{r.settling_time:.2f} s"
    print(f"settling time       {st} (formation error below {sc.settle_threshold:g} m)")
    sse = "—" if r.steady_state_error is None else f"{r.steady_state_error:.4f} m"
    print(f"steady-state error  {sse} (RMS over the last quarter)")
    print(f"final formation err {r.formation_error[-1]:.4f} m at t = {r.time[-1]:g} s")
    rep, why = stability_of(sc)
    why = re.split(r" by the analysis|, which|: its|; ", why)[0]  # its first clause
    print(f"stability           {rep.summary() if rep is not None else 'not analysed: ' + why}")
    for line in network_summary(final):  # the per-link counts are the whole run's
        print(line)
    for line in mission_summary(r):
        print(line)
    print(
        f"{'UAV':>4} {'V [m/s]':>9} {'gamma [deg]':>12} {'course [deg]':>13} {'slot err [m]':>13}"
    )
    for i in range(r.n):
        print(
            f"{'U' + str(i + 1):>4} {final.airspeed[-1, i]:9.3f} "
            f"{math.degrees(final.flight_path_angle[-1, i]):12.3f} "
            f"{math.degrees(final.course[-1, i]):13.3f} {final.slot_error[-1, i]:13.4f}"
        )


def cmd_run(args: argparse.Namespace) -> int:
    sc = scenario_from(args)
    # Its findings go to stderr (common.findings_on_stderr). With --out the run streams to
    # the file (memory: one chunk); the figures and the replay then read it back.
    r: SimulationResult | StreamedRun
    if args.out:
        r = simulate(sc, seed=args.seed, out=Path(args.out))
    else:
        r = simulate(sc, seed=args.seed)
    _print_summary(r)
    if isinstance(r, StreamedRun):
        chunks = f"{r.chunks} chunk{'s' if r.chunks != 1 else ''}"
        print(f"results streamed to {r.path} ({r.records} records, {chunks})")
        if not (args.html or args.plots):
            return EXIT_OK if r.status == "ok" else EXIT_FAILED
        r = r.load()
    if args.html:
        write_replay(r, args)
    if args.plots:
        use_file_backend()
        from ..plots import save_simulation_figures

        d = Path(args.plots)
        paths = save_simulation_figures(r, d)  # every plot_simulation kind
        print(f"figures written to {d}/ ({', '.join(p.name for p in paths)})")
    return EXIT_OK if r.status == "ok" else EXIT_FAILED


def register(sub: Any) -> None:
    p = sub.add_parser("run", help="simulate a formation scenario and print a summary")
    add_scenario(p)
    add_network(p)
    add_air_options(p)
    p.add_argument("--seed", type=int, default=0, help="noise seed")
    add_replay_options(p)
    p.add_argument(
        "--out", metavar="FILE.nc", help="stream the results to a netCDF file as the run goes"
    )
    p.add_argument("--plots", metavar="DIR", help="write every figure of the run here (PNG)")
    p.set_defaults(func=cmd_run)
