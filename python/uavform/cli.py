"""Command line: ``uavform <subcommand>``. Exit codes: 0 ok, 1 failed run, 2 bad input."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from .airframe import Airframe
from .flight import fly_open_loop, linearize, trim
from .scenario import Scenario
from .simulation import SimulationResult, simulate


def _load_airframe(spec: str) -> Airframe:
    if spec == "paper_uav":
        return Airframe.paper_uav()
    return Airframe.from_toml(spec)


def cmd_airframe(args: argparse.Namespace) -> int:
    af = _load_airframe(args.airframe)
    print(f"Airframe {af.name}: mass {af.mass:g} kg, span {af.b:g} m, wing area {af.S:g} m^2")
    print(f"Trim, straight level flight at {args.altitude:g} m:")
    header = f"{'V [m/s]':>8} {'alpha [deg]':>12} {'theta [deg]':>12} {'elevator [deg]':>15} "
    header += f"{'throttle':>9} {'residual':>9}"
    print(header)
    for v in args.speeds:
        t = trim(af, v, args.altitude)
        print(
            f"{v:8.1f} {math.degrees(t.alpha):12.4f} {math.degrees(t.theta):12.4f} "
            f"{math.degrees(t.elevator):15.4f} {t.throttle:9.4f} {t.residual:9.1e}"
        )
    t = trim(af, args.modes_at, args.altitude)
    lin = linearize(af, t)
    print(
        f"\nModes at {args.modes_at:g} m/s (lon/lat cross-coupling {lin.max_cross_coupling:.1e}):"
    )
    print(f"{'channel':>8} {'mode':>14} {'eigenvalue':>22} {'freq [rad/s]':>13} {'damping':>8}")
    for ch in ("lon", "lat"):
        for m in lin.modes(ch):
            lam = m.eigenvalue
            ev = f"{lam.real:9.4f} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):7.4f}j"
            print(f"{ch:>8} {m.name:>14} {ev:>22} {m.frequency:13.4f} {m.damping:8.4f}")
    if args.plots:
        out = Path(args.plots)
        out.mkdir(parents=True, exist_ok=True)
        from .plots import open_loop_response

        amp = math.radians(1.0)

        def doublet(time: float) -> float:
            return amp if time < 0.5 else (-amp if time < 1.0 else 0.0)

        elev = fly_open_loop(af, t, 20.0, 0.01, lambda s: [doublet(s), 0.0, 0.0, 0.0])
        ail = fly_open_loop(af, t, 20.0, 0.01, lambda s: [0.0, doublet(s), 0.0, 0.0])
        fig = open_loop_response(
            {"1° elevator doublet": elev},
            ("airspeed", "alpha", "pitch", "q"),
            title=f"{af.name}: open-loop elevator doublet at {args.modes_at:g} m/s",
        )
        fig.savefig(out / "open_loop_elevator_doublet.png", dpi=120)
        fig = open_loop_response(
            {"1° aileron doublet": ail},
            ("beta", "roll", "p", "r"),
            title=f"{af.name}: open-loop aileron doublet at {args.modes_at:g} m/s",
        )
        fig.savefig(out / "open_loop_aileron_doublet.png", dpi=120)
        print(f"\nFigures written to {out}/")
    return 0


def _load_scenario(spec: str) -> Scenario:
    if spec == "paper":
        return Scenario.paper()
    return Scenario.from_toml(spec)


def _print_summary(r: SimulationResult) -> None:
    sc = r.scenario
    print(
        f"Scenario: {sc.n} UAVs, plant {sc.plant}, conversion {sc.guidance.conversion}, "
        f"sync {sc.sync.mode}, position noise sigma {sc.noise.position_std:g} m, seed {r.seed}"
    )
    print(f"status              {r.status}" + (f" at t = {r.diverged_at:g} s: {r.reason}"
                                                if r.status != "ok" else ""))  # fmt: skip
    st = "not settled" if r.settling_time is None else f"{r.settling_time:.2f} s"
    print(f"settling time       {st} (formation error below {sc.settle_threshold:g} m)")
    print(f"steady-state error  {r.steady_state_error:.4f} m (RMS over the last quarter)")
    print(f"final formation err {r.formation_error[-1]:.4f} m at t = {r.time[-1]:g} s")
    print(
        f"{'UAV':>4} {'V [m/s]':>9} {'gamma [deg]':>12} {'course [deg]':>13} {'slot err [m]':>13}"
    )
    for i in range(r.n):
        print(
            f"{'U' + str(i + 1):>4} {r.airspeed[-1, i]:9.3f} "
            f"{math.degrees(r.flight_path_angle[-1, i]):12.3f} "
            f"{math.degrees(r.course[-1, i]):13.3f} {r.slot_error[-1, i]:13.4f}"
        )


def cmd_run(args: argparse.Namespace) -> int:
    sc = _load_scenario(args.scenario)
    if args.sync is not None:
        sc.sync.mode = args.sync
    if args.noise is not None:
        sc.noise.position_std = args.noise
    if args.plant is not None:
        sc.plant = args.plant
    r = simulate(sc, seed=args.seed)
    _print_summary(r)
    if args.out:
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        r.to_netcdf(out)
        print(f"results written to {out}")
    if args.plots:
        from .plots import formation_error, trajectory_3d

        d = Path(args.plots)
        d.mkdir(parents=True, exist_ok=True)
        trajectory_3d(r).savefig(d / "trajectory_3d.png", dpi=120)
        formation_error(r, threshold=sc.settle_threshold).savefig(
            d / "formation_error.png", dpi=120
        )
        print(f"figures written to {d}/ (trajectory_3d.png, formation_error.png)")
    return 0 if r.status == "ok" else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="uavform", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("airframe", help="trim table and linear modes of an airframe")
    p.add_argument("airframe", nargs="?", default="paper_uav", help="paper_uav or a TOML file")
    p.add_argument("--altitude", type=float, default=500.0, help="trim altitude [m]")
    p.add_argument("--speeds", type=float, nargs="+", default=[32.0, 38.0, 46.0])
    p.add_argument("--modes-at", type=float, default=38.0, help="airspeed of the mode table")
    p.add_argument("--plots", metavar="DIR", help="write open-loop doublet figures here")
    p.set_defaults(func=cmd_airframe)

    p = sub.add_parser("run", help="simulate a formation scenario and print a summary")
    p.add_argument("scenario", nargs="?", default="paper", help="paper or a scenario TOML file")
    p.add_argument("--seed", type=int, default=0, help="noise seed")
    p.add_argument("--sync", choices=["off", "estimator", "acceleration"])
    p.add_argument("--noise", type=float, metavar="SIGMA", help="position noise sigma [m]")
    p.add_argument("--plant", choices=["linear", "nonlinear", "point_mass"])
    p.add_argument("--out", metavar="FILE.nc", help="write the results as netCDF")
    p.add_argument("--plots", metavar="DIR", help="write trajectory and error figures here")
    p.set_defaults(func=cmd_run)

    from .covariance import add_covariance_command
    from .montecarlo import add_montecarlo_commands
    from .stability import add_stability_command

    add_stability_command(sub)
    add_covariance_command(sub)
    add_montecarlo_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except ValueError as exc:  # bad input, including TrimError and ConfigError
        print(f"uavform: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
