"""The docs stay true to the code: every public name is in docs/api.md, every doc the
README lists exists, and the README quickstart has exactly the two commands."""

from __future__ import annotations

import re

import pytest
import uavform
import uavform.plots
from conftest import REPO

API = (REPO / "docs" / "api.md").read_text()
PLOTS = ["open_loop_response", "trajectory_3d", "formation_shape", "formation_error",
         "paper_figures", "monte_carlo_summary", "stability_map"]  # fmt: skip


@pytest.mark.parametrize("name", sorted(set(uavform.__all__) - {"__version__"}))
def test_public_name_is_documented(name: str) -> None:
    assert re.search(rf"`{re.escape(name)}[`(]", API), f"{name} is missing from docs/api.md"


@pytest.mark.parametrize("name", PLOTS)
def test_plot_function_is_documented(name: str) -> None:
    assert callable(getattr(uavform.plots, name))
    assert f"`{name}(" in API


def test_every_header_is_listed() -> None:
    for h in sorted((REPO / "cpp" / "include" / "uavform").glob("*.hpp")):
        assert f"`{h.name}`" in API, f"{h.name} is missing from docs/api.md"


def test_readme_docs_exist_and_quickstart_has_two_commands() -> None:
    readme = (REPO / "README.md").read_text()
    for doc in set(re.findall(r"docs/[a-z_]+\.md", readme)):
        assert (REPO / doc).is_file(), doc
    quick = readme.split("## Quickstart", 1)[1].split("```sh", 1)[1].split("```", 1)[0]
    commands = [ln.split("#")[0].strip() for ln in quick.splitlines()]
    assert [c for c in commands if c] == ["make demo", "make test"]
