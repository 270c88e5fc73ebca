"""Scenario: the paper scenario, TOML round trips, validation messages."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import uavform
from uavform._toml import read_toml

REPO = Path(__file__).resolve().parents[2]


def test_paper_scenario_matches_spec() -> None:
    sc = uavform.Scenario.paper()
    assert sc.n == 5 and sc.plant == "linear"
    assert sc.duration == 200.0 and sc.dt == 0.02
    assert sc.guidance.gamma == 6.0
    assert (sc.guidance.speed_min, sc.guidance.speed_max) == (32.0, 46.0)
    assert sc.noise.position_std == 1.0 and sc.sync.mode == "off"
    assert (sc.sync.c, sc.sync.d) == (0.2, 0.3)
    u3 = sc.uavs[2]
    np.testing.assert_array_equal(u3.position, [30, -5, 494])
    assert u3.airspeed == 40.8
    assert u3.flight_path_angle == pytest.approx(math.radians(3.8))
    assert u3.course == pytest.approx(math.radians(68.5))
    # "U_i hears U_j" pairs of the paper scenario (docs/scenarios.md), 1-based.
    pairs = {(2, 1), (3, 1), (1, 2), (2, 3), (3, 2), (4, 2), (5, 3), (4, 5), (5, 4)}
    a = sc.topology.adjacency
    for i in range(5):
        for j in range(5):
            assert a[i, j] == (0.02 if (i + 1, j + 1) in pairs else 0.0)
    assert sc.topology.spanning_tree_roots() == [0, 1, 2]
    # Formation: triangle of side 8 m, U2/U3 4 m lower, U4/U5 8 m lower, axes at 55.3°.
    s = sc.formation.offsets
    assert np.linalg.norm(s[3] - s[4]) == pytest.approx(8.0)
    assert np.linalg.norm((s[3] - s[0])[:2]) == pytest.approx(8.0)
    np.testing.assert_allclose(s[:, 2], [0, -4, -4, -8, -8])
    fwd = np.array([math.cos(math.radians(55.3)), math.sin(math.radians(55.3))])
    assert np.dot(s[1, :2], fwd) == pytest.approx(-4 * math.cos(math.radians(30)))


def test_shipped_file_is_the_paper_scenario() -> None:
    assert uavform.Scenario.from_toml(REPO / "python/uavform/data/paper.toml") == (
        uavform.Scenario.paper()
    )


def test_toml_round_trip_is_exact(tmp_path: Path) -> None:
    sc = uavform.Scenario.paper()
    sc.noise.bias = np.arange(15.0).reshape(5, 3) * 0.1
    sc.sync.mode, sc.sync.K3 = "estimator", 0.123456789012345
    sc.guidance.leader = uavform.scenario.Leader([1, 2, 3.3], [30, 20, 0.1], [0.1, 0, 0, 0, 0])
    sc.servo.poles_lon = [-6 + 4j, -6 - 4j, -1.5 + 1j, -1.5 - 1j, -4, -20, -0.8, -1.1]
    sc.uavs[0].course = 0.1 + 0.2
    p = tmp_path / "s.toml"
    sc.to_toml(p)
    back = uavform.Scenario.from_toml(p)
    assert back == sc
    assert back.to_dict() == sc.to_dict()
    q = tmp_path / "t.toml"
    back.to_toml(q)
    assert p.read_bytes() == q.read_bytes()
    assert back.uavs[0].course == 0.1 + 0.2


def test_copy_is_independent() -> None:
    sc = uavform.Scenario.paper()
    cp = sc.copy()
    cp.uavs[0].position[0] = 999.0
    cp.guidance.gamma = 2.0
    cp.formation.offsets[1, 1] = 7.0
    assert sc.uavs[0].position[0] == 20.0 and sc.guidance.gamma == 6.0
    assert sc.formation.offsets[1, 1] != 7.0


def _paper_dict() -> dict:
    return read_toml(REPO / "python/uavform/data/paper.toml")


@pytest.mark.parametrize(
    ("mutate", "match"),
    [
        (lambda d: d.update(bogus=1), "bogus: unknown key"),
        (lambda d: d["guidance"].update(gama=6), r"guidance\.gama: unknown key"),
        (lambda d: d["uavs"][3].update(position=[1, 2]), r"uavs\[3\]\.position: expected 3"),
        (lambda d: d["uavs"][1].update(airspeed="fast"), r"uavs\[1\]\.airspeed: expected a number"),
        (lambda d: d["uavs"].pop(), r"topology\.n: 5 but uavs has 4 entries"),
        (lambda d: d["topology"].update(n=4), r"topology\.n: 4 but uavs has 5"),
        (
            lambda d: d["formation"]["offsets"].pop(),
            r"formation\.offsets: expected 5 rows \(one per UAV\), got 4",
        ),
        (lambda d: d.update(dt=0.0), r"scenario\.dt: 0 must be > 0"),
        (lambda d: d.update(duration=-1.0), r"scenario\.duration: -1 must be > 0"),
        (lambda d: d.update(record_every=0), r"scenario\.record_every: 0 must be >= 1"),
        (lambda d: d.update(record_every=1.5), "record_every: expected an integer"),
        (
            lambda d: d["noise"].update(position_std=-1.0),
            r"noise\.position_std: -1 must be >= 0",
        ),
        (lambda d: d["topology"]["edges"].append([2, 2]), "self-loop"),
        (lambda d: d["topology"]["edges"].append([0, 9]), "outside"),
        (lambda d: d["topology"]["edges"].append([3, 0, -1.0]), "weight"),
        (lambda d: d["sync"].update(mode="magic"), r"sync\.mode: expected one of"),
        (lambda d: d.update(plant="jet"), "plant: expected one of"),
        (lambda d: d["servo"].update(saturation=1), r"servo\.saturation: expected true or false"),
        (lambda d: d["uavs"][0].update(course=1.0), "course or course_deg, not both"),
        (lambda d: d.update(duration=0.03), "multiple of dt"),
    ],
)
def test_bad_scenarios_name_the_field(mutate, match: str) -> None:
    d = _paper_dict()
    mutate(d)
    with pytest.raises(uavform.ConfigError, match=match) as exc:
        uavform.Scenario.from_dict(d)
    assert exc.value.path and str(exc.value).startswith(exc.value.path)
    assert exc.value.path.startswith("scenario")


def test_validate_catches_edits_in_python() -> None:
    sc = uavform.Scenario.paper()
    sc.noise.position_std = -0.5
    with pytest.raises(ValueError, match="position_std"):
        sc.validate()
    sc = uavform.Scenario.paper()
    sc.uavs.append(sc.uavs[0])
    with pytest.raises(uavform.ConfigError, match="topology.n: 5 but uavs has 6") as exc:
        uavform.simulate(sc)
    assert exc.value.path == "topology.n"
    sc.topology = uavform.Topology.from_edges(6, [(0, k) for k in range(1, 6)])
    with pytest.raises(uavform.ConfigError, match="expected 6 rows") as exc:
        uavform.simulate(sc)
    assert exc.value.path == "formation.offsets"


def test_copy_does_not_validate() -> None:
    sc = uavform.Scenario.paper()
    sc.dt = -1.0
    cp = sc.copy()
    assert cp.dt == -1.0
    with pytest.raises(uavform.ConfigError, match=r"^scenario\.dt: -1 must be > 0") as exc:
        cp.validate()
    assert exc.value.path == "scenario.dt"


def test_python_type_edits_name_the_field() -> None:
    sc = uavform.Scenario.paper()
    sc.guidance.gamma = "six"  # type: ignore[assignment]
    with pytest.raises(uavform.ConfigError, match=r"^guidance\.gamma: expected a number"):
        uavform.simulate(sc)
    sc = uavform.Scenario.paper()
    sc.uavs[2].position = np.zeros(2)
    with pytest.raises(uavform.ConfigError, match=r"^uavs\[2\]\.position: expected 3 numbers"):
        uavform.simulate(sc)


def test_config_error_carries_an_optional_path() -> None:
    e = uavform.ConfigError("record_every: too large")
    assert isinstance(e, ValueError) and e.path is None and str(e) == "record_every: too large"
    e = uavform.ConfigError("dt: 0 must be > 0", path="dt")
    assert e.path == "dt"
    inner = e.within("run.toml")
    assert inner.path == "run.toml.dt" and str(inner) == "run.toml.dt: 0 must be > 0"
    import pickle

    back = pickle.loads(pickle.dumps(e))
    assert back.path == "dt" and str(back) == str(e)


def test_cpp_validation_errors_arrive_as_config_error() -> None:
    spec = uavform.Scenario.paper().to_spec()
    spec.dt = float("nan")
    with pytest.raises(uavform.ConfigError) as exc:
        spec.validate()
    assert exc.value.path == "dt" and str(exc.value) == "dt: nan must be finite"


def test_enum_names_are_the_cpp_names() -> None:
    from uavform import _core
    from uavform.scenario import names

    assert names.PLANTS == tuple(_core.SimPlant.__members__) == (
        "linear", "nonlinear", "point_mass")  # fmt: skip
    assert names.SYNC_MODES == ("off", "estimator", "acceleration")
    assert names.FRAMES == ("ground", "velocity", "leader")
    assert names.CONVERSIONS == ("kinematic", "integrated")
    for table, enum in ((names.PLANT, _core.SimPlant), (names.SYNC_MODE, _core.SyncMode)):
        for name, value in table.items():
            assert getattr(enum, name) == value and value.name == name


def test_sync_defaults_agree_with_cpp() -> None:
    from uavform.scenario import Sync, sync_default_gains

    # The documented defaults (docs/synchronization.md), from the C++ library.
    assert sync_default_gains("estimator") == (0.2, 0.01)
    assert sync_default_gains("acceleration") == (0.01, 0.001)
    assert sync_default_gains("off") == (0.0, 0.0)
    assert Sync("estimator").gains() == (0.2, 0.01)
    assert Sync("acceleration", K3=0.5).gains() == (0.5, 0.001)
    sc = uavform.Scenario.paper()
    sc.sync.mode = "estimator"
    assert (sc.to_spec().sync_c, sc.to_spec().sync_d) == (0.2, 0.3)


def test_every_default_is_the_cpp_default() -> None:
    from uavform import _core

    spec = _core.ScenarioSpec()
    minimal = {
        "uavs": [{"position": [0, 0, 500], "airspeed": 38}],
        "formation": {"offsets": [[0, 0, 0]]},
        "topology": {"n": 1, "edges": []},
    }
    sc = uavform.Scenario.from_dict(minimal)
    for key in ("duration", "dt", "record_every", "substeps", "settle_threshold",
                "max_slot_error"):  # fmt: skip
        assert getattr(sc, key) == getattr(spec, key), key
    assert (sc.guidance.gamma, sc.guidance.speed_min, sc.guidance.speed_max) == (
        spec.gamma, spec.speed_min, spec.speed_max)  # fmt: skip
    assert sc.plant == spec.plant.name and sc.formation.frame == spec.frame.name
    assert sc.guidance.conversion == spec.conversion.name and sc.sync.mode == spec.sync_mode.name


def test_cpp_checks_what_python_no_longer_does() -> None:
    d = _paper_dict()
    d["substeps"] = 1001
    with pytest.raises(
        uavform.ConfigError, match=r"scenario\.substeps: 1001 must be in \[1, 1000\]"
    ):
        uavform.Scenario.from_dict(d)
    d = _paper_dict()
    d["sync"]["c"] = 1.5  # checked in every mode, so switching the mode on cannot surprise
    with pytest.raises(uavform.ConfigError, match=r"scenario\.sync\.c: 1.5 must be in \(0, 1\)"):
        uavform.Scenario.from_dict(d)
    d = _paper_dict()
    d["uavs"][4]["flight_path_angle_deg"] = 90.0
    with pytest.raises(uavform.ConfigError, match=r"uavs\[4\]\.flight_path_angle: .* ±90°"):
        uavform.Scenario.from_dict(d)
    d = _paper_dict()
    d["guidance"]["leader"] = {"position": [0, 0, 0], "velocity": [1, 0, 0], "weights": [1, -1]}
    with pytest.raises(uavform.ConfigError, match=r"leader\.weights: expected 5 numbers"):
        uavform.Scenario.from_dict(d)


def test_trim_outside_the_atmosphere_is_a_trim_error() -> None:
    sc = uavform.Scenario.paper()
    sc.trim_altitude = 20000.0
    with pytest.raises(uavform.TrimError, match=r"altitude = 20000 m is outside the envelope"):
        uavform.simulate(sc)
    sc = uavform.Scenario.paper()
    sc.trim_airspeed = -5.0
    with pytest.raises(uavform.ConfigError, match=r"^trim_airspeed: trim: airspeed") as exc:
        uavform.simulate(sc)
    assert exc.value.path == "trim_airspeed"


def test_airframes_the_fuzzer_found_fail_cleanly() -> None:
    # A pitching moment no elevator deflection can hold: the elevator limit is named.
    sc = uavform.Scenario.paper()
    sc.airframe = uavform.Airframe.paper_uav().replace(C_m0=22.0)
    with pytest.raises(uavform.TrimError, match=r"elevator limit: the pitching moment needs"):
        uavform.simulate(sc)
    # A roll inertia so large that the lateral servo has a transmission zero at the origin.
    sc = uavform.Scenario.paper()
    sc.airframe = uavform.Airframe.paper_uav().replace(Jx=613583387863072.0)
    with pytest.raises(uavform.ConfigError, match=r"^servo: the inner loop cannot be designed"):
        uavform.simulate(sc)
