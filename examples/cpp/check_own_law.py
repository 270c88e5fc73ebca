"""Fly the C++ own-law example against the same law in Python: uavform.laws.saturated_pd_law
with the example's gains on the paper scenario must give the same settling time and final
positions (to 1e-6 m) and the same steady-state error (to 1e-9 relative); the two laws sum in
different orders, so they agree to rounding, not bit for bit.

usage: python examples/cpp/check_own_law.py PROGRAM [SEED]
"""

from __future__ import annotations

import math
import sys

import numpy as np
import uavform
from check_against_python import run_program
from uavform.laws import saturated_pd_law


def main(argv: list[str]) -> int:
    output, seed = run_program(argv, __doc__)
    values: dict[str, str] = {}
    final: dict[int, list[float]] = {}
    for line in output.splitlines():
        words = line.split()
        if words and words[0] == "final_position":
            final[int(words[1])] = [float(x) for x in words[2:5]]
        elif len(words) >= 2:
            values[words[0]] = words[1]
    law = saturated_pd_law(kp=1.0, kd=6.0, max_acceleration=0.5)
    r = uavform.simulate(uavform.Scenario.paper(), seed=seed, guidance=law)
    cpp_final = np.array([final[i] for i in range(r.n)])
    gap = float(np.max(np.abs(cpp_final - r.position[-1])))
    sse = float(values["steady_state_error"])
    checks = {
        "settling time": values["settling_time"] == repr(r.settling_time),
        "final positions within 1e-6 m": gap <= 1e-6,
        "steady-state error within 1e-9": math.isclose(sse, r.steady_state_error, rel_tol=1e-9),
    }
    failed = [k for k, ok in checks.items() if not ok]
    if failed:
        print(f"C++ and Python differ: {', '.join(failed)} (C++ {values}, Python settling "
              f"{r.settling_time!r}, sse {r.steady_state_error!r}, position gap {gap:.3g} m)",
              file=sys.stderr)  # fmt: skip
        return 1
    print(
        f"the C++ law and the Python law agree for seed {seed}: settling {r.settling_time} s, "
        f"steady-state error {r.steady_state_error:.6g} m, positions within {gap:.1e} m"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
