"""Why the paper's law diverges in independent moderate turbulence (docs/conditions.md): the
paper formation in moderate Dryden turbulence drawn independently per UAV, with the paper's
speed band and coupling, with wider bands and stronger couplings, and with the protections
of the references (docs/guidance.md), and how the diverged runs end. Prints one table;
about half a minute at the default 12 runs per case.

    .venv/bin/python examples/independent_turbulence.py [--runs 12]
"""

from __future__ import annotations

import argparse
import collections
import math
import re

import numpy as np
import uavform
from uavform.montecarlo.overrides import apply_overrides

TURBULENCE = {
    "turbulence.model": "dryden",
    "turbulence.intensity": "moderate",
    "turbulence.correlation": "independent",
}

# Variants of the paper's guidance: its speed band [32, 46] m/s, weight 0.02 and γ = 6.
CASES: dict[str, dict] = {
    "paper settings": {},  # the paper's law (the reference anti-windup off)
    "speed band [26, 50] m/s": {"guidance.speed_min": 26.0, "guidance.speed_max": 50.0},
    "speed band [22, 54] m/s": {"guidance.speed_min": 22.0, "guidance.speed_max": 54.0},
    "weight 0.05, gamma 6": {"weight": 0.05},
    "weight 0.1, gamma 3": {"weight": 0.1, "guidance.gamma": 3.0},
    # The protections of the references (docs/guidance.md).
    "flight-path limit 5°": {"guidance.flight_path_max": math.radians(5.0)},
    "reference anti-windup": {"guidance.reference_anti_windup": True},
    "both, limit 8°": {
        "guidance.flight_path_max": math.radians(8.0),
        "guidance.reference_anti_windup": True,
    },
    "both, limit 5°": {
        "guidance.flight_path_max": math.radians(5.0),
        "guidance.reference_anti_windup": True,
    },
}


def scenario(plant: str, over: dict) -> uavform.Scenario:
    """The paper scenario on `plant` with the overrides; "weight" sets every link's weight."""
    d = uavform.Scenario.paper().to_dict()
    d["plant"] = plant
    # The paper's law (as the paper scenario's file says), without the reference anti-windup,
    # except in the cases that name it.
    over = {"guidance.reference_anti_windup": False, **over}
    if "weight" in over:
        w = over.pop("weight")
        d["topology"]["edges"] = [[j, i, w] for j, i, _ in d["topology"]["edges"]]
    return apply_overrides(uavform.Scenario.from_dict(d), over)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=12)
    args = ap.parse_args()
    print(
        "| plant | case | still air: steady-state error [m] | diverged "
        "| steady-state error of the others, median [m] | how they end |"
    )
    print("|---|---|---|---|---|---|")
    for plant in ("linear", "nonlinear"):
        for name, over in CASES.items():
            still = uavform.simulate(scenario(plant, over), seed=2026)
            turbulent = scenario(plant, {**over, **TURBULENCE})
            ends: collections.Counter[str] = collections.Counter()
            flown: list[float] = []
            for k in range(args.runs):
                r = uavform.simulate(turbulent, seed=2026 + k)
                if r.steady_state_error is not None:  # flown to the end
                    flown.append(r.steady_state_error)
                else:
                    why = r.reason.split(": ", 1)[-1].split(" (")[0]
                    why = re.sub(r"UAV [0-9]+", "a UAV", why)
                    ends[re.sub(r"-?[0-9]+\.[0-9]+ m", "… m", why)] += 1
            how = "; ".join(f"{n}× {why}" for why, n in ends.most_common()) or "—"
            e = still.steady_state_error
            sse = "diverged" if e is None else f"{e:.2f}"
            median = f"{np.median(flown):.1f}" if flown else "—"
            print(
                f"| {plant} | {name} | {sse} | "
                f"{sum(ends.values())} of {args.runs} | {median} | {how} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
