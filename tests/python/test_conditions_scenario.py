"""The scenario side of the real-world conditions: the [wind], [[wind.gusts]] and
[turbulence] tables and the position-error model of [noise] (docs/wind.md,
docs/sensors.md) — TOML round trips, the C++ spec they fill, every bad value as a
ConfigError with its key path, the Dryden spectra against their autocorrelations, the CLI
options and the Monte Carlo dotted paths. Everything is off by default."""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from scipy import integrate
from uavform import _core
from uavform._toml import read_toml
from uavform.cli import build_parser
from uavform.cli.common import scenario_from
from uavform.montecarlo import apply_overrides
from uavform.scenario import Gust, Turbulence, Wind

REPO = Path(__file__).resolve().parents[2]
PAPER = read_toml(REPO / "python/uavform/data/paper.toml")


def _windy_dict() -> dict[str, Any]:
    d = copy.deepcopy(PAPER)
    d["wind"] = {
        "steady": [1.0, -2.0, 0.5],
        "gusts": [
            {"start": 10.0, "length": 60.0, "amplitude": [0.0, 5.0, 0.0]},
            {"start": 80.0, "length": 25.0, "amplitude": [0.0, 0.0, -3.0]},
        ],
    }
    d["turbulence"] = {"model": "dryden", "intensity": "moderate", "correlation": "common"}
    d["noise"].update(model="gauss_markov", correlation_time=45.0, common_fraction=0.6)
    return d


# ------------------------------------------------------------------------ off by default
def test_the_paper_scenario_has_still_air_and_white_noise() -> None:
    sc = uavform.Scenario.paper()
    assert sc.wind.still and sc.turbulence.model == "none"
    assert (sc.noise.model, sc.noise.common_fraction) == ("white", 0.0)
    spec = sc.to_spec()
    assert np.array_equal(spec.wind.steady, np.zeros(3)) and spec.wind.gusts == []
    assert spec.turbulence.model == _core.TurbulenceModel.none
    assert spec.noise.model == _core.NoiseModel.white
    # A scenario that sets none of the new keys writes none of them: its file and its
    # hash (checkpoints, result files) are those of the paper system.
    d = sc.to_dict()
    assert "wind" not in d and "turbulence" not in d
    assert set(d["noise"]) == {"position_std", "velocity_std"}
    assert set(d) == set(PAPER)
    assert d["guidance"]["reference_anti_windup"] is False
    # The paper scenario's hash: checkpoints and result files of studies of the paper system
    # stay valid while it holds (it changed when the file began to state the paper's law,
    # reference_anti_windup = false).
    assert sc.hash() == "dae6552533ec9cf2105d28919c36355d3fed8f77a353aacebe536d53a524748a"


def test_defaults_are_the_cpp_defaults() -> None:
    spec = _core.ScenarioSpec()
    t, w, n = Turbulence(), Wind(), uavform.scenario.Noise()
    assert t.model == spec.turbulence.model.name and t.intensity == spec.turbulence.intensity.name
    assert t.correlation == spec.turbulence.correlation.name == "frozen"
    assert np.array_equal(t.sigma, spec.turbulence.sigma)
    assert np.array_equal(t.length, spec.turbulence.length)
    assert np.array_equal(w.steady, spec.wind.steady) and w.gusts == []
    assert n.model == spec.noise.model.name
    assert n.correlation_time == spec.noise.correlation_time
    assert n.common_fraction == spec.noise.common_fraction


def test_a_still_run_reports_zero_wind_and_ground_speed_equal_to_airspeed() -> None:
    sc = uavform.Scenario.paper()
    sc.duration = 2.0
    r = uavform.simulate(sc, seed=1)
    assert r.wind.shape == (*r.airspeed.shape, 3) and not np.any(r.wind)
    assert r.ground_speed.shape == r.airspeed.shape
    # In still air the ground velocity is the air-relative velocity: compare with the
    # norm of the recorded positions' finite differences (second order in dt).
    vel = np.diff(r.position, axis=0) / np.diff(r.time)[:, None, None]
    mid = 0.5 * (r.ground_speed[1:] + r.ground_speed[:-1])
    assert np.allclose(np.linalg.norm(vel, axis=2), mid, rtol=1e-3)


