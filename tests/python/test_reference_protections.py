"""The protections of the guidance's references (docs/guidance.md): the flight-path limit
and the reference anti-windup. Unset by default (a scenario without them keeps its hash and
its results), the anti-windup then on in turbulence only; their keys, with their errors; and
what they are for: with the anti-windup, the paper formation flies moderate turbulence drawn
independently per UAV on the linear and the 6-DOF plants, where the paper's law alone loses
aircraft (docs/conditions.md)."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from uavform._toml import read_toml
from uavform.montecarlo import apply_overrides
from uavform.scenario import Leader

REPO = Path(__file__).resolve().parents[2]
PAPER = read_toml(REPO / "python/uavform/data/paper.toml")

INDEPENDENT_MODERATE = {
    "turbulence.model": "dryden",
    "turbulence.intensity": "moderate",
    "turbulence.correlation": "independent",
}
BOTH = {"guidance.flight_path_max": math.radians(5.0), "guidance.reference_anti_windup": True}


def test_one_default_and_the_paper_states_its_law() -> None:
    """The anti-windup is on by default whatever the air; the paper's built-in scenarios
    say `reference_anti_windup = false` (the paper's references) in their files."""
    built = uavform.Scenario.build("column", 3)
    assert built.guidance.flight_path_max is None
    assert built.guidance.reference_anti_windup is True
    assert uavform.Scenario.from_dict({**PAPER, "guidance": {}}).guidance.reference_anti_windup
    assert built.to_spec().reference_anti_windup is True
    assert built.to_spec().flight_path_max == math.inf
    for name in ("paper", "paper_crosswind", "paper_delay", "paper_turbulence", "paper_uav_lost"):
        s = uavform.Scenario.from_toml(REPO / f"python/uavform/data/{name}.toml")
        assert s.guidance.reference_anti_windup is False, name
        assert s.to_dict()["guidance"]["reference_anti_windup"] is False
    paper = uavform.Scenario.paper()
    assert "flight_path_max" not in paper.to_dict()["guidance"]
    on = apply_overrides(paper, {"guidance.reference_anti_windup": True})
    assert on.to_spec().reference_anti_windup is True and on.hash() != paper.hash()


def _leader_bias() -> uavform.Scenario:
    """A run of the paper system whose references the anti-windup changes (its
    `leader_bias` reference case, tests/python/reference_series.py): a virtual leader the
    formation turns to meet, and a position bias of 0.5 m on UAV 0."""
    s = apply_overrides(
        uavform.Scenario.paper(),
        {"noise.bias": [[0.5, 0.0, 0.0]] + [[0.0, 0.0, 0.0]] * 4, "duration": 60.0},
    )
    s.guidance.leader = Leader(
        position=np.array([20.0, 5.0, 500.0]),
        velocity=np.array([21.63, 31.24, 0.0]),
        weights=np.array([0.3, 0.0, 0.0, 0.0, 0.0]),
    )
    return s


def _positions(s: uavform.Scenario, over: dict[str, Any], seed: int) -> Any:
    return uavform.simulate(apply_overrides(s, over), seed=seed).position


def _library_default(s: uavform.Scenario) -> uavform.Scenario:
    """`s` with the key removed from its file: the library's default."""
    d = s.to_dict()
    del d["guidance"]["reference_anti_windup"]
    return uavform.Scenario.from_dict(d)


def test_the_default_is_on_whatever_the_air() -> None:
    """Left out, the anti-windup is the explicit `true` in still air, a steady wind and
    turbulence alike; it changes the leader run (its references clip) and saves a UAV the
    paper's law loses in moderate independent turbulence."""
    bias = _library_default(_leader_bias())
    on, off = {"guidance.reference_anti_windup": True}, {"guidance.reference_anti_windup": False}
    for air in ({}, {"wind.steady": [6.0, -8.0, 0.0]}):
        default = _positions(bias, air, 7)
        assert np.array_equal(default, _positions(bias, {**air, **on}, 7))
        assert not np.array_equal(default, _positions(bias, {**air, **off}, 7))
    turbulent = _library_default(apply_overrides(uavform.Scenario.paper(), INDEPENDENT_MODERATE))
    seed = 2026  # lost by the paper's law (examples/independent_turbulence.py)
    assert uavform.simulate(apply_overrides(turbulent, off), seed=seed).status == "diverged"
    default = uavform.simulate(turbulent, seed=seed)
    assert default.status == "ok"
    assert np.array_equal(default.position, _positions(turbulent, on, seed))


def test_keys_in_degrees_or_radians_round_trip(tmp_path: Path) -> None:
    d = copy.deepcopy(PAPER)
    d["guidance"].update(flight_path_max_deg=5.0, reference_anti_windup=True)
    s = uavform.Scenario.from_dict(d)
    assert s.guidance.flight_path_max == pytest.approx(math.radians(5.0), rel=1e-15)
    assert s.guidance.reference_anti_windup is True
    path = tmp_path / "protected.toml"
    s.to_toml(path)
    back = uavform.Scenario.from_toml(path)
    assert back.guidance.flight_path_max == s.guidance.flight_path_max
    assert back.guidance.reference_anti_windup is True
    assert back.hash() == s.hash() != uavform.Scenario.paper().hash()
    spec = back.to_spec()
    assert spec.flight_path_max == s.guidance.flight_path_max and spec.reference_anti_windup


BAD = [
    ({"flight_path_max": 0.0}, "guidance.flight_path_max", "(0, pi/2]"),
    ({"flight_path_max": -0.1}, "guidance.flight_path_max", "(0, pi/2]"),
    ({"flight_path_max": 1.6}, "guidance.flight_path_max", "(0, pi/2]"),
    ({"flight_path_max_deg": 91.0}, "guidance.flight_path_max", "(0, pi/2]"),
    ({"flight_path_max": 0.1, "flight_path_max_deg": 5.0}, "guidance.flight_path_max", "both"),
    ({"flight_path_max": "steep"}, "guidance.flight_path_max", "number"),
    ({"reference_anti_windup": "yes"}, "guidance.reference_anti_windup", "true or false"),
]


@pytest.mark.parametrize(("edit", "path", "detail"), BAD)
def test_bad_values_name_their_key_path(edit: dict[str, Any], path: str, detail: str) -> None:
    d = copy.deepcopy(PAPER)
    d["guidance"].update(edit)
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.Scenario.from_dict(d)
    assert exc.value.path == f"scenario.{path}", str(exc.value)
    assert detail in str(exc.value)


def test_python_edits_are_checked_when_run() -> None:
    s = uavform.Scenario.paper()
    s.guidance.flight_path_max = 2.0
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.simulate(s, seed=1)
    assert exc.value.path.endswith("guidance.flight_path_max")


def test_still_air_paper_run_is_unchanged_by_them() -> None:
    """The paper run never reaches 5° nor clips its throttle the way that would hold a
    reference: the protected run is the paper's, bit for bit."""
    plain = uavform.simulate(uavform.Scenario.paper(), seed=2026)
    guarded = uavform.simulate(apply_overrides(uavform.Scenario.paper(), BOTH), seed=2026)
    assert np.array_equal(plain.position, guarded.position)
    assert plain.settling_time == guarded.settling_time


@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
@pytest.mark.parametrize("conversion", ["kinematic", "integrated"])
@pytest.mark.parametrize("limit", [None, math.radians(5.0)])
def test_with_them_the_formation_flies_independent_moderate_turbulence(
    plant: str, conversion: str, limit: float | None
) -> None:
    """Six seeds where the paper's law alone loses at least one aircraft (the shared
    evidence: examples/independent_turbulence.py); with the reference anti-windup, with or
    without a flight-path limit, none diverges — but for the linear plant with the
    `integrated` conversion and no limit, where the anti-windup cuts the losses without
    removing them (docs/conditions.md; 1 of these 6 seeds, against 5 of 6 by the paper's
    law)."""
    d = uavform.Scenario.paper().to_dict()
    d["plant"] = plant
    d["guidance"]["conversion"] = conversion
    turbulent = apply_overrides(uavform.Scenario.from_dict(d), INDEPENDENT_MODERATE)
    protect: dict[str, Any] = {"guidance.reference_anti_windup": True}
    if limit is not None:
        protect["guidance.flight_path_max"] = limit
    guarded = apply_overrides(turbulent, protect)
    seeds = range(2026, 2032)
    if conversion == "kinematic" and limit is None:
        paper_law = apply_overrides(turbulent, {"guidance.reference_anti_windup": False})
        plain = [uavform.simulate(paper_law, seed=k).status for k in seeds]
        assert "diverged" in plain
    cut_only = plant == "linear" and conversion == "integrated" and limit is None
    if cut_only:
        paper_law = apply_overrides(turbulent, {"guidance.reference_anti_windup": False})
        lost = [k for k in seeds if uavform.simulate(guarded, seed=k).status != "ok"]
        plain_lost = [k for k in seeds if uavform.simulate(paper_law, seed=k).status != "ok"]
        assert len(lost) <= 1 < len(plain_lost), (lost, plain_lost)
        return
    for k in seeds:
        r = uavform.simulate(guarded, seed=k)
        assert r.status == "ok", (k, r.reason)
        assert np.isfinite(r.steady_state_error) and r.steady_state_error < 200.0
        if limit is not None:
            # γ_ref held at 5°: the flight path stays within the inner loop's response to
            # the gusts (unlimited, some runs pass 40° before they recover).
            assert np.all(np.abs(r.flight_path_angle[500:]) < math.radians(25.0))


def test_monte_carlo_variants_reach_them() -> None:
    s = apply_overrides(uavform.Scenario.paper(), {"guidance.flight_path_max": 0.1})
    assert s.guidance.flight_path_max == 0.1
    s = apply_overrides(s, {"guidance.reference_anti_windup": True})
    assert s.guidance.reference_anti_windup is True
    with pytest.raises(ValueError, match="guidance.reference_anti_windup"):
        apply_overrides(s, {"guidance.reference_anti_windup": "false"})  # not a bool


@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
def test_the_anti_windup_keeps_the_formations_speed_where_it_flies(plant: str) -> None:
    """In turbulence the throttle clips briefly and often, more often at its top than at
    idle; a V_ref that followed every clip would drift with them (the formation has no speed
    reference of its own) — the anti-windup draws V_ref only after a lasting clip. In
    moderate frozen turbulence the formation's speed and error stay near those of the run
    without it: over seeds 1–6 it flies 0.25–0.56 m/s slower (1.5 % of the trim speed at
    most) with a steady-state error 1–14 % larger."""
    d = uavform.Scenario.paper().to_dict()
    d["plant"] = plant
    frozen = apply_overrides(
        uavform.Scenario.from_dict(d),
        {**INDEPENDENT_MODERATE, "turbulence.correlation": "frozen"},
    )
    plain = uavform.simulate(
        apply_overrides(frozen, {"guidance.reference_anti_windup": False}), seed=1
    )
    guarded = uavform.simulate(
        apply_overrides(frozen, {"guidance.reference_anti_windup": True}), seed=1
    )
    assert plain.status == guarded.status == "ok"
    late = slice(-2500, None)  # the last 50 s
    assert abs(guarded.airspeed[late].mean() - plain.airspeed[late].mean()) < 0.75
    assert guarded.steady_state_error < 1.2 * plain.steady_state_error


def _conditions() -> dict[str, dict[str, Any]]:
    """The conditions of docs/conditions.md (examples/conditions.py), as overrides of the
    paper scenario."""
    # Across the formation's course, to its right: the built-in crosswind's direction.
    wind = np.asarray(uavform.Scenario.builtin("paper_crosswind").wind.steady, dtype=float)
    across = wind / np.linalg.norm(wind)
    out: dict[str, dict[str, Any]] = {
        "still air": {},
        "crosswind": {"wind.steady": list(10 * across)},
    }
    for intensity in ("light", "moderate"):
        for corr in ("independent", "common", "frozen"):
            out[f"{intensity} {corr}"] = {
                "turbulence.model": "dryden",
                "turbulence.intensity": intensity,
                "turbulence.correlation": corr,
            }
    gust = {"start": 160.0, "length": 100.0, "amplitude": list(5 * across)}
    out["gust"] = {"wind.gusts": [gust]}
    for c in (0.5, 0.9):
        out[f"white c={c}"] = {"noise.common_fraction": c}
    for c in (0.0, 0.5, 0.9):
        out[f"gauss-markov c={c}"] = {
            "noise.model": "gauss_markov",
            "noise.correlation_time": 60.0,
            "noise.common_fraction": c,
        }
    return out


@pytest.mark.parametrize("plant", ["linear", "nonlinear", "point_mass"])
def test_every_plant_flies_every_condition_at_the_paper_settings(plant: str) -> None:
    """The paper formation, its gains, coupling and conversion, with the defaults: no run of
    any condition diverges, on any plant, for two seeds in which the paper's law loses an
    aircraft of the linear plant in moderate independent turbulence (2026, 2030; the point
    mass loses none either way)."""
    base = _library_default(apply_overrides(uavform.Scenario.paper(), {"plant": plant}))
    for name, over in _conditions().items():
        for seed in (2026, 2030):
            r = uavform.simulate(apply_overrides(base, over), seed=seed)
            assert r.status == "ok", (name, seed, r.reason)
            assert r.steady_state_error is not None and r.steady_state_error < 100.0, name
