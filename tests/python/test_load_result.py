"""Saved results load back (docs/api.md, "Result files"): ``uavform.load_result`` and the
``from_netcdf`` classmethods give back a run or a study equal to what was saved — every array
bit for bit with its dtype and shape, every scalar with its type (None included), the scenario
``==`` — refuse what they cannot read with a message naming the file, and ``uavform plot``
draws either kind."""

from __future__ import annotations

import dataclasses
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import uavform
from uavform import MonteCarloResult, SimulationResult, load_result
from uavform.cli import main
from uavform.montecarlo.schema import METRICS

xr = pytest.importorskip("xarray")
netCDF4 = pytest.importorskip("netCDF4")
pd = pytest.importorskip("pandas")


# ---------------------------------------------------------------- equality, field by field
def assert_same_array(a: Any, b: Any, what: str) -> None:
    assert isinstance(a, np.ndarray) and isinstance(b, np.ndarray), what
    assert a.dtype == b.dtype, f"{what}: dtype {a.dtype} != {b.dtype}"
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), f"{what}: values differ"


def assert_same_value(a: Any, b: Any, what: str) -> None:
    """Scalars and objects: the same type (an np.float64 is not a float here) and ==."""
    assert type(a) is type(b), f"{what}: {type(a).__name__} != {type(b).__name__}"
    assert a == b, f"{what}: {a!r} != {b!r}"


def assert_same_run(a: SimulationResult, b: SimulationResult) -> None:
    """Every field of the dataclass, whatever fields it has."""
    for f in dataclasses.fields(SimulationResult):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            assert_same_array(x, y, f.name)
        elif f.name == "link_stats":
            assert type(x) is type(y) and list(x) == list(y), f.name
            for col in x:
                assert_same_array(np.asarray(x[col]), np.asarray(y[col]), f"link_stats.{col}")
        else:
            assert_same_value(x, y, f.name)


def _optional_array(a: Any, b: Any, what: str) -> None:
    assert (a is None) == (b is None), what
    if a is not None:
        assert_same_array(a, b, what)


def assert_same_study(a: MonteCarloResult, b: MonteCarloResult) -> None:
    assert_same_value(a.warnings, b.warnings, "warnings")
    for name in ("scenario", "variants", "variant_names", "variant_hashes", "seed",
                 "requested_runs", "resumed", "interrupted", "version", "complete",
                 "finished", "n"):  # fmt: skip
        assert_same_value(getattr(a, name), getattr(b, name), name)
    assert_same_array(a.run_index, b.run_index, "run_index")
    assert_same_array(a.status, b.status, "status")
    for m in (*METRICS, "rms_slot_error"):
        assert_same_array(a.metric(m), b.metric(m), m)
    for name in ("series_time", "formation_error_series", "slot_error_series"):
        _optional_array(getattr(a, name), getattr(b, name), name)
    pd.testing.assert_frame_equal(a.runs, b.runs, check_exact=True)
    pd.testing.assert_frame_equal(a.summary, b.summary, check_exact=True)


# ---------------------------------------------------------------- runs and studies
def _short(duration: float, record_every: int = 10) -> uavform.Scenario:
    sc = uavform.Scenario.paper()
    sc.duration = duration
    sc.record_every = record_every
    return sc


@pytest.fixture(scope="module")
def plain() -> SimulationResult:
    """Still air, the ideal radio; a seed beyond the int64 range."""
    return uavform.simulate(_short(10.0), seed=2**64 - 1)


@pytest.fixture(scope="module")
def diverged() -> SimulationResult:
    sc = _short(200.0, 20)
    sc.noise.position_std = 0.0
    sc.guidance.gamma = -6.0  # the printed sign of Eq. (2): the formation flies apart
    return uavform.simulate(sc)


@pytest.fixture(scope="module")
def radio() -> SimulationResult:
    """A lossy, late radio, a UAV lost midway and a steady wind: the network's and the air's
    fields all non-trivial."""
    d = _short(6.0, 5).to_dict()
    d["comm"] = {"period": 0.04, "delay": 0.06, "loss": 0.3}
    d["events"] = [{"time": 2.0, "kind": "uav_lost", "uav": 1}]
    d["wind"] = {"steady": [3.0, -2.0, 0.0]}
    return uavform.simulate(uavform.Scenario.from_dict(d), seed=3)