def test_the_air_series_are_in_the_dataset_with_units_and_descriptions(tmp_path: Path) -> None:
    xr = pytest.importorskip("xarray")
    sc = uavform.Scenario.paper()
    sc.duration, sc.record_every = 1.0, 5
    r = uavform.simulate(sc, seed=1)
    ds = r.to_xarray()
    assert ds["wind"].dims == ("time", "uav", "axis") and ds["wind"].attrs["units"] == "m/s"
    assert ds["ground_speed"].dims == ("time", "uav")
    assert ds["ground_speed"].attrs["units"] == "m/s"
    assert "G frame" in ds["wind"].attrs["description"]
    assert "air" in ds["airspeed"].attrs["description"]
    assert "ground velocity" in ds["course"].attrs["description"]
    assert "ground velocity" in ds["flight_path_angle"].attrs["description"]
    assert "psi" in ds["heading"].attrs["description"]
    for name in ("position", "airspeed", "flight_path_angle", "course", "pitch", "heading",
                 "bank", "slot_error", "formation_error", "cross_coupled_error", "wind",
                 "ground_speed"):  # fmt: skip
        assert ds[name].attrs.get("units") and ds[name].attrs.get("description"), name
    path = tmp_path / "run.nc"
    r.to_netcdf(path)
    with xr.open_dataset(path) as back:
        assert np.array_equal(back["wind"].values, np.zeros((r.time.size, 5, 3)))
        assert np.array_equal(back["ground_speed"].values, r.airspeed)


# ------------------------------------------------------------------------ TOML
def test_toml_round_trip_is_exact(tmp_path: Path) -> None:
    sc = uavform.Scenario.from_dict(_windy_dict())
    g = sc.wind.gusts[1]
    assert isinstance(g, Gust) and (g.start, g.length) == (80.0, 25.0)
    assert np.array_equal(g.amplitude, [0.0, 0.0, -3.0])
    path = tmp_path / "windy.toml"
    sc.to_toml(path)
    back = uavform.Scenario.from_toml(path)
    assert back == sc and back.to_dict() == sc.to_dict()
    assert back.to_dict()["wind"] == _windy_dict()["wind"]
    assert back.to_dict()["turbulence"] == _windy_dict()["turbulence"]
    # Explicit sigma and length.
    d = _windy_dict()
    d["turbulence"] = {"model": "dryden", "sigma": [1.0, 1.5, 0.5], "length": [200, 200, 50]}
    sc = uavform.Scenario.from_dict(d)
    assert sc.turbulence.intensity == "explicit" and sc.turbulence.correlation == "frozen"
    sc.to_toml(path)
    assert uavform.Scenario.from_toml(path) == sc
    assert read_toml(path)["turbulence"]["length"] == [200.0, 200.0, 50.0]


def test_the_tables_fill_the_cpp_spec() -> None:
    sc = uavform.Scenario.from_dict(_windy_dict())
    sc.trim_altitude = 320.0
    spec = sc.to_spec()
    assert np.array_equal(spec.wind.steady, [1.0, -2.0, 0.5])
    g = spec.wind.gusts[1]
    assert (g.start, g.length) == (80.0, 25.0) and np.array_equal(g.amplitude, [0, 0, -3])
    tu = spec.turbulence
    assert tu.model == _core.TurbulenceModel.dryden
    assert tu.intensity == _core.TurbulenceIntensity.moderate
    assert tu.correlation == _core.TurbulenceCorrelation.common
    assert tu.altitude == 320.0  # the intensity tables are read at the trim altitude
    no = spec.noise
    assert no.model == _core.NoiseModel.gauss_markov
    assert (no.correlation_time, no.common_fraction, no.position_std) == (45.0, 0.6, 1.0)


