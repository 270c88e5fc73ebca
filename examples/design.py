"""Design numbers before flying (docs/design.md): the delay margins of the paper formation, the
design map under a Gauss–Markov GPS error, the steady-state error against packet loss with
Monte Carlo points, the virtual leader's gain limit, and a worked design — the paper's gains
against the map's picks, flown side by side under slow GPS error and frozen turbulence.

Run: python examples/design.py [--out docs/figures/design] [--runs 100]
Prints the tables docs/design.md quotes and writes its figures (a few minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import uavform
from uavform.montecarlo.overrides import apply_overrides
from uavform.scenario import Leader

CHI = math.radians(55.3)  # the paper formation's course once it has formed
GM = {"noise.model": "gauss_markov", "noise.correlation_time": 60.0}
FROZEN = {
    "turbulence.model": "dryden",
    "turbulence.intensity": "moderate",
    "turbulence.correlation": "frozen",
}


def paper() -> uavform.Scenario:
    """The paper scenario with the library's default references (the anti-windup on), as in
    docs/conditions.md."""
    sc = uavform.Scenario.paper()
    sc.guidance.reference_anti_windup = True
    return sc


def in_slots(sc: uavform.Scenario, duration: float) -> uavform.Scenario:
    """`sc` started in its steady state: every UAV in its slot at the trim speed, level, on
    the formation's course, so that only the noise moves it."""
    out = sc.copy()
    out.duration = duration
    for i, u in enumerate(out.uavs):
        u.position = np.array([0.0, 0.0, 500.0]) + np.asarray(out.formation.offsets)[i]
        u.airspeed = out.trim_airspeed
        u.flight_path_angle = 0.0
        u.course = CHI
    return out


def delay_margins() -> None:
    print("## Delay margins of the paper scenario [s] (crossing frequency [rad/s])")
    print("| plant | all | transmitted, no dead reckoning | transmitted, dead reckoning |")
    print("|---|---|---|---|")
    for plant in ("linear", "point_mass"):
        cells = []
        for placement, dr in (("all", False), ("transmitted", False), ("transmitted", True)):
            sc = paper()
            sc.plant = plant
            sc.comm.extrapolate = dr
            t0 = time.perf_counter()
            d = uavform.delay_margin(sc, placement=placement)
            dt = time.perf_counter() - t0
            w = "" if d.frequency is None else f" ({d.frequency:.3f})"
            cells.append(f"{d.tau:.4g}{w}, {dt:.2f} s")
        print(f"| {plant} | " + " | ".join(cells) + " |")
    print("\nThe sampled loop with the delay in whole steps (docs/stability.md, lifted):")
    for tau in (3.86, 3.90, 3.94):
        sc = paper()
        sc.noise.position_std = 0.0
        sc.comm.delay = tau
        rep = uavform.analyze_stability(sc)
        print(f"  delay {tau:.2f} s: margin {rep.max_real_part:+.5f} 1/s ({rep.verdict})")


def design_map(out: Path) -> uavform.DesignMap:
    sc = apply_overrides(paper(), GM)
    gamma = np.linspace(2.0, 20.0, 10)
    scale = np.geomspace(0.25, 4.0, 9)
    t0 = time.perf_counter()
    dm = uavform.design_map(sc, gamma=gamma, weight_scale=scale)
    print(f"\n## The design map under Gauss–Markov GPS 60 s ({gamma.size} x {scale.size} points, "
          f"{time.perf_counter() - t0:.0f} s)")  # fmt: skip
    paper_pt = dm.dataset.sel(gamma=6.0, weight_scale=1.0, method="nearest")
    print("paper design:", {k: round(float(paper_pt[k]), 4) for k in uavform.design.VARIABLES})
    for cons in ({}, {"min_delay_margin": 2.0}, {"min_delay_margin": 2.0, "min_margin": 0.05}):
        b = dm.best(**cons)
        print(f"best {cons}: " + ", ".join(f"{k} {v:.4g}" for k, v in b.items()))
    dm.plot(min_delay_margin=2.0, min_margin=0.05, path=str(out / "design_map_gm.png"))
    plt.close("all")
    return dm


