"""Airframe parameter sets: built-in set, TOML round trip, validation messages."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import uavform
from uavform.airframe import FIELDS

REPO = Path(__file__).resolve().parents[2]


def test_paper_uav_matches_spec(paper: uavform.Airframe) -> None:
    assert paper.mass == 85.0
    assert paper.b == 2.4
    assert paper.S == 1.6
    assert paper.C_Dp == 0.043
    assert paper.elevator_max == pytest.approx(math.radians(30))
    assert paper.T_throttle == 0.3


def test_shipped_toml_equals_builtin(paper: uavform.Airframe) -> None:
    shipped = uavform.Airframe.from_toml(REPO / "python/uavform/data/paper_uav.toml")
    assert shipped == paper
    assert uavform.Airframe.builtin("paper_uav") == paper


def test_toml_round_trip_is_exact(tmp_path: Path, paper: uavform.Airframe) -> None:
    odd = paper.replace(mass=85.123456789012345, Jxz=0.1 + 0.2, C_m_q=-38.21000000000001)
    path = tmp_path / "a.toml"
    odd.to_toml(path)
    back = uavform.Airframe.from_toml(path)
    assert back == odd
    for name, _, _ in FIELDS:
        assert getattr(back, name) == getattr(odd, name)


def _table(paper: uavform.Airframe) -> dict:
    return paper.to_dict()


@pytest.mark.parametrize(
    ("group", "key", "value"),
    [
        ("inertia", "mass", -1.0),
        ("inertia", "mass", 0.0),
        ("inertia", "Jy", 0.0),
        ("inertia", "Jx", -3.0),
        ("geometry", "S", 0.0),
        ("geometry", "S", -1.6),
        ("geometry", "b", float("nan")),
        ("longitudinal", "C_L_alpha", float("inf")),
        ("actuators", "T_elevator", 0.0),
    ],
)
def test_bad_values_name_the_field(paper, group, key, value) -> None:
    data = _table(paper)
    data[group][key] = value
    with pytest.raises(ValueError, match=key):
        uavform.Airframe.from_dict(data)
    with pytest.raises(ValueError, match=key):
        paper.replace(**{key: value})


def test_indefinite_inertia_rejected(paper) -> None:
    with pytest.raises(ValueError, match="Jxz"):
        paper.replace(Jxz=8.0)


def test_unknown_missing_and_mistyped_keys(paper, tmp_path: Path) -> None:
    data = _table(paper)
    data["geometry"]["wingspan"] = 2.4
    with pytest.raises(uavform.ConfigError, match=r"geometry\.wingspan: unknown key"):
        uavform.Airframe.from_dict(data)
    data = _table(paper)
    del data["inertia"]["Jz"]
    with pytest.raises(uavform.ConfigError, match=r"inertia\.Jz: missing"):
        uavform.Airframe.from_dict(data)
    data = _table(paper)
    data["inertia"]["mass"] = "85"
    with pytest.raises(uavform.ConfigError, match=r"inertia\.mass: expected a number"):
        uavform.Airframe.from_dict(data)
    data = _table(paper)
    data["inertia"]["mass"] = True
    with pytest.raises(uavform.ConfigError, match=r"inertia\.mass"):
        uavform.Airframe.from_dict(data)
    data = _table(paper)
    del data["propulsion"]
    with pytest.raises(uavform.ConfigError, match="propulsion: missing"):
        uavform.Airframe.from_dict(data)
    data = _table(paper)
    data["extra"] = {}
    with pytest.raises(uavform.ConfigError, match="extra: unknown key"):
        uavform.Airframe.from_dict(data)
    bad = tmp_path / "bad.toml"
    bad.write_text("[inertia\nmass = 1")
    with pytest.raises(uavform.ConfigError, match="invalid TOML"):
        uavform.Airframe.from_toml(bad)
    with pytest.raises(uavform.ConfigError, match="not found"):
        uavform.Airframe.from_toml(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="unknown parameter"):
        paper.replace(wingspan=3.0)


def test_airframe_is_immutable_value(paper) -> None:
    p = paper.params
    p.mass = 1.0
    assert paper.mass == 85.0
    assert paper.replace(mass=90.0).mass == 90.0
    assert paper.mass == 85.0