def test_shipped_condition_scenarios() -> None:
    paper = uavform.Scenario.paper()
    cross = uavform.Scenario.builtin("paper_crosswind")
    w = np.asarray(cross.wind.steady)
    assert math.isclose(np.linalg.norm(w), 10.0, rel_tol=1e-12) and w[2] == 0.0
    # Across the formation's forward axis (55.3 deg from north), blowing to its right.
    fwd = np.array([math.cos(math.radians(55.3)), math.sin(math.radians(55.3)), 0.0])
    right = np.array([-fwd[1], fwd[0], 0.0])  # x north, y east: 90 deg clockwise from above
    assert abs(w @ fwd) < 1e-9 and math.isclose(w @ right, 10.0, rel_tol=1e-12)
    turb = uavform.Scenario.builtin("paper_turbulence")
    assert (turb.turbulence.model, turb.turbulence.intensity) == ("dryden", "moderate")
    assert turb.turbulence.correlation == "frozen"
    for sc in (cross, turb):  # the paper scenario otherwise
        d, p = sc.to_dict(), paper.to_dict()
        d.pop("wind", None), d.pop("turbulence", None)
        assert d == p
    with pytest.raises(uavform.ConfigError, match="unknown built-in"):
        uavform.Scenario.builtin("paper_hurricane")


# ------------------------------------------------------------------------ bad values
BAD = [
    (lambda d: d["wind"].update(steady=[0.0, math.inf, 0.0]), "wind.steady[1]", "finite"),
    (lambda d: d["wind"].update(steady=[0.0, 1.0]), "wind.steady", "3 numbers"),
    (lambda d: d["wind"]["gusts"][1].update(length=0.0), "wind.gusts[1].length", "> 0"),
    (lambda d: d["wind"]["gusts"][0].update(length=-5.0), "wind.gusts[0].length", "> 0"),
    (lambda d: d["wind"]["gusts"][1].update(start=-1.0), "wind.gusts[1].start", ">= 0"),
    (lambda d: d["wind"]["gusts"][0].update(start=math.nan), "wind.gusts[0].start", "finite"),
    (
        lambda d: d["wind"]["gusts"][0].update(amplitude=[0, 0, math.nan]),
        "wind.gusts[0].amplitude[2]",
        "finite",
    ),  # fmt: skip
    (lambda d: d["wind"]["gusts"][1].pop("amplitude"), "wind.gusts[1].amplitude", "missing"),
    (lambda d: d["wind"]["gusts"][0].update(gain=1.0), "wind.gusts[0].gain", "unknown key"),
    (lambda d: d["wind"].update(gusts={"start": 1.0}), "wind.gusts", "list of tables"),
    (lambda d: d["turbulence"].update(intensity="severe"), "turbulence.intensity", "light"),
    (lambda d: d["turbulence"].update(model="von_karman"), "turbulence.model", "dryden"),
    (lambda d: d["turbulence"].update(correlation="some"), "turbulence.correlation", "frozen"),
    (lambda d: d["turbulence"].update(sigma=[1, 1, 1]), "turbulence.sigma", "not both"),
    (
        lambda d: d.update(
            turbulence={"model": "dryden", "sigma": [1, -0.5, 1], "length": [200, 200, 50]}
        ),
        "turbulence.sigma[1]",
        ">= 0",
    ),  # fmt: skip
    (
        lambda d: d.update(
            turbulence={"model": "dryden", "sigma": [1, 1, 1], "length": [200, 200, 0]}
        ),
        "turbulence.length[2]",
        "> 0",
    ),  # fmt: skip
    (
        lambda d: d.update(
            turbulence={"model": "dryden", "sigma": [1, 1, 1], "length": [-200, 200, 50]}
        ),
        "turbulence.length[0]",
        "> 0",
    ),  # fmt: skip
    (lambda d: d["noise"].update(common_fraction=1.5), "noise.common_fraction", "[0, 1]"),
    (lambda d: d["noise"].update(common_fraction=-0.1), "noise.common_fraction", "[0, 1]"),
    (lambda d: d["noise"].update(common_fraction=math.nan), "noise.common_fraction", "finite"),
    (lambda d: d["noise"].update(correlation_time=0.0), "noise.correlation_time", "> 0"),
    (lambda d: d["noise"].update(correlation_time=-3.0), "noise.correlation_time", "> 0"),
    (lambda d: d["noise"].update(model="pink"), "noise.model", "gauss_markov"),
    (lambda d: d["noise"].update(correlation_time="long"), "noise.correlation_time", "number"),
]


@pytest.mark.parametrize(("mutate", "path", "detail"), BAD)
def test_bad_values_name_their_key_path(mutate: Any, path: str, detail: str) -> None:
    d = _windy_dict()
    mutate(d)
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.Scenario.from_dict(d)
    assert exc.value.path == f"scenario.{path}", str(exc.value)
    assert str(exc.value).startswith(f"scenario.{path}") and detail in str(exc.value)


