from __future__ import annotations

from pathlib import Path

import pytest
import uavform

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def paper() -> uavform.Airframe:
    return uavform.Airframe.paper_uav()


@pytest.fixture(scope="session")
def trim38(paper: uavform.Airframe) -> uavform.TrimPoint:
    return uavform.trim(paper, 38.0, 500.0)
