"""``uavform airframe``: the trim table and linear modes of an airframe."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from ..linearization import fly_open_loop, linearize, trim
from .common import load_airframe, use_file_backend


def cmd_airframe(args: argparse.Namespace) -> int:
    af = load_airframe(args.airframe)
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
        use_file_backend()
        from ..plots import open_loop_response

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


def register(sub: Any) -> None:
    p = sub.add_parser("airframe", help="trim table and linear modes of an airframe")
    p.add_argument("airframe", nargs="?", default="paper_uav", help="paper_uav or a TOML file")
    p.add_argument("--altitude", type=float, default=500.0, help="trim altitude [m]")
    p.add_argument("--speeds", type=float, nargs="+", default=[32.0, 38.0, 46.0])
    p.add_argument("--modes-at", type=float, default=38.0, help="airspeed of the mode table")
    p.add_argument("--plots", metavar="DIR", help="write open-loop doublet figures here")
    p.set_defaults(func=cmd_airframe)