def test_white_noise_keeps_its_correlation_time_unchecked_but_finite() -> None:
    d = _windy_dict()
    d["noise"].update(model="white", correlation_time=0.0)
    uavform.Scenario.from_dict(d)  # unused by white noise
    d["noise"].update(correlation_time=math.inf)
    with pytest.raises(uavform.ConfigError, match=r"noise\.correlation_time: expected a finite"):
        uavform.Scenario.from_dict(d)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: setattr(s.noise, "correlation_time", math.inf),
         "noise.correlation_time: inf must be finite"),
        (lambda s: setattr(s.noise, "common_fraction", math.nan),
         "noise.common_fraction: nan must be finite"),
        (lambda s: setattr(s.wind, "steady", [0.0, 0.0, -math.inf]),
         "wind.steady[2]: -inf must be finite"),
        (lambda s: setattr(s.wind, "gusts", [_core.GustSpec(0.0, 1.0, [math.nan, 0, 0])]),
         "wind.gusts[0].amplitude[0]: nan must be finite"),
        (lambda s: setattr(s.wind, "gusts", [_core.GustSpec(math.inf, 1.0, [0, 0, 0])]),
         "wind.gusts[0].start: inf must be finite"),
        (lambda s: setattr(s.turbulence, "length", [1.0, math.nan, 1.0]),
         "turbulence.length[1]: nan must be finite"),
        (lambda s: setattr(s.turbulence, "altitude", math.inf),
         "turbulence.altitude: inf must be finite"),
    ],
)  # fmt: skip
def test_the_cpp_checks_reject_what_python_cannot_write(edit: Any, message: str) -> None:
    # Non-finite numbers never pass the Python parser; the C++ spec (used from C++ alone)
    # checks them too.
    spec = uavform.Scenario.from_dict(_windy_dict()).to_spec()
    edit(spec)
    with pytest.raises(uavform.ConfigError) as exc:
        spec.validate()
    assert str(exc.value) == message and exc.value.path == message.split(": ")[0]


def test_the_intensity_tables_need_an_altitude_above_ground() -> None:
    spec = uavform.Scenario.from_dict(_windy_dict()).to_spec()
    spec.turbulence.altitude = -10.0
    with pytest.raises(uavform.ConfigError, match=r"^turbulence\.altitude: -10 m .* >= 0"):
        spec.validate()
    spec.turbulence.intensity = _core.TurbulenceIntensity.explicit
    spec.turbulence.sigma, spec.turbulence.length = [1.0, 1.0, 1.0], [9.0, 9.0, 9.0]
    spec.validate()  # explicit sigma and length do not read the tables


def test_a_scenario_below_ground_names_its_trim_altitude_for_the_tables() -> None:
    """The tables are read at the scenario's trim altitude: its error names that key, the
    one the user set (the C++ field above is internal to the spec)."""
    sc = uavform.Scenario.from_dict(_windy_dict())
    sc.trim_altitude = -5.0
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.simulate(sc)
    assert exc.value.path == "trim_altitude" and "intensity tables" in str(exc.value)


def test_turbulence_off_does_not_need_its_sigma_and_length() -> None:
    d = _windy_dict()
    d["turbulence"] = {"model": "none", "sigma": [-1.0, 0, 0], "length": [0, 0, 0]}
    uavform.Scenario.from_dict(d)
    d["turbulence"]["model"] = "dryden"
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.Scenario.from_dict(d)
    assert exc.value.path == "scenario.turbulence.sigma[0]"


