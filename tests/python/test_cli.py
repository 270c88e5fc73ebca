"""The command line front end."""

from __future__ import annotations

from pathlib import Path

import pytest
from uavform.cli import main


def test_airframe_table(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["airframe", "--plots", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "38.0" in out and "short period" in out and "dutch roll" in out
    assert "0.6075" in out  # throttle at 38 m/s
    assert (tmp_path / "open_loop_elevator_doublet.png").stat().st_size > 10_000


def test_bad_input_exit_code_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["airframe", "--speeds", "15"]) == 2
    assert "stall" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n")
    assert main(["airframe", str(bad)]) == 2
    assert "missing" in capsys.readouterr().err
