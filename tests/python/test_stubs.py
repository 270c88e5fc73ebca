"""The committed type stubs of uavform._core match the compiled module (`make stubs`)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def test_core_stub_has_not_drifted(tmp_path: Path) -> None:
    exe = shutil.which("pybind11-stubgen", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.fail("pybind11-stubgen is not installed (it is in the [test] extra)")
    subprocess.run([exe, "uavform._core", "-o", str(tmp_path)], check=True, capture_output=True)
    generated = (tmp_path / "uavform" / "_core.pyi").read_text()
    committed = (REPO / "python" / "uavform" / "_core.pyi").read_text()
    assert generated == committed, "python/uavform/_core.pyi is stale: run `make stubs`"


def test_package_ships_typing_marker() -> None:
    assert (REPO / "python" / "uavform" / "py.typed").exists()