def loss_curve(out: Path, runs: int) -> None:
    sc = in_slots(paper(), 300.0)
    sc.comm.on_loss = "drop"
    ps = np.linspace(0.0, 0.9, 19)
    fe, ms, rad = [], [], []
    for p in ps:
        sc.comm.loss = float(p)
        P = uavform.noise_covariance(sc, course=CHI)
        fe.append(P.formation_error)
        ms.append(float(np.mean(P.slot_error**2)))
        rad.append(uavform.mean_square_stability(sc).spectral_radius)
    print("\n## Steady-state error against packet loss (paper formation, white GPS 1 m, drop)")
    print("| loss | E [m] | mean-square slot error [m²] | mean-square radius per step |")
    print("|---|---|---|---|")
    for p, a, b, c in zip(ps[::3], fe[::3], ms[::3], rad[::3], strict=True):
        print(f"| {p:.2f} | {a:.4f} | {b:.5f} | {c:.6f} |")
    mc_p, mc_e, mc_lo, mc_hi = [], [], [], []
    for p in (0.2, 0.5, 0.8):
        sc.comm.loss = p
        mc = uavform.monte_carlo(sc, runs=runs, seed=2026, workers=2)
        sq = np.asarray(mc.runs["steady_state_error"]) ** 2
        half = 1.96 * sq.std(ddof=1) / math.sqrt(sq.size)
        mc_p.append(p)
        mc_e.append(math.sqrt(sq.mean()))
        mc_lo.append(math.sqrt(max(sq.mean() - half, 0.0)))
        mc_hi.append(math.sqrt(sq.mean() + half))
        print(f"  Monte Carlo at loss {p}: E {mc_e[-1]:.4f} m [{mc_lo[-1]:.4f}, {mc_hi[-1]:.4f}]"
              f" ({runs} runs)")  # fmt: skip
    fig, ax = plt.subplots(figsize=(7.5, 4.8), constrained_layout=True)
    ax.plot(ps, fe, color="C0", label="analytic (second moment under loss)")
    err = [np.subtract(mc_e, mc_lo), np.subtract(mc_hi, mc_e)]
    ax.errorbar(mc_p, mc_e, yerr=err, fmt="o", color="C3", capsize=4,
                label=f"Monte Carlo, {runs} runs, 95 %")  # fmt: skip
    ax.set_xlabel("message loss probability (lost messages dropped)")
    ax.set_ylabel("expected steady-state formation error [m]")
    ax.set_title("The paper formation under white GPS error (1 m) and packet loss")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    fig.savefig(out / "loss_error.png", dpi=110)
    plt.close(fig)
    strong = paper()
    strong.topology = strong.topology.scaled(5.0)
    strong.comm.on_loss = "drop"
    print("  weights x5 (unstable without loss):", end="")
    for p in (0.0, 0.3, 0.5, 0.6, 0.7):
        strong.comm.loss = p
        print(f" {p}: {uavform.mean_square_stability(strong).spectral_radius:.5f}", end="")
    print()


def leader_limit() -> None:
    print("\n## The virtual leader's gain limit (pinning U1 only)")
    for plant in ("linear", "point_mass"):
        sc = paper()
        sc.plant = plant
        v = sc.trim_airspeed
        sc.guidance.leader = Leader([20.0, 0.0, 500.0], [v * math.cos(CHI), v * math.sin(CHI), 0.0],
                                    [0.1, 0.0, 0.0, 0.0, 0.0])  # fmt: skip
        high = 2.0 if plant == "linear" else 50.0  # the scan's range: 201 samples up to it
        b = uavform.critical_leader_gain(sc, high=high)
        bs = uavform.critical_leader_gain(sc, high=high, sampled=True)
        print(f"  {plant}: b* = {b} (continuous), {bs} (sampled at dt)")


def fly(sc: uavform.Scenario, runs: int) -> dict[str, Any]:
    mc = uavform.monte_carlo(sc, runs=runs, seed=2026, workers=2)
    e = np.asarray(mc.runs["steady_state_error"])
    e = e[np.isfinite(e)]
    half = 1.96 * e.std(ddof=1) / math.sqrt(e.size)
    st = np.asarray(mc.runs["settling_time"])
    return {"E": e.mean(), "lo": e.mean() - half, "hi": e.mean() + half,
            "settled": float(np.mean(np.isfinite(st)))}  # fmt: skip


def worked_design(dm: uavform.DesignMap, runs: int) -> None:
    print("\n## A worked design: the paper's gains against the map's picks, flown")
    print("| condition | design | γ | weight scale | delay margin [s] | time constant [s] "
          "| predicted E [m] | flown E [m] (95 %) | settled |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    pick_gm = dm.best(min_delay_margin=2.0, min_margin=0.05)
    turb = apply_overrides(paper(), FROZEN)
    tm = uavform.design_map(turb, gamma=dm.dataset["gamma"].values,
                            weight_scale=dm.dataset["weight_scale"].values)  # fmt: skip
    # Turbulence is a disturbance, not a noise the map propagates: pick the fastest design
    # that keeps the delay margin (docs/design.md).
    pick_turb = tm.best(min_delay_margin=2.0, objective="time_constant")
    gm = apply_overrides(paper(), GM)
    for name, base, m, pick in (("Gauss–Markov GPS 60 s", gm, dm, pick_gm),
                                ("moderate turbulence, frozen", turb, tm, pick_turb)):  # fmt: skip
        for label, g, s in (
            ("paper", 6.0, 1.0),
            ("map's pick", pick["gamma"], pick["weight_scale"]),
        ):
            sc = base.copy()
            sc.guidance.gamma, sc.topology = g, base.topology.scaled(s)
            pt = m.dataset.sel(gamma=g, weight_scale=s, method="nearest")
            r = fly(sc, runs)
            pred = float(pt["formation_error"])
            pred_s = "—" if not math.isfinite(pred) else f"{pred:.3f}"
            print(f"| {name} | {label} | {g:.3g} | {s:.3g} | {float(pt['delay_margin']):.3g} | "
                  f"{float(pt['time_constant']):.3g} | {pred_s} | {r['E']:.3f} "
                  f"[{r['lo']:.3f}, {r['hi']:.3f}] | {r['settled']:.0%} |")  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default="docs/figures/design", type=Path)
    ap.add_argument("--runs", default=100, type=int)
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    delay_margins()
    dm = design_map(args.out)
    loss_curve(args.out, args.runs)
    leader_limit()
    worked_design(dm, args.runs)
    print(f"\n({time.perf_counter() - t0:.0f} s in all)")


if __name__ == "__main__":
    main()
