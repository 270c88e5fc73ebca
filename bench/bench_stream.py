"""Benchmark of streamed output (not a test): a long run of a large formation streamed to a
netCDF file, its peak memory against what the whole output would need in memory.

Run: `.venv/bin/python bench/bench_stream.py [--uavs 10000] [--duration 3600]
[--record-every 50] [--threads 1] [--out bench/results_stream.json]`.

The run is the 4-neighbour ring of bench_simulate.py (linear plant, estimator sync, 1 m
position noise). Each measurement runs in a fresh interpreter, so the peak resident set
(`ru_maxrss`) is that run's alone: the scenario, the spec, the C++ workspace, one chunk of
the per-UAV series, the fleet's series, the netCDF library's buffers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

_CHILD = r"""
import json, resource, sys, time
import uavform
from uavform import _core
from uavform.spec import build_spec
sys.path.insert(0, {bench!r})
from bench_simulate import ring_scenario
n, duration, every, threads, path = {n}, {duration}, {every}, {threads}, {path!r}
sc = ring_scenario(n)
sc.duration, sc.record_every = duration, every
t0 = time.perf_counter()
whole = _core.output_bytes(build_spec(sc))
run = uavform.simulate(sc, seed=1, threads=threads, out=path)
seconds = time.perf_counter() - t0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
steps = round(duration / sc.dt)
print(json.dumps({{"uavs": n, "duration_s": duration, "record_every": every, "threads": threads,
                  "steps": steps, "records": run.records, "chunks": run.chunks,
                  "status": run.status, "seconds": seconds,
                  "ns_per_uav_step": seconds / (steps * n) * 1e9,
                  "whole_output_bytes": whole, "peak_rss_bytes": peak}}))
"""


def measure(n: int, duration: float, every: int, threads: int) -> dict:
    bench = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "run.nc")
        code = _CHILD.format(bench=bench, n=n, duration=duration, every=every, threads=threads,
                             path=path)  # fmt: skip
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              check=True)  # fmt: skip
        result = json.loads(done.stdout.strip().splitlines()[-1])
        result["file_bytes"] = os.path.getsize(path)
    return result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--uavs", type=int, default=10_000)
    p.add_argument("--duration", type=float, default=3600.0)
    p.add_argument("--record-every", type=int, default=50)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", help="write the results as JSON here")
    a = p.parse_args()
    t0 = time.perf_counter()
    r = measure(a.uavs, a.duration, a.record_every, a.threads)
    mib = {k: r[k] / 2**20 for k in ("peak_rss_bytes", "whole_output_bytes", "file_bytes")}
    print(f"{r['uavs']} UAVs, {r['duration_s']:g} s simulated ({r['steps']} steps), "
          f"{r['records']} records in {r['chunks']} chunks: {r['seconds']:.1f} s "
          f"({r['ns_per_uav_step']:.0f} ns per UAV-step); peak memory "
          f"{mib['peak_rss_bytes']:.0f} MiB against {mib['whole_output_bytes']:.0f} MiB for "
          f"the whole output in memory; file {mib['file_bytes']:.0f} MiB")  # fmt: skip
    if a.out:
        doc = {"machine": platform.machine(), "cpus": os.cpu_count(),
               "python": platform.python_version(), "wall_s": time.perf_counter() - t0,
               "results": [r]}  # fmt: skip
        with open(a.out, "w") as f:
            json.dump(doc, f, indent=2)


if __name__ == "__main__":
    main()
