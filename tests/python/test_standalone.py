"""The repository stands alone: code, tests and docs cite docs/ pages and the paper's
equation numbers, never a specification file or issue tracker that users do not have,
and every docs/ page they cite exists."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import REPO
from documented_streams import normals, stream_key

TREES = ("cpp", "python", "tests", "docs")
TEXT_SUFFIXES = {".py", ".pyi", ".cpp", ".hpp", ".h", ".md", ".toml", ".txt", ".cmake", ".json"}
THIS = Path(__file__).resolve()

# A citation of the project's private specification (the word SPEC followed by a section
# sign or a section number, e.g. "SPEC 2.1") or of an issue
# number ("issue 5", "Issue #6", "issues 4 and 5").
FORBIDDEN = {
    "specification citation": re.compile(r"\bSPEC\s*(?:§|\d)"),
    "issue-number citation": re.compile(r"\bissues?\s*#?\s*\d", re.IGNORECASE),
}
DOC_LINK = re.compile(r"\bdocs/([A-Za-z0-9_\-]+\.md)\b")


def _text_files() -> list[Path]:
    files = []
    for tree in TREES:
        for p in sorted((REPO / tree).rglob("*")):
            if p.is_file() and p.suffix in TEXT_SUFFIXES and p.resolve() != THIS:
                files.append(p)
    return files


FILES = _text_files()


def _read(p: Path) -> str:
    return p.read_text(encoding="utf-8", errors="replace")


def test_the_scan_sees_the_trees() -> None:
    # Guard against a scan that silently finds nothing (a moved tree, a wrong suffix list).
    for tree in TREES:
        assert any(p.is_relative_to(REPO / tree) for p in FILES), f"no text files under {tree}/"
    assert len(FILES) > 50


@pytest.mark.parametrize(
    ("text", "kind"),
    [
        ("see SPEC \u00a74 for the law", "specification citation"),
        ("(SPEC 2.1)", "specification citation"),
        ("SPEC\u00a712", "specification citation"),
        ("fixed in issue 5", "issue-number citation"),
        ("Issue #6 acceptance", "issue-number citation"),
        ("target (issues 4)", "issue-number citation"),
    ],
)
def test_patterns_catch_citations(text: str, kind: str) -> None:
    assert FORBIDDEN[kind].search(text)


@pytest.mark.parametrize(
    "text",
    ["docs/guidance.md, Eq. (2)", "an issue with the sign", "the specification of the servo"],
)
def test_patterns_leave_plain_text_alone(text: str) -> None:
    assert not any(p.search(text) for p in FORBIDDEN.values())


@pytest.mark.parametrize("kind", sorted(FORBIDDEN))
def test_no_private_citations(kind: str) -> None:
    pattern = FORBIDDEN[kind]
    hits = []
    for p in FILES:
        for no, line in enumerate(_read(p).splitlines(), 1):
            if pattern.search(line):
                hits.append(f"{p.relative_to(REPO)}:{no}: {line.strip()[:100]}")
    assert not hits, f"{len(hits)} {kind}(s); cite a docs/ page instead:\n" + "\n".join(hits)


def test_cited_docs_pages_exist() -> None:
    missing = []
    for p in FILES:
        for no, line in enumerate(_read(p).splitlines(), 1):
            for page in DOC_LINK.findall(line):
                if not (REPO / "docs" / page).is_file():
                    missing.append(f"{p.relative_to(REPO)}:{no}: docs/{page}")
    assert not missing, "citations of docs/ pages that do not exist:\n" + "\n".join(missing)


# --------------------------------------------------------------------------------------
# The docs carry the equations the code implements: the random streams of
# docs/montecarlo.md, re-implemented here from that page alone, give the core's numbers.
# (tests/python/documented_streams.py)
@pytest.mark.parametrize(("seed", "run", "uav"), [(0, 0, 0), (1, 2, 3), (2**64 - 1, 999, 4)])
def test_documented_noise_streams_are_the_cores(seed: int, run: int, uav: int) -> None:
    from uavform import _core

    got = list(_core.stream_normals(seed, run, uav, 9))
    assert got == normals(stream_key(seed, run, uav), 9)  # bit for bit
