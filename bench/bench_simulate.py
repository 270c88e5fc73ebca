"""Benchmarks of the formation simulator (not tests). Run: `make bench` or
`.venv/bin/python bench/bench_simulate.py [--out bench/results_simulate.json]`.

1. The paper scenario (5 UAVs, 200 s at dt = 0.02 s, linear plant, sigma = 1 m noise,
   estimator sync): wall time of one run of the C++ simulator (spec built once).
   The same run stepped from Python one step per call (`_core.Simulation.step(1)`): what
   the step API costs on top.
2. Per-UAV-step cost at n = 1000 UAVs in a sparse topology (ring plus chords: 4
   neighbours each), linear plant, noise and estimator sync, recording every 100 steps.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time

import numpy as np
import uavform
from uavform import _core
from uavform.scenario import Formation, UavInitial
from uavform.spec import build_spec


def best_of(fn, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def paper_run(repeat: int) -> dict:
    sc = uavform.Scenario.paper()
    sc.sync.mode = "estimator"
    spec = build_spec(sc)
    steps = round(sc.duration / sc.dt)
    t = best_of(lambda: _core.simulate(spec, 1, 0), repeat)
    return {"name": "paper_linear_noise_estimator", "uavs": sc.n, "steps": steps,
            "seconds": t, "ns_per_uav_step": t / (steps * sc.n) * 1e9}  # fmt: skip


def paper_steps(repeat: int) -> dict:
    sc = uavform.Scenario.paper()
    sc.sync.mode = "estimator"
    spec = build_spec(sc)
    steps = round(sc.duration / sc.dt)

    def stepped() -> None:
        sim = _core.Simulation(spec, 1, 0)
        while sim.step(1):
            pass

    t = best_of(stepped, repeat)
    return {"name": "paper_stepped_from_python", "uavs": sc.n, "steps": steps,
            "seconds": t, "ns_per_uav_step": t / (steps * sc.n) * 1e9}  # fmt: skip


def ring_scenario(n: int, plant: str = "linear", air: str = "still") -> uavform.Scenario:
    """A ring with chords of n UAVs (4 neighbours), recording every 100 steps; `air` "still",
    or "turbulence": a 5 m/s wind and moderate Dryden turbulence, independent per UAV (the
    wind's angles and the normals' path)."""
    sc = uavform.Scenario.paper()
    sc.sync.mode = "estimator"
    sc.plant = plant
    sc.record_every = 100
    # Rows of 10 at 10 m spacing; each UAV starts within a few metres of its slot, so that the
    # run measures flying the formation for its whole duration (it never diverges).
    rng = np.random.default_rng(0)
    chi = math.radians(55.0)
    grid = np.array([[-(k // 10) * 10.0, (k % 10) * 10.0 - 45.0, 0.0] for k in range(n)])
    slots = Formation.axes_to_ground(grid, chi)
    sc.uavs = [
        UavInitial(
            position=slots[k] + np.array([0.0, 0.0, 500.0]) + rng.normal(0.0, [2.0, 2.0, 0.5]),
            airspeed=38.0 + rng.normal(0, 0.5),
            flight_path_angle=0.0,
            course=chi + rng.normal(0, 0.02),
        )
        for k in range(n)
    ]
    sc.formation = Formation(slots)
    sc.topology = uavform.Topology.ring(n, weight=0.02, chords=[2])  # 4 neighbours
    sc.max_slot_error = 1e6
    if air == "turbulence":
        sc.wind.steady = np.array([5.0, 0.0, 0.0])
        sc.turbulence.model = "dryden"
        sc.turbulence.intensity = "moderate"
        sc.turbulence.correlation = "independent"
    return sc


def large_run(
    n: int, duration: float, repeat: int, plant: str = "linear", air: str = "still"
) -> dict:
    """ring_scenario(n, plant, air) flown for `duration` s."""
    sc = ring_scenario(n, plant, air)
    sc.duration = duration
    spec = build_spec(sc)
    steps = round(sc.duration / sc.dt)
    out = _core.simulate(spec, 1, 0)
    if out["diverged"]:
        raise RuntimeError(f"the benchmark scenario diverged: {out['reason']}")
    t = best_of(lambda: _core.simulate(spec, 1, 0), repeat)
    suffix = "" if air == "still" else f"_{air}"
    return {"name": f"ring_chords_{plant}{suffix}", "uavs": n, "steps": steps, "seconds": t,
            "ns_per_uav_step": t / (steps * n) * 1e9}  # fmt: skip


def marginal_run(n: int, duration: float, repeat: int, plant: str, air: str) -> dict:
    """The cost of a step without the run's setup: a run of `duration` less a 2-step run."""
    short = large_run(n, 0.04, repeat, plant, air)
    run = large_run(n, duration, repeat, plant, air)
    steps = run["steps"] - short["steps"]
    run["setup_seconds"] = short["seconds"]
    run["ns_per_uav_step"] = (run["seconds"] - short["seconds"]) / (steps * n) * 1e9
    return run


