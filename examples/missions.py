"""The numbers of docs/missions.md: tracking a turn with and without feed-forward, the built-in
mission phase by phase on the linear and the nonlinear plant, and what the autopilot's limits
and avoidance cost.

Run: `.venv/bin/python examples/missions.py [--out docs/figures/missions]`. It replaces the
blocks between the markers in docs/missions.md and writes its figures to the output
directory. About a minute on a 2-core machine.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import matplotlib.ticker
import numpy as np
import uavform
from study_tables import ROOT, arguments, write_block
from uavform.scenario import Avoidance, Comm, Noise, Segment, Turbulence

matplotlib.use("Agg")  # this script writes PNG files; the library leaves the backend alone

DOC = ROOT / "docs" / "missions.md"
DEG = math.pi / 180.0
#: The mission's phases [s]: (name, start, end).
PHASES = [("straight, settled", 15.0, 30.0), ("climb", 30.0, 55.0), ("turn", 75.0, 135.0),
          ("shape change", 150.0, 170.0), ("line abreast", 170.0, 250.0),
          ("after U4 is lost", 250.0, 300.0)]  # fmt: skip


def turning(plant: str, feedforward: str, turn: float = 3.0) -> uavform.Scenario:
    """The mission's formation in still air with exact GPS and an ideal radio, on its slots,
    flying straight for 10 s and then turning right at `turn` deg/s for good."""
    sc = uavform.Scenario.mission()
    sc.events, sc.noise, sc.comm, sc.turbulence = [], Noise(), Comm(), Turbulence()
    sc.plant = plant
    lead = sc.guidance.leader
    assert lead is not None
    lead.feedforward = feedforward
    lead.trajectory = [Segment("straight", duration=10.0),
                       Segment("turn", rate=turn * DEG, duration=1e4)]  # fmt: skip
    v = np.asarray(lead.velocity)
    chi = math.atan2(v[1], v[0])
    c, s = math.cos(chi), math.sin(chi)
    for u, o in zip(sc.uavs, sc.formation.offsets, strict=True):
        u.position = np.asarray(lead.position) + [o[0] * c + o[1] * s, o[0] * s - o[1] * c, o[2]]
        u.airspeed, u.flight_path_angle, u.course = float(np.linalg.norm(v)), 0.0, chi
    sc.duration = 900.0
    return sc


def predicted(sc: uavform.Scenario, turn: float) -> np.ndarray:
    """The steady slot errors of docs/missions.md, "Tracking a turn" (the point mass)."""
    lead = sc.guidance.leader
    assert lead is not None
    w, V = turn * DEG, float(np.linalg.norm(lead.velocity[:2]))
    M = sc.topology.laplacian + np.diag(lead.weights)
    s = np.asarray(sc.formation.offsets)
    F = -(1j * V * w - w * w * (s[:, 0] - 1j * s[:, 1]))
    E = np.linalg.solve(M * (1 + 1j * w * sc.guidance.gamma) - w * w * np.eye(sc.n), F)
    return np.abs(E - E.mean())


def turn_table() -> str:
    rows = ["| plant | feed-forward | steady slot error per UAV [m] (U1 … U5) | predicted |",
            "|---|---|---|---|"]  # fmt: skip
    for plant in ("point_mass", "linear", "nonlinear"):
        for ff in ("none", "full"):
            sc = turning(plant, ff)
            r = uavform.simulate(sc)
            steady = r.time > 700.0
            e = r.slot_error[steady].mean(axis=0)
            pred = (", ".join(f"{x:.3g}" for x in predicted(sc, 3.0))
                    if plant == "point_mass" and ff == "none" else "0" if plant == "point_mass"
                    else "")  # fmt: skip
            status = "" if r.status == "ok" else f" ({r.status})"
            rows.append(f"| {plant} | {ff} | {', '.join(f'{x:.3g}' for x in e)}{status} | {pred} |")
    return "\n".join(rows)


def phase_row(name: str, r: uavform.SimulationResult) -> str:
    cells = []
    for _, t0, t1 in PHASES:
        k = (r.time >= t0) & (r.time < t1)
        cells.append(
            f"{np.nanmean(r.formation_error[k]):.2f} / {np.nanmax(r.formation_error[k]):.1f}"
        )
    sep = r.min_separation[r.time >= 15.0].min()
    return f"| {name} | {r.status} | " + " | ".join(cells) + f" | {sep:.2f} |"


def mission_table() -> tuple[str, dict[str, uavform.SimulationResult]]:
    head = " | ".join(p[0] for p in PHASES)
    rows = [f"| run | status | {head} | min. separation after 15 s [m] |",
            "|---|---|" + "---|" * len(PHASES) + "---|"]  # fmt: skip
    runs: dict[str, uavform.SimulationResult] = {}
    for name, change in [
        ("linear (the mission)", lambda s: None),
        ("nonlinear", lambda s: setattr(s, "plant", "nonlinear")),
        ("linear, feed-forward none", lambda s: setattr(s.guidance.leader, "feedforward", "none")),
        ("linear, no limits", lambda s: (setattr(s.guidance, "bank_max", math.inf),
                                        setattr(s.guidance, "flight_path_max", math.inf))),
        ("linear, avoidance R = 5 m, gain 5", lambda s: setattr(s, "avoidance",
                                                                Avoidance(5.0, 5.0))),
    ]:  # fmt: skip
        sc = uavform.Scenario.mission()
        change(sc)
        r = uavform.simulate(sc)
        runs[name] = r
        rows.append(phase_row(name, r))
    return "\n".join(rows), runs


def figure(runs: dict[str, uavform.SimulationResult], out: Path) -> None:
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True, layout="constrained")
    for name in ("linear (the mission)", "nonlinear", "linear, feed-forward none"):
        r = runs[name]
        axes[0].plot(r.time, r.formation_error, lw=1, label=name)
        axes[1].plot(r.time, r.min_separation, lw=1, label=name)
    for ax in axes:
        for name, t0, t1 in PHASES:
            ax.axvspan(t0, t1, color="0.9" if PHASES.index((name, t0, t1)) % 2 else "0.96",
                       zorder=0)  # fmt: skip
        ax.grid(True, alpha=0.3)
    for q, (name, t0, _) in enumerate(PHASES):  # staggered: neighbouring labels do not meet
        axes[0].text(t0 + 1, 0.97 - 0.08 * (q % 2), name, transform=axes[0].get_xaxis_transform(),
                     va="top", fontsize="x-small")  # fmt: skip
    axes[0].set_yscale("log")
    axes[0].set_yticks([1, 2, 5, 10, 20, 50])
    axes[0].yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    axes[0].yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes[0].set_ylabel("formation error [m]")
    axes[1].set_ylabel("min. separation [m]")
    axes[1].set_xlabel("time [s]")
    axes[1].legend(loc="lower right", fontsize="small")
    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / "mission_errors.png", dpi=110)
    plt.close(fig)


def main() -> None:
    args = arguments("missions")
    turn = turn_table()
    print(turn)
    write_block(DOC, "turn", turn)
    table, runs = mission_table()
    print(table)
    write_block(DOC, "mission", table)
    figure(runs, args.out)


if __name__ == "__main__":
    main()