@pytest.fixture(scope="module")
def study() -> MonteCarloResult:
    variants = {"off": {"sync.mode": "off"}, "estimator": {"sync.mode": "estimator"}}
    return uavform.monte_carlo(_short(20.0), 3, seed=4, variants=variants, keep_series=5,
                               workers=2, progress=False)  # fmt: skip


def test_the_runs_are_what_they_should_exercise(
    plain: SimulationResult, diverged: SimulationResult, radio: SimulationResult
) -> None:
    assert plain.status == "ok" and plain.seed >= 2**63 and plain.diverged_at is None
    assert len(plain.link_stats) == 0 and not np.any(plain.wind)
    # 10 s is shorter than the paper formation's time constant: a finding to carry along.
    assert [f.code for f in plain.warnings] == ["marginal_stability"]
    assert diverged.status == "diverged" and diverged.diverged_uav is not None
    assert diverged.settling_time is None and diverged.steady_state_error is None
    assert diverged.reason and diverged.diverged_at is not None
    assert not radio.active.all() and np.isnan(radio.message_age).any()
    assert len(radio.link_stats) > 0 and radio.link_stats["lost"].sum() > 0
    assert np.any(radio.wind) and not np.array_equal(radio.ground_speed, radio.airspeed)


@pytest.mark.parametrize("which", ["plain", "diverged", "radio"])
def test_a_run_loads_back_equal(which: str, request: pytest.FixtureRequest, tmp_path: Path) -> None:
    r: SimulationResult = request.getfixturevalue(which)
    path = tmp_path / "run.nc"
    r.to_netcdf(path)
    back = load_result(path)
    assert isinstance(back, SimulationResult)
    assert_same_run(r, back)
    assert_same_run(r, SimulationResult.from_netcdf(str(path)))
    # What it reads back it writes back the same: a second generation equals the first.
    back.to_netcdf(tmp_path / "again.nc")
    assert_same_run(r, load_result(tmp_path / "again.nc"))  # type: ignore[arg-type]


def test_the_equality_helper_sees_one_ulp_and_a_none(plain: SimulationResult) -> None:
    pos = plain.position.copy()
    pos[3, 2, 1] = np.nextafter(pos[3, 2, 1], np.inf)
    with pytest.raises(AssertionError, match="position"):
        assert_same_run(plain, dataclasses.replace(plain, position=pos))
    with pytest.raises(AssertionError, match="settling_time"):
        assert_same_run(plain, dataclasses.replace(plain, settling_time=-1.0))
    with pytest.raises(AssertionError, match="steady_state_error"):
        sse = np.float64(plain.steady_state_error)  # the same number, another type
        assert_same_run(plain, dataclasses.replace(plain, steady_state_error=sse))
    with pytest.raises(AssertionError, match="active"):
        assert_same_run(plain, dataclasses.replace(plain, active=plain.active.astype(np.int8)))


def test_a_study_loads_back_equal(study: MonteCarloResult, tmp_path: Path) -> None:
    assert study.series_time is not None and study.complete
    path = tmp_path / "mc.nc"
    study.to_netcdf(path)
    back = load_result(path)
    assert isinstance(back, MonteCarloResult)
    assert_same_study(study, back)
    assert_same_study(study, MonteCarloResult.from_netcdf(path))


def test_a_resumed_study_without_series_loads_back_equal(tmp_path: Path) -> None:
    sc = _short(10.0)
    uavform.monte_carlo(sc, 2, seed=1, checkpoint=tmp_path / "c", progress=False)
    mc = uavform.monte_carlo(sc, 3, seed=1, checkpoint=tmp_path / "c", progress=False)
    assert mc.resumed == 2 and mc.series_time is None
    mc.to_netcdf(tmp_path / "mc.nc")
    assert_same_study(mc, load_result(tmp_path / "mc.nc"))  # type: ignore[arg-type]


def test_the_files_name_their_kind_and_format_version(
    plain: SimulationResult, study: MonteCarloResult, tmp_path: Path
) -> None:
    plain.to_netcdf(tmp_path / "run.nc")
    study.to_netcdf(tmp_path / "mc.nc")
    with netCDF4.Dataset(tmp_path / "run.nc") as f:
        assert f.getncattr("uavform_kind") == "simulation"
        assert f.getncattr("uavform_format_version") == 1
    with netCDF4.Dataset(tmp_path / "mc.nc") as f:
        assert f.getncattr("uavform_kind") == "monte_carlo"
        assert f.getncattr("uavform_format_version") == 1