@pytest.mark.parametrize(
    ("edit", "path"),
    [
        (lambda sc: setattr(sc.turbulence, "sigma", np.array([-1.0, 1.0, 1.0])),
         "turbulence.sigma[0]"),
        (lambda sc: setattr(sc.turbulence, "intensity", "gale"), "turbulence.intensity"),
        (lambda sc: setattr(sc.noise, "common_fraction", 2.0), "noise.common_fraction"),
        (lambda sc: setattr(sc.wind.gusts[1], "length", 0.0), "wind.gusts[1].length"),
        (lambda sc: setattr(sc.wind, "steady", [0.0, "east", 0.0]), "wind.steady[1]"),
        (lambda sc: sc.wind.gusts.append(3.0), "wind.gusts[2]"),
        # A table intensity would drop the explicit sigma without a word: refused.
        (lambda sc: setattr(sc.turbulence, "intensity", "light"), "turbulence.sigma"),
    ],
)  # fmt: skip
def test_python_edits_are_checked_by_simulate_and_validate(edit: Any, path: str) -> None:
    sc = uavform.Scenario.from_dict(_windy_dict())
    sc.turbulence = Turbulence("dryden", "explicit", np.ones(3), np.array([200.0, 200, 50]))
    edit(sc)
    with pytest.raises(uavform.ConfigError) as exc:
        uavform.simulate(sc)
    assert exc.value.path == path and str(exc.value).startswith(path)
    with pytest.raises(uavform.ConfigError) as exc:
        sc.validate()
    assert exc.value.path == f"scenario.{path}"


# ------------------------------------------------------------------------ Dryden spectra
# Independent reference: the Dryden spectra are the cosine transforms of the
# autocorrelations R_u(r) = σ² exp(−r/L) and R_v(r) = σ² (1 − r/(2L)) exp(−r/L) of the
# gust velocity at separation r, met at r = V τ: Φ(ω) = (2/π) ∫₀^∞ R(V τ) cos(ω τ) dτ.
def _psd_from_autocorrelation(omega: float, V: float, s: float, L: float, lateral: bool) -> float:
    def R(tau: float) -> float:
        r = V * tau
        return s * s * ((1.0 - r / (2.0 * L)) if lateral else 1.0) * math.exp(-r / L)

    if omega == 0.0:
        val, _ = integrate.quad(R, 0.0, math.inf)
    else:
        val, _ = integrate.quad(R, 0.0, math.inf, weight="cos", wvar=omega)
    return 2.0 / math.pi * val


@pytest.mark.parametrize(
    ("V", "sigma", "length"),
    [(38.0, (2.12, 2.12, 1.4), (200.0, 200.0, 50.0)), (25.0, (1.5, 0.7, 3.0), (533.0, 80, 10))],
)
def test_dryden_psd_integrates_to_sigma_squared(V: float, sigma: Any, length: Any) -> None:
    for k in range(3):

        def phi(w: float, k: int = k) -> float:
            return float(uavform.dryden_psd([w], V, sigma, length)[k, 0])

        total, err = integrate.quad(phi, 0.0, math.inf, limit=200)
        assert math.isclose(total, sigma[k] ** 2, rel_tol=1e-6), (k, total, err)


def test_dryden_psd_is_the_transform_of_the_dryden_autocorrelation() -> None:
    V, sigma, length = 38.0, np.array([1.06, 1.06, 0.7]), np.array([200.0, 200.0, 50.0])
    omega = np.array([0.0, 0.05, 0.19, 0.8, 3.0, 12.0])
    psd = uavform.dryden_psd(omega, V, sigma, length)
    assert psd.shape == (3, omega.size) and psd.dtype == np.float64
    for k in range(3):
        for j, w in enumerate(omega):
            ref = _psd_from_autocorrelation(w, V, sigma[k], length[k], lateral=k > 0)
            assert math.isclose(psd[k, j], ref, rel_tol=1e-6, abs_tol=1e-12), (k, w)
    # A scalar frequency is one column.
    assert uavform.dryden_psd(0.19, V, sigma, length).shape == (3, 1)


