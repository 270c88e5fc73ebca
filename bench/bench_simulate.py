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


def large_run(n: int, duration: float, repeat: int, plant: str = "linear") -> dict:
    sc = uavform.Scenario.paper()
    sc.sync.mode = "estimator"
    sc.plant = plant
    sc.duration = duration
    sc.record_every = 100
    rng = np.random.default_rng(0)
    chi = math.radians(55.0)
    sc.uavs = [
        UavInitial(
            position=np.array([rng.normal(0, 20), rng.normal(0, 20), 500 + rng.normal(0, 3)]),
            airspeed=38.0 + rng.normal(0, 0.5),
            flight_path_angle=0.0,
            course=chi + rng.normal(0, 0.05),
        )
        for _ in range(n)
    ]
    grid = np.array([[-(k // 10) * 10.0, (k % 10) * 10.0 - 45.0, 0.0] for k in range(n)])
    sc.formation = Formation(Formation.axes_to_ground(grid, chi))
    sc.topology = uavform.Topology.ring(n, weight=0.02, chords=[2])  # 4 neighbours
    sc.max_slot_error = 1e6
    spec = build_spec(sc)
    steps = round(sc.duration / sc.dt)
    t = best_of(lambda: _core.simulate(spec, 1, 0), repeat)
    return {"name": f"ring_chords_{plant}", "uavs": n, "steps": steps, "seconds": t,
            "ns_per_uav_step": t / (steps * n) * 1e9}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="bench/results_simulate.json")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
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