def test_files_from_before_the_format_version_still_load(
    radio: SimulationResult, study: MonteCarloResult, tmp_path: Path
) -> None:
    """A file written before the kind and version attributes existed has the same layout."""
    for result, name in ((radio, "run.nc"), (study, "mc.nc")):
        path = tmp_path / name
        result.to_netcdf(path)
        with netCDF4.Dataset(path, "a") as f:
            f.delncattr("uavform_kind")
            f.delncattr("uavform_format_version")
        back = load_result(path)
        assert type(back) is type(result)
        if isinstance(result, SimulationResult):
            assert_same_run(result, back)  # type: ignore[arg-type]
        else:
            assert_same_study(result, back)  # type: ignore[arg-type]


# ---------------------------------------------------------------- refusals
def _set_attr(path: Path, name: str, value: Any) -> None:
    with netCDF4.Dataset(path, "a") as f:
        f.setncattr(name, value)


@pytest.fixture()
def run_file(plain: SimulationResult, tmp_path: Path) -> Path:
    path = tmp_path / "run.nc"
    plain.to_netcdf(path)
    return path


def test_a_netcdf_file_not_from_uavform_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "other.nc"
    xr.Dataset({"temperature": ("x", np.arange(3.0))}).to_netcdf(path)
    with pytest.raises(ValueError, match=r"other\.nc: not a uavform result file"):
        load_result(path)
    for cls in (SimulationResult, MonteCarloResult):
        with pytest.raises(ValueError, match=r"other\.nc: not a uavform result file"):
            cls.from_netcdf(path)


def test_a_file_that_is_not_netcdf_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "notes.nc"
    path.write_text("position = 3\n")
    with pytest.raises(ValueError, match=r"notes\.nc: not a netCDF file"):
        load_result(path)
    with pytest.raises(FileNotFoundError, match=r"missing\.nc"):
        load_result(tmp_path / "missing.nc")
    with pytest.raises(IsADirectoryError, match="a directory"):
        load_result(tmp_path)


def test_a_newer_format_version_is_refused(run_file: Path) -> None:
    _set_attr(run_file, "uavform_format_version", 2)
    with pytest.raises(ValueError, match=r"run\.nc: a single run .* format version 2.* up to 1"):
        load_result(run_file)


@pytest.mark.parametrize("version", ["1", 0, 1.5])
def test_a_malformed_format_version_is_refused(run_file: Path, version: Any) -> None:
    _set_attr(run_file, "uavform_format_version", version)
    with pytest.raises(ValueError, match=r"run\.nc: uavform_format_version = .* integer >= 1"):
        load_result(run_file)


def test_an_unknown_kind_is_refused(run_file: Path) -> None:
    _set_attr(run_file, "uavform_kind", "flight_log")
    with pytest.raises(ValueError, match=r"run\.nc: a uavform file of kind 'flight_log'"):
        load_result(run_file)


def test_each_reader_refuses_the_other_kind(
    run_file: Path, study: MonteCarloResult, tmp_path: Path
) -> None:
    mc_file = tmp_path / "mc.nc"
    study.to_netcdf(mc_file)
    with pytest.raises(ValueError, match=r"run\.nc: holds a single run .*, not a Monte Carlo"):
        MonteCarloResult.from_netcdf(run_file)
    with pytest.raises(ValueError, match=r"mc\.nc: holds a Monte Carlo study .*, not a single"):
        SimulationResult.from_netcdf(mc_file)


def test_an_incomplete_file_is_refused_naming_what_it_lacks(run_file: Path, tmp_path: Path) -> None:
    ds = xr.load_dataset(run_file, decode_times=False, decode_timedelta=False)
    ds.drop_vars("position").to_netcdf(tmp_path / "cut.nc")
    with pytest.raises(ValueError, match=r"cut\.nc: variable 'position' missing"):
        load_result(tmp_path / "cut.nc")
    ds.transpose("uav", "time", "axis", "pair").to_netcdf(tmp_path / "turned.nc")
    with pytest.raises(ValueError, match=r"turned\.nc: variable 'position' has dimensions"):
        load_result(tmp_path / "turned.nc")
    _set_attr(run_file, "status", "crashed")
    with pytest.raises(ValueError, match=r"run\.nc: status = 'crashed' must be 'ok' or"):
        load_result(run_file)
    _set_attr(run_file, "status", "ok")
    _set_attr(run_file, "scenario_toml", "duration = 'long'\n")
    with pytest.raises(ValueError, match=r"run\.nc: the stored scenario .* does not load"):
        load_result(run_file)
    with netCDF4.Dataset(run_file, "a") as f:
        f.delncattr("seed")
    with pytest.raises(ValueError, match=r"run\.nc: attribute 'seed' missing"):
        load_result(run_file)