@pytest.mark.parametrize(
    ("args", "path"),
    [
        (([0.0, -1.0], 38.0, [1, 1, 1], [1, 1, 1]), "omega[1]"),
        (([0.0, math.nan], 38.0, [1, 1, 1], [1, 1, 1]), "omega[1]"),
        (([[0.0]], 38.0, [1, 1, 1], [1, 1, 1]), "omega"),
        ((["fast"], 38.0, [1, 1, 1], [1, 1, 1]), "omega"),
        (([1.0], 0.0, [1, 1, 1], [1, 1, 1]), "airspeed"),
        (([1.0], math.inf, [1, 1, 1], [1, 1, 1]), "airspeed"),
        (([1.0], "38", [1, 1, 1], [1, 1, 1]), "airspeed"),
        (([1.0], 38.0, [1, 1], [1, 1, 1]), "sigma"),
        (([1.0], 38.0, [1, -1, 1], [1, 1, 1]), "sigma[1]"),
        (([1.0], 38.0, [1, 1, 1], [1, 1, 0]), "length[2]"),
        (([1.0], 38.0, [1, 1, 1], [1, math.nan, 1]), "length[1]"),
    ],
)
def test_dryden_psd_rejects_bad_input_naming_the_argument(args: Any, path: str) -> None:
    with pytest.raises(ValueError) as exc:
        uavform.dryden_psd(*args)
    assert isinstance(exc.value, uavform.ConfigError) and exc.value.path == path
    assert str(exc.value).startswith(path)


# ------------------------------------------------------------------------ CLI
@pytest.mark.parametrize("command", ["run", "montecarlo"])
def test_cli_condition_options_set_the_scenario(command: str) -> None:
    extra = ["--runs", "2"] if command == "montecarlo" else []
    args = build_parser().parse_args(
        [command, "paper", "--wind", "0,10,-0.5", "--turbulence", "moderate",
         "--gps-correlation-time", "30", *extra]
    )  # fmt: skip
    sc = scenario_from(args)
    assert np.array_equal(sc.wind.steady, [0.0, 10.0, -0.5])
    assert (sc.turbulence.model, sc.turbulence.intensity) == ("dryden", "moderate")
    assert (sc.noise.model, sc.noise.correlation_time) == ("gauss_markov", 30.0)
    spec = sc.validate().to_spec()
    assert spec.turbulence.intensity == _core.TurbulenceIntensity.moderate
    # Without the options the scenario is the file's.
    plain = scenario_from(build_parser().parse_args([command, "paper_crosswind", *extra]))
    assert plain == uavform.Scenario.builtin("paper_crosswind")


def test_a_variants_intensity_replaces_explicit_sigma_and_length() -> None:
    d = _windy_dict()
    d["turbulence"] = {"model": "dryden", "sigma": [1.0, 1.0, 1.0], "length": [9.0, 9.0, 9.0]}
    base = uavform.Scenario.from_dict(d)
    light = apply_overrides(base, {"turbulence.intensity": "light"}, name="v")
    assert light.turbulence.intensity == "light" and not light.turbulence.sigma.any()
    nested = apply_overrides(base, {"turbulence": {"intensity": "light"}}, name="v")
    assert nested == light
    both = {"turbulence.intensity": "light", "turbulence.sigma": [2.0, 2.0, 2.0]}
    with pytest.raises(ValueError, match=r"turbulence\.sigma: \[2\.0, 2\.0, 2\.0\] is given"):
        apply_overrides(base, both, name="v")


def test_cli_turbulence_replaces_a_files_explicit_sigma_and_length(tmp_path: Path) -> None:
    d = _windy_dict()
    d["turbulence"] = {"model": "dryden", "sigma": [1.0, 1.0, 1.0], "length": [9.0, 9.0, 9.0]}
    path = tmp_path / "explicit.toml"
    uavform.Scenario.from_dict(d).to_toml(path)
    sc = scenario_from(build_parser().parse_args(["run", str(path), "--turbulence", "light"]))
    assert sc.turbulence.intensity == "light"
    assert not sc.turbulence.sigma.any() and not sc.turbulence.length.any()
    sc.validate()


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--wind", "1,2"],
        ["run", "--wind", "1,2,east"],
        ["run", "--wind", "1,nan,0"],
        ["run", "--turbulence", "severe"],
        ["run", "--gps-correlation-time", "soon"],
    ],
)
def test_cli_rejects_bad_condition_options(argv: list[str], capsys: Any) -> None:
    with pytest.raises(SystemExit) as exc:
        build_parser().parse_args(argv)
    assert exc.value.code == 2
    assert argv[1] in capsys.readouterr().err


def test_cli_run_names_the_conditions(capsys: Any) -> None:
    from uavform.cli import main

    code = main(["run", "paper_crosswind", "--noise", "0", "--gps-correlation-time", "20"])
    out = capsys.readouterr().out
    assert code == 0 and "Conditions: wind (-8.22144, 5.6928, 0) m/s" in out
    assert "gauss_markov position error, tau 20 s" in out
    main(["run", "--noise", "0"])
    assert "Conditions" not in capsys.readouterr().out


