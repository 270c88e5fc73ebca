"""Timing of uavform.noise_covariance (docs/synchronization.md) against the formation size.

Run: `.venv/bin/python bench/bench_noise_covariance.py`; writes
bench/results_noise_covariance.json. Undirected rings (each UAV hears its two
neighbours), linear plant and point mass, sync off and estimator; the dense method is
O((n·nx)³), the decomposed one (symmetric weights) O(n³ + n·nx³).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import uavform


def scenario(n: int, plant: str, mode: str) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    edges = [((i - 1) % n, i) for i in range(n)] + [((i + 1) % n, i) for i in range(n)]
    sc.topology = uavform.Topology.from_edges(n, edges, weight=0.02)
    base = sc.uavs[0]
    sc.uavs = [base.__class__(**{**base.__dict__}) for _ in range(n)]
    for i, u in enumerate(sc.uavs):
        u.position = np.array([0.0, 10.0 * i, 500.0])
        u.course = math.radians(55.3)
    sc.formation.offsets = np.zeros((n, 3))
    sc.plant = plant
    sc.sync.mode = mode
    return sc


def main() -> None:
    rows = []
    for plant in ("point_mass", "linear"):
        for mode in ("off", "estimator"):
            for method, sizes in (("dense", (5, 10, 20, 30)), ("decomposed", (30, 300, 1000))):
                for n in sizes:
                    sc = scenario(n, plant, mode)
                    t0 = time.perf_counter()
                    uavform.noise_covariance(sc, method=method)
                    dt = time.perf_counter() - t0
                    rows.append(
                        {"plant": plant, "sync": mode, "method": method, "n": n, "seconds": dt}
                    )
                    print(f"{plant:10s} {mode:9s} {method:10s} n={n:4d}  {dt:8.3f} s")
    Path(__file__).with_name("results_noise_covariance.json").write_text(
        json.dumps(rows, indent=1) + "\n"
    )


if __name__ == "__main__":
    main()
