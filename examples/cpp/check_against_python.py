"""Run the C++ example against the Python package: both must print the same settling time
and steady-state error for the same seed (they share the C++ core and its noise streams).

usage: python examples/cpp/check_against_python.py PROGRAM [SEED]
"""

from __future__ import annotations

import subprocess
import sys

import uavform


def run_program(argv: list[str], usage: str) -> tuple[str, int]:
    """``PROGRAM [SEED]`` from the command line: the program run for the seed (default 0),
    its output echoed; returns (output, seed). Exits 2 on a wrong command line, 1 when the
    program fails."""
    if len(argv) not in (2, 3):
        print(usage, file=sys.stderr)
        raise SystemExit(2)
    program = argv[1]
    seed = int(argv[2]) if len(argv) == 3 else 0
    run = subprocess.run([program, str(seed)], capture_output=True, text=True, check=False)
    sys.stdout.write(run.stdout)
    if run.returncode != 0:
        sys.stderr.write(run.stderr)
        print(f"{program} failed with exit code {run.returncode}", file=sys.stderr)
        raise SystemExit(1)
    return run.stdout, seed


def main(argv: list[str]) -> int:
    output, seed = run_program(argv, __doc__)
    printed = {}
    for line in output.splitlines():
        words = line.split()
        if len(words) >= 2 and words[0] in ("settling_time", "steady_state_error"):
            printed[words[0]] = words[1]
    result = uavform.simulate(uavform.Scenario.paper(), seed=seed)
    expected = {
        "settling_time": repr(result.settling_time),
        "steady_state_error": repr(result.steady_state_error),
    }
    if printed != expected:
        print(f"C++ printed {printed}, Python computes {expected}", file=sys.stderr)
        return 1
    print(f"C++ and Python agree for seed {seed}: {expected}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
