"""File size and browser load time of the replay (docs/replay.md; not a test). Run:
`.venv/bin/python bench/bench_replay.py [--repeat 3] [--screenshot PNG]` (the docs' picture:
`--screenshot docs/figures/replay_mission.png`, the mission at 40 % of its frames).

Pages: a baseline (plotly.js and one 3-D point, what every replay carries), the built-in
mission (5 UAVs, 3,001 records), 5 UAVs over 10,001 records (the mission recorded every
step for 200 s) and 200 UAVs (a grid, 60 s, 3,001 records). For each: the time to write
it, its size, its frames, and in Debian's headless Chromium (software WebGL, no GPU) the
time from the start of navigation to the plot and its frames being ready
(``performance.now()`` in the page; the browser's own start is not in it) and the
browser's wall time; the median of ``--repeat`` loads. Writes bench/results_replay.json.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "python"))

import uavform  # noqa: E402
from replay_browser import check_page, find_browser, screenshot  # noqa: E402
from uavform import replay  # noqa: E402


def _baseline(path: Path) -> None:
    """plotly.js with one 3-D point in one frame: the floor of every replay's load time."""
    import plotly.io as pio

    point = {"type": "scatter3d", "x": [0.0], "y": [0.0], "z": [0.0], "mode": "markers",
             "name": "UAVs"}  # fmt: skip
    fig = {"data": [point], "layout": {"sliders": [{"steps": [{"label": "0"}]}]},
           "frames": [{"name": "0", "data": [point]}]}  # fmt: skip
    body = pio.to_html(fig, validate=False, include_plotlyjs=True, full_html=False,
                       div_id=replay.DIV_ID)  # fmt: skip
    path.write_text(f"<!DOCTYPE html>\n<html>\n<head>\n</head>\n<body>\n{body}\n</body>\n</html>\n")


def _cases() -> dict[str, uavform.SimulationResult]:
    long = uavform.Scenario.mission()
    long.record_every, long.duration = 1, 200.0
    long.events = long.events[:1]  # the loss at 250 s is past the end
    grid = uavform.Scenario.build("grid", 200, duration=60.0, perturb=2.0)
    runs = [("the mission", uavform.simulate(uavform.Scenario.mission())),
            ("the mission every step", uavform.simulate(long)),
            ("a grid", uavform.simulate(grid))]  # fmt: skip
    return {f"{name}: {r.n} UAVs, {r.time.size:,} records": r for name, r in runs}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--out", default="bench/results_replay.json")
    ap.add_argument("--screenshot", metavar="PNG", help="also save the mission at 40 %%")
    args = ap.parse_args()
    browser = find_browser()
    if browser is None:
        sys.exit("no headless Chromium: apt-get install chromium-headless-shell")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        pages: list[tuple[str, Path, float, int | None]] = []
        base = Path(tmp) / "baseline.html"
        _baseline(base)
        pages.append(("baseline: plotly.js and one point", base, 0.0, None))
        for j, (name, r) in enumerate(_cases().items()):
            page = Path(tmp) / f"case{j}.html"
            start = time.perf_counter()
            r.to_html(page)
            pages.append((name, page, time.perf_counter() - start, r.n))
            if j == 0 and args.screenshot:
                screenshot(browser, page, Path(args.screenshot).resolve(), fraction=0.4)
        for name, page, write, n in pages:
            loads = [check_page(browser, page) for _ in range(args.repeat)]
            for got in loads:
                assert "error" not in got and not got["errors"], got
            row = {
                "page": name,
                "uavs": n,
                "write_s": round(write, 3),
                "size_mb": round(page.stat().st_size / 1e6, 2),
                "frames": loads[0]["frames"],
                "ready_s": round(statistics.median(g["ready_ms"] for g in loads) / 1e3, 2),
                "browser_wall_s": round(statistics.median(g["wall"] for g in loads), 2),
            }
            rows.append(row)
            print(json.dumps(row))
    out = {
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}",
        "browser": browser,
        "repeat": args.repeat,
        "rows": rows,
    }
    Path(args.out).write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
