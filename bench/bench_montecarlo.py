"""Benchmark of the Monte Carlo runner (not a test). Run: `make bench` or
`.venv/bin/python bench/bench_montecarlo.py [--runs 1000] [--workers 2]`.

The paper scenario (5 UAVs, 200 s at dt = 0.02 s, linear plant) with position noise
sigma = 1 m and estimator sync: wall time of `uavform.monte_carlo` for `--runs` runs on
`--workers` threads (target: 1,000 runs on 2 workers in at most 15 s), and of the bare C++
batch (`_core.run_batch`) for comparison. Writes bench/results_montecarlo.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import uavform
from uavform import _core
from uavform.montecarlo import monte_carlo
from uavform.spec import build_spec


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="bench/results_montecarlo.json")
    args = ap.parse_args()

    sc = uavform.Scenario.paper()
    sc.noise.position_std = 1.0
    sc.sync.mode = "estimator"
    build_spec(sc)  # trim and servo design once, outside the timing

    t0 = time.perf_counter()
    mc = monte_carlo(sc, args.runs, seed=1, workers=args.workers, progress=False)
    t_study = time.perf_counter() - t0

    spec = build_spec(sc)
    t0 = time.perf_counter()
    _core.run_batch([spec], 1, 0, args.runs, args.workers)
    t_batch = time.perf_counter() - t0

    steps = round(sc.duration / sc.dt)
    row = mc.summary.loc[("baseline", "steady_state_error")]
    info = {
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "uavform": uavform.__version__,
        "scenario": "paper, linear plant, sigma = 1 m, estimator sync, 200 s at dt = 0.02 s",
        "runs": args.runs,
        "workers": args.workers,
        "seconds_monte_carlo": t_study,
        "seconds_run_batch": t_batch,
        "ms_per_run_per_worker": t_batch / args.runs * args.workers * 1e3,
        "ns_per_uav_step": t_batch * args.workers / (args.runs * steps * sc.n) * 1e9,
        "steady_state_error_mean": float(row["mean"]),
        "steady_state_error_ci95": [float(row["ci_low"]), float(row["ci_high"])],
    }
    print(
        f"monte_carlo: {args.runs} paper runs (sigma = 1 m, estimator sync) on "
        f"{args.workers} workers: {t_study:.2f} s (bare C++ batch {t_batch:.2f} s, "
        f"{info['ms_per_run_per_worker']:.1f} ms per run per worker)"
    )
    with open(args.out, "w") as fh:
        json.dump(info, fh, indent=2)


if __name__ == "__main__":
    main()