def test_cli_bad_correlation_time_is_a_bad_input_exit(capsys: Any) -> None:
    from uavform.cli import main

    assert main(["run", "--gps-correlation-time", "-5"]) == 2
    assert "noise.correlation_time: -5 must be > 0" in capsys.readouterr().err


# ------------------------------------------------------------------------ Monte Carlo paths
def test_monte_carlo_variants_reach_every_new_field() -> None:
    base = uavform.Scenario.from_dict(_windy_dict())
    base.turbulence.intensity = "light"
    cases: list[tuple[dict[str, Any], Any]] = [
        ({"turbulence.intensity": "moderate"},
         lambda s: s.turbulence.intensity == _core.TurbulenceIntensity.moderate),
        ({"turbulence.correlation": "frozen"},
         lambda s: s.turbulence.correlation == _core.TurbulenceCorrelation.frozen),
        ({"turbulence.model": "none"}, lambda s: s.turbulence.model == _core.TurbulenceModel.none),
        ({"turbulence": {"intensity": "explicit", "sigma": [1, 2, 3], "length": [4, 5, 6]}},
         lambda s: list(s.turbulence.sigma) == [1, 2, 3]
         and list(s.turbulence.length) == [4, 5, 6]),
        ({"noise.common_fraction": 0.8}, lambda s: s.noise.common_fraction == 0.8),
        ({"noise.model": "white"}, lambda s: s.noise.model == _core.NoiseModel.white),
        ({"noise.correlation_time": 120.0}, lambda s: s.noise.correlation_time == 120.0),
        ({"wind.steady": [0, 10, 0]}, lambda s: list(s.wind.steady) == [0, 10, 0]),
        ({"wind.steady[2]": -1.5}, lambda s: s.wind.steady[2] == -1.5),
        ({"wind.gusts[1].length": 50.0}, lambda s: s.wind.gusts[1].length == 50.0),
        ({"wind.gusts[0].amplitude": [0, 0, 7]},
         lambda s: list(s.wind.gusts[0].amplitude) == [0, 0, 7]),
        ({"wind.gusts": [{"start": 3.0, "length": 9.0, "amplitude": [1, 0, 0]}]},
         lambda s: len(s.wind.gusts) == 1 and s.wind.gusts[0].start == 3.0),
        ({"wind.gusts": []}, lambda s: s.wind.gusts == []),
    ]  # fmt: skip
    for overrides, check in cases:
        sc = apply_overrides(base, overrides)
        assert check(sc.to_spec()), overrides
        assert not check(base.to_spec()), overrides  # the variant changed something
    # A still-air base: the wind of a variant.
    sc = apply_overrides(uavform.Scenario.paper(), {"wind.steady": [0, 10, 0]})
    assert list(sc.to_spec().wind.steady) == [0, 10, 0]


@pytest.mark.parametrize(
    ("overrides", "needle"),
    [
        ({"noise.common_fraction": 1.2}, "noise.common_fraction"),
        ({"turbulence.intensity": "severe"}, "turbulence.intensity"),
        ({"wind.gusts[0].length": -1.0}, "wind.gusts[0].length"),
        ({"wind.gusts[5].length": 1.0}, "out of range"),
        # The base reads the moderate tables: its sigma and length cannot be set alone.
        ({"turbulence.sigma": [5.0, 5.0, 5.0]}, "turbulence.sigma: [5.0, 5.0, 5.0] is given"),
        ({"turbulence.length": [9.0, 9.0, 9.0]}, "set intensity = 'explicit' to use them"),
        (
            {"turbulence": {"intensity": "explicit", "sigma": [1, -1, 1], "length": [1, 1, 1]}},
            "turbulence.sigma[1]",
        ),
    ],
)
def test_bad_monte_carlo_variants_name_the_field(overrides: dict[str, Any], needle: str) -> None:
    base = uavform.Scenario.from_dict(_windy_dict())
    with pytest.raises(ValueError, match=re_escape(needle)):
        apply_overrides(base, overrides, name="v")


def re_escape(s: str) -> str:
    import re

    return re.escape(s)
