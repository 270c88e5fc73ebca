"""Benchmarks of the stability analysis (not tests). Run:
`.venv/bin/python bench/bench_stability.py [--out bench/results_stability.json]`.

1. Decomposed analysis at n = 1000 UAVs, sparse ring-plus-chords topology
   (`Topology.ring(n, 0.02, chords=[2])`: 4 neighbours each, undirected, so L = Lᵀ),
   linear plant, sync off: wall time of `analyze_stability` (includes building the spec)
   and of the C++ call alone. Target: under 1 s.
2. The same at n = 1000 with a directed ring-plus-chords (random weights, L ≠ Lᵀ):
   the nonsymmetric Laplacian eigenproblem dominates.
3. Laplacian eigenvalues at n = 1000: the C++ core (Eigen, per strongly connected
   component) against numpy/LAPACK (`eigvalsh` / `eigvals`).
4. Direct (dense eigenvalues of A_all, 22 n states) versus decomposed for n = 10, 30, 100.
5. Decomposed analysis at n = 10,000, undirected ring plus chords (once): the Laplacian's
   block by the band solver (uavform/_spectrum.py). Target: under 10 s.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import uavform
from uavform import _core
from uavform.scenario import Formation, UavInitial
from uavform.spec import build_spec
from uavform.stability import analyze_stability
from uavform.topology import Topology


def best_of(fn: Callable[[], Any], repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def ring_scenario(n: int, directed: bool = False) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.uavs = [UavInitial(np.array([10.0 * i, 0.0, 500.0]), 38.0, 0.0, 0.9) for i in range(n)]
    sc.formation = Formation(np.zeros((n, 3)))
    sc.noise.position_std = 0.0
    if directed:
        rng = np.random.default_rng(0)
        edges = [
            ((i + k) % n, i, 0.02 * (0.5 + rng.random())) for i in range(n) for k in (1, 2, -1, -2)
        ]
        sc.topology = Topology.from_edges(n, edges)
    else:
        sc.topology = Topology.ring(n, 0.02, chords=[2])
    return sc


def decomposed_large(n: int, directed: bool, repeat: int) -> dict[str, Any]:
    sc = ring_scenario(n, directed)
    spec = build_spec(sc)
    method = _core.StabilityMethod.decomposed
    t_core = best_of(lambda: _core.analyze_stability(spec, method), repeat)
    t_api = best_of(lambda: analyze_stability(sc), repeat)
    rep = analyze_stability(sc)
    return {
        "name": f"decomposed_{'directed' if directed else 'ring'}_n{n}",
        "uavs": n,
        "states": n * rep.states_per_uav,
        "symmetric_laplacian": not directed,
        "seconds_core": t_core,
        "seconds_api": t_api,
        "stable": rep.stable,
        "max_real_part": rep.max_real_part,
    }


def laplacian_large(n: int, repeat: int) -> list[dict[str, Any]]:
    out = []
    for directed in (False, True):
        topo = ring_scenario(n, directed).topology
        L = topo.laplacian
        t_eigen = best_of(lambda t=topo: _core.laplacian_spectrum(t._core, lapack=False), repeat)
        t_core = best_of(lambda t=topo: _core.laplacian_spectrum(t._core), repeat)
        if directed:
            t_np = best_of(lambda m=L: np.linalg.eigvals(m), repeat)
        else:
            t_np = best_of(lambda m=L: np.linalg.eigvalsh(m), repeat)
        out.append({"name": f"laplacian_{'directed' if directed else 'ring'}_n{n}",
                    "seconds_eigen": t_eigen, "seconds_numpy": t_np,
                    "seconds_core_lapack": t_core})  # fmt: skip
    return out


def direct_vs_decomposed(n: int, repeat: int) -> dict[str, Any]:
    sc = ring_scenario(n, directed=True)
    spec = build_spec(sc)
    dec, dire = _core.StabilityMethod.decomposed, _core.StabilityMethod.direct
    t_dec = best_of(lambda: _core.analyze_stability(spec, dec), repeat)
    t_dir = best_of(lambda: _core.analyze_stability(spec, dire), repeat)
    t_dir_eigen = best_of(lambda: _core.analyze_stability(spec, dire, lapack=False), 1)
    return {"name": f"direct_vs_decomposed_n{n}", "uavs": n, "states": 22 * n,
            "seconds_direct": t_dir, "seconds_direct_eigen": t_dir_eigen,
            "seconds_decomposed": t_dec, "speedup": t_dir / t_dec}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__),
                                                  "results_stability.json"))  # fmt: skip
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    machine = {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "load_average_at_start": os.getloadavg(),
    }
    results: list[dict[str, Any]] = [
        decomposed_large(1000, False, args.repeat),
        decomposed_large(1000, True, args.repeat),
    ]
    results += laplacian_large(1000, args.repeat)
    for n in (10, 30, 100):
        results.append(direct_vs_decomposed(n, args.repeat if n < 100 else 1))
    results.append(decomposed_large(10_000, False, 1))
    machine["load_average_at_end"] = os.getloadavg()

    load = f"{machine['load_average_at_start'][0]:.1f} -> {machine['load_average_at_end'][0]:.1f}"
    print(f"machine: {machine['platform']}, {machine['cpus']} CPUs, load average {load}")
    print(f"{'benchmark':30} {'seconds':>60}")
    for r in results:
        if "seconds_api" in r:
            info = f"core {r['seconds_core']:.3f}  api {r['seconds_api']:.3f}"
        elif "seconds_eigen" in r:
            info = (f"Eigen {r['seconds_eigen']:.3f}  numpy {r['seconds_numpy']:.3f}  "
                    f"core+LAPACK {r['seconds_core_lapack']:.3f}")  # fmt: skip
        else:
            info = (f"direct {r['seconds_direct']:.4f} (Eigen {r['seconds_direct_eigen']:.4f})"
                    f"  decomposed {r['seconds_decomposed']:.4f}")  # fmt: skip
        print(f"{r['name']:30} {info:>60}")
    with open(args.out, "w") as f:
        json.dump({"machine": machine, "results": results}, f, indent=2)
    print(f"written to {args.out}")


if __name__ == "__main__":
    main()