def front_end(n: int) -> dict:
    """Where the time of a 2-step `uavform.simulate` of an n-UAV ring goes (its front end:
    the spec, the copy, the findings; the C++ set-up; the run; the result), recording every
    step so that the formation error and the separation are searched at every sample."""
    from uavform.findings import run_findings
    from uavform.simulation import _result

    sc = uavform.Scenario.build("ring", n, topology=("ring", 2), plant="linear", duration=0.04)
    sc.record_every = 1
    parts = {}
    t0 = time.perf_counter()
    spec = build_spec(sc)
    parts["build_spec"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    copy = sc.copy()
    parts["copy"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    run_findings(sc, spec)
    parts["findings"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim = _core.Simulation(spec, 0, 0)
    parts["core_setup"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.run()
    parts["run"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    _result(sim.take_result(), copy, 0, [])
    parts["result"] = time.perf_counter() - t0
    total = sum(parts.values())
    return {"name": "ring_front_end", "uavs": n, "steps": 2, "seconds": total,
            "ns_per_uav_step": parts["run"] / (2 * n) * 1e9, "parts": parts}  # fmt: skip


def threads_run(n: int, threads: int, repeat: int) -> dict:
    """Per-UAV-step cost of an n-UAV ring (linear plant, noise, estimator, recording every 50
    steps) on `threads` threads, without the set-up: 2 s of flight less 0.04 s."""
    sc = uavform.Scenario.build("ring", n, topology=("ring", 2), plant="linear", duration=2.0)
    sc.sync.mode, sc.record_every = "estimator", 50
    spec = build_spec(sc)
    sc.duration = 0.04
    short = build_spec(sc)
    steps = round(2.0 / sc.dt) - 2
    t_long = best_of(lambda: _core.simulate(spec, 1, 0, None, threads), repeat)
    t_short = best_of(lambda: _core.simulate(short, 1, 0, None, threads), repeat)
    return {"name": f"ring_threads_{threads}", "uavs": n, "steps": steps, "seconds": t_long,
            "ns_per_uav_step": (t_long - t_short) / (steps * n) * 1e9}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="bench/results_simulate.json")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument(
        "--threads",
        action="store_true",
        help="only the rings on 1 and 2 threads (10,000 and 40,000 UAVs)",
    )
    ap.add_argument(
        "--scale",
        action="store_true",
        help="only the large rings' front end and set-up (10,000, 40,000 and 100,000 UAVs)",
    )
    ap.add_argument(
        "--numerics",
        action="store_true",
        help="only the 10,000-UAV runs that decide between libm and hand-written numerics "
        "(docs/performance.md)",
    )
    args = ap.parse_args()
    if args.threads:
        results = [threads_run(n, k, 3) for n in (10_000, 40_000) for k in (1, 2)]
    elif args.scale:
        results = [front_end(n) for n in (10_000, 40_000, 100_000)]
        for r in results:
            print(r["uavs"], {k: round(v, 3) for k, v in r["parts"].items()})
    elif args.numerics:
        results = [
            marginal_run(10_000, duration, 3, plant, air)
            for plant, duration in (("linear", 4.0), ("nonlinear", 2.0))
            for air in ("still", "turbulence")
        ]
    else:
        results = [paper_run(args.repeat), paper_steps(args.repeat), large_run(1000, 20.0, 3)]
    info = {
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "uavform": uavform.__version__,
        "results": results,
    }
    for r in results:
        print(f"{r['name']:32s} n={r['uavs']:5d} steps={r['steps']:6d} "
              f"{r['seconds'] * 1e3:9.2f} ms  {r['ns_per_uav_step']:7.1f} ns/UAV-step")  # fmt: skip
    with open(args.out, "w") as fh:
        json.dump(info, fh, indent=2)


if __name__ == "__main__":
    main()
