"""5,000 random scenario files, each parsed, briefly simulated and analysed in a subprocess
(the harness is tests/python/fuzz_files.py; docs/scenarios.md, "Bad input, fuzzed").

Every file must end in a ``ConfigError`` naming its key path, a ``TrimError`` naming the
limit, or valid results: no other exception, no crash, no hang, no non-finite number where
the docs promise a finite one. ``UAVFORM_FUZZ_FILES`` (default 5000) and
``UAVFORM_FUZZ_SEED`` (default 0) choose the files; a failing file is printed with what
made it, its text and the traceback, and ``fuzz_files.py --seed S --print K`` prints case K
again.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from fuzz_files import KINDS, Case, make_case, run_cases, tally

FILES = int(os.environ.get("UAVFORM_FUZZ_FILES", "5000"))
SEED = int(os.environ.get("UAVFORM_FUZZ_SEED", "0"))


def test_random_scenario_files_fail_cleanly_or_run(tmp_path: Path) -> None:
    cases = [make_case(SEED, k) for k in range(FILES)]
    outcomes = run_cases(cases, tmp_path, jobs=2)
    failed = [o for o in outcomes if o.failed]
    reports = [o.report(tmp_path / f"case-{o.case.index:05d}.toml") for o in failed[:5]]
    assert not failed, "\n\n".join(reports) + f"\n\n{len(failed)} of {FILES} files failed"
    # The fuzz gets past the parser: the files that parse reach every plant and every event
    # kind, are simulated and analysed, and the others are refused for many reasons.
    c = tally(outcomes)
    assert c["parse:config"] >= 0.4 * FILES, c
    assert c["parse:ok"] >= 0.2 * FILES, c
    for what in ("linear", "nonlinear", "point_mass", *(f"event:{k}" for k in KINDS)):
        assert c[f"parsed:{what}"] >= 0.004 * FILES, (what, c)
    assert c["simulate:ok:ok"] >= 0.15 * FILES, c
    assert c["stability:ok:stable"] >= 0.03 * FILES, c
    if FILES >= 2000:  # rarer outcomes (about 0.1 % and 0.5 % of the files)
        assert c["simulate:ok:diverged"] >= 1, c
        assert c["stability:ok:unstable"] >= 1, c
    assert c["stability:ok:not supported"] >= 0.03 * FILES, c


def test_cases_are_reproducible() -> None:
    for k in (0, 1, 17, 4999):
        a, b = make_case(SEED, k), make_case(SEED, k)
        assert (a.text, a.edits) == (b.text, b.edits)
    assert make_case(SEED, 1).text != make_case(SEED + 1, 1).text


def test_the_harness_reports_a_dead_or_hung_worker_and_goes_on(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A worker that dies (abort, segfault, exit) or hangs on a file is reported with that
    file; the files after it run in a new worker."""
    monkeypatch.setenv("UAVFORM_FUZZ_SELFTEST", "1")
    bad = ["abort", "segfault", "exit", "hang"]
    cases = []
    for k, what in enumerate([None, *bad]):
        if what is not None:
            text = f"# selftest: {what}\nplant = 1\n"
            cases.append(Case(2 * k - 1, "paper", [f"selftest {what}"], text))
        cases.append(Case(2 * k, "paper", ["no uavs"], 'plant = "linear"\n'))
    out = run_cases(cases, tmp_path, jobs=1, timeout=8.0)
    assert [o.failed for o in out] == [False, *[True, False] * len(bad)]
    for o, what in zip(out[1::2], bad, strict=True):
        assert o.crash is not None
        assert ("more than 8 s" if what == "hang" else "the worker died") in o.crash, o.crash
        report = o.report(tmp_path / f"case-{o.case.index:05d}.toml")
        assert f"# selftest: {what}" in report and f"selftest {what}" in report.split("\n")[0]
    for o in out[0::2]:  # a ConfigError naming the key: the worker ran them
        assert o.stages["parse"][0] == "config" and "missing key" in o.stages["parse"][1]
