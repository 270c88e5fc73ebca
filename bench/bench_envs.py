"""The cost of one environment step (docs/envs.md, "Cost per step"), not a test. Run:
`.venv/bin/python bench/bench_envs.py [--out bench/results_envs.json]`.

For the paper scenario (5 UAVs) and a 100-UAV ring (each UAV hears 2 on either side), the
wall time per step of `dt` of:
1. `Simulation.step(1)` with the built-in law (no law from outside);
2. `Simulation.step(1)` flying a law from outside that returns a constant array (what the
   law's call and its observation cost);
3. `FormationEnv.step(action)` and 4. `FormationParallelEnv.step(actions)` with a constant
   action (the simulation, the observation and state read back, the observation vector,
   the reward, the info).
Each is the best of `--repeat` timings of `--steps` steps, after one warm-up reset.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
import warnings
from collections.abc import Callable

import numpy as np
import uavform
from uavform.envs import FormationEnv, FormationParallelEnv


def per_step(start: Callable[[], Callable[[], object]], steps: int, repeat: int) -> float:
    """µs per call of the step function ``start()`` returns (a fresh episode or run each
    timing; the set-up not timed), the best of ``repeat`` timings of ``steps`` calls."""
    best = math.inf
    for _ in range(repeat):
        step = start()
        t0 = time.perf_counter()
        for _ in range(steps):
            step()
        best = min(best, time.perf_counter() - t0)
    return best / steps * 1e6


def scenarios() -> dict[str, uavform.Scenario]:
    ring = uavform.Scenario.build("ring", 100, topology=("ring", 2), duration=200.0)
    return {"paper": uavform.Scenario.paper(), "ring_100": ring}


def measure(name: str, sc: uavform.Scenario, steps: int, repeat: int) -> dict:
    zeros = np.zeros((sc.n, 3))

    def simulation(guidance: object) -> Callable[[], Callable[[], object]]:
        def start() -> Callable[[], object]:
            sim = uavform.Simulation(sc, 1, guidance=guidance)  # type: ignore[arg-type]
            return lambda: sim.step(1)

        return start

    env = FormationEnv(sc)
    par = FormationParallelEnv(sc)
    actions = {a: np.zeros(3) for a in par.possible_agents}

    def fleet() -> Callable[[], object]:
        env.reset(seed=1)
        return lambda: env.step(zeros)

    def agents() -> Callable[[], object]:
        par.reset(seed=1)
        return lambda: par.step(actions)

    out = {
        "simulation_step": per_step(simulation(None), steps, repeat),
        "simulation_step_with_law": per_step(simulation(lambda o: zeros), steps, repeat),
        "formation_env_step": per_step(fleet, steps, repeat),
        "parallel_env_step": per_step(agents, steps, repeat),
    }
    return {"scenario": name, "uavs": sc.n, "steps": steps, "us_per_step": out}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    warnings.simplefilter("ignore", uavform.UavformWarning)
    results = []
    for name, sc in scenarios().items():
        r = measure(name, sc, args.steps, args.repeat)
        results.append(r)
        print(name, {k: round(v, 1) for k, v in r["us_per_step"].items()}, "µs per step")
    doc = {"machine": platform.machine(), "cpus": os.cpu_count(),
           "python": platform.python_version(), "results": results}  # fmt: skip
    if args.out:
        with open(args.out, "w") as f:
            json.dump(doc, f, indent=2)


if __name__ == "__main__":
    main()