# ---------------------------------------------------------------- uavform plot
def _check_png(path: Path) -> None:
    """A PNG (its signature and header) of a figure's size with something drawn on it."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path.name
    width, height = struct.unpack(">II", data[16:24])
    assert 400 <= width <= 3000 and 300 <= height <= 3000, (path.name, width, height)
    assert len(data) > 5000, path.name
    img = pytest.importorskip("matplotlib.image").imread(path)
    drawn = np.any(img[..., :3] < 0.9, axis=-1).mean()
    assert drawn > 0.005, (path.name, drawn)


def test_cli_plots_a_saved_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`uavform run --out` then `uavform plot`: the figures of a single run; the file loads
    back to the run simulated here (same scenario, same seed)."""
    sc = _short(10.0)
    sc.to_toml(tmp_path / "short.toml")
    nc = tmp_path / "run.nc"
    assert main(["run", str(tmp_path / "short.toml"), "--seed", "7", "--out", str(nc)]) == 0
    assert_same_run(uavform.simulate(sc, seed=7), load_result(nc))  # type: ignore[arg-type]
    capsys.readouterr()
    assert main(["plot", str(nc), "--out", str(tmp_path / "fig")]) == 0
    kinds = ("formation_error", "trajectory_3d", "shape", "altitude", "slot_error", "airspeed",
             "flight_path_angle", "course", "pitch", "bank")  # fmt: skip
    names = {f"{k}.png" for k in kinds}
    assert {p.name for p in (tmp_path / "fig").iterdir()} == names
    for name in sorted(names):
        _check_png(tmp_path / "fig" / name)
    assert capsys.readouterr().out.count("wrote ") == len(names)


def test_cli_plots_a_diverged_run_and_a_study(
    diverged: SimulationResult, study: MonteCarloResult, tmp_path: Path
) -> None:
    diverged.to_netcdf(tmp_path / "run.nc")
    assert main(["plot", str(tmp_path / "run.nc"), "--out", str(tmp_path / "run")]) == 0
    _check_png(tmp_path / "run" / "formation_error.png")
    study.to_netcdf(tmp_path / "mc.nc")
    assert main(["plot", str(tmp_path / "mc.nc"), "--out", str(tmp_path / "mc")]) == 0
    names = sorted(p.name for p in (tmp_path / "mc").iterdir())
    assert names == ["monte_carlo_formation_error.png", "monte_carlo_summary.png"]
    for name in names:
        _check_png(tmp_path / "mc" / name)


def test_cli_plot_refuses_a_file_that_is_neither(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "other.nc"
    xr.Dataset({"temperature": ("x", np.arange(3.0))}).to_netcdf(path)
    assert main(["plot", str(path), "--out", str(tmp_path / "fig")]) == 2
    err = capsys.readouterr().err
    assert "uavform plot: error:" in err and "other.nc: not a uavform result file" in err
    assert not (tmp_path / "fig").exists()  # refused before anything is written


def test_an_incomplete_study_is_refused_naming_what_it_lacks(
    study: MonteCarloResult, tmp_path: Path
) -> None:
    study.to_netcdf(tmp_path / "mc.nc")
    ds = xr.load_dataset(tmp_path / "mc.nc", decode_times=False, decode_timedelta=False)
    ds.drop_vars("slot_error").to_netcdf(tmp_path / "cut.nc")
    with pytest.raises(ValueError, match=r"cut\.nc: variable 'slot_error' missing"):
        load_result(tmp_path / "cut.nc")
    with netCDF4.Dataset(tmp_path / "mc.nc", "a") as f:
        f.delncattr("variants_json")
    with pytest.raises(ValueError, match=r"mc\.nc: attribute 'variants_json' missing"):
        load_result(tmp_path / "mc.nc")
