"""The design map (docs/design.md, "The design map"): each column against the function it
comes from, the expected formation error against 200-run Monte Carlo studies at three grid
points, the pick under constraints, and the command line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import uavform
from steady_state import CHI, in_formation, mean_interval
from uavform import Scenario
from uavform.scenario import Leader


@pytest.fixture(scope="module")
def gm() -> Scenario:
    """The paper formation in its slots under a Gauss–Markov GPS error (σ 1 m, 20 s)."""
    sc = in_formation("linear", "off", 1.0, duration=300.0)
    sc.noise.model, sc.noise.correlation_time = "gauss_markov", 20.0
    return sc


@pytest.fixture(scope="module")
def grid(gm: Scenario) -> uavform.DesignMap:
    return uavform.design_map(gm, gamma=[3.0, 6.0, 12.0, 30.0], weight_scale=[0.5, 1.0, 2.0])


def test_each_column_is_the_function_it_comes_from(gm: Scenario, grid: uavform.DesignMap) -> None:
    ds = grid.dataset
    assert dict(ds.sizes) == {"gamma": 4, "weight_scale": 3}
    at = ds.sel(gamma=6.0, weight_scale=1.0)
    rep = uavform.analyze_stability(gm, sampled=True)
    assert float(at["margin"]) == pytest.approx(rep.max_real_part, rel=1e-12)
    assert float(at["time_constant"]) == pytest.approx(-1.0 / rep.max_real_part)
    assert float(at["delay_margin"]) == pytest.approx(uavform.delay_margin(gm).tau, rel=1e-9)
    P = uavform.noise_covariance(gm)
    assert float(at["formation_error"]) == pytest.approx(P.formation_error, rel=1e-12)
    assert float(at["slot_error"]) == pytest.approx(math.sqrt(np.mean(P.slot_error**2)))
    assert float(at["ms_radius"]) == pytest.approx(math.exp(2 * rep.max_real_part * gm.dt))
    # γ = 30 at the paper's weights and above outruns the inner loop (docs/stability.md):
    # not stable, no errors there
    far = ds.sel(gamma=30.0, weight_scale=[1.0, 2.0])
    assert not bool(far["stable"].any())
    assert bool(np.isnan(far["formation_error"]).all()) and bool(
        np.isnan(far["delay_margin"]).all()
    )
    scaled = gm.copy()
    scaled.guidance.gamma, scaled.topology = 3.0, gm.topology.scaled(2.0)
    m = uavform.analyze_stability(scaled, sampled=True).max_real_part
    assert float(ds["margin"].sel(gamma=3.0, weight_scale=2.0)) == pytest.approx(m, rel=1e-12)


def test_best_meets_its_constraints_and_nothing_feasible_is_better(
    grid: uavform.DesignMap,
) -> None:
    ds = grid.dataset
    for cons in [{}, {"min_delay_margin": 3.0}, {"min_margin": 0.05, "max_error": 10.0}]:
        b = grid.best(**cons)
        pt = ds.sel(gamma=b["gamma"], weight_scale=b["weight_scale"])
        assert bool(pt["stable"])
        if "min_delay_margin" in cons:
            assert b["delay_margin"] >= cons["min_delay_margin"]
        if "min_margin" in cons:
            assert -b["margin"] >= cons["min_margin"]
        ok = grid.feasible(**cons).values
        errs = ds["formation_error"].values[ok]
        assert b["formation_error"] == pytest.approx(errs.min())
    with pytest.raises(ValueError, match="no design"):
        grid.best(max_error=1e-6)
    assert grid.best(objective="-delay_margin")["delay_margin"] == pytest.approx(
        float(ds["delay_margin"].max())
    )


@pytest.mark.parametrize(("gamma", "scale"), [(6.0, 1.0), (3.0, 2.0), (12.0, 0.5)])
def test_formation_error_against_200_monte_carlo_runs(
    gm: Scenario, grid: uavform.DesignMap, gamma: float, scale: float
) -> None:
    """Each run's steady-state error is the RMS formation error over its last quarter
    (225–300 s); its square's mean over 200 independent runs estimates E[E²], whose root the
    map gives: the normal interval over runs, 95 % family-wise over the three points
    (Bonferroni)."""
    pt = grid.dataset.sel(gamma=gamma, weight_scale=scale)
    assert float(pt["time_constant"]) < 60.0  # stationary by 225 s
    sc = gm.copy()
    sc.guidance.gamma, sc.topology = gamma, gm.topology.scaled(scale)
    mc = uavform.monte_carlo(sc, runs=200, seed=2026, workers=2)
    lo, hi = mean_interval(np.asarray(mc.runs["steady_state_error"]) ** 2, 1 - 0.05 / 3)
    assert lo <= float(pt["formation_error"]) ** 2 <= hi, (
        lo,
        float(pt["formation_error"]) ** 2,
        hi,
    )


def test_overrides_and_the_leader_gain_axis(gm: Scenario) -> None:
    one = uavform.design_map(gm, [6.0], [1.0], delay=False)
    two = uavform.design_map(gm, [6.0], [1.0], delay=False, noise__position_std=2.0)
    assert bool(np.isnan(one["delay_margin"]).all())
    e1, e2 = float(one["formation_error"][0, 0]), float(two["formation_error"][0, 0])
    assert e2 == pytest.approx(2.0 * e1, rel=1e-9)  # the loop is linear in the noise
    led = gm.copy()
    v = led.trim_airspeed
    vel = [v * math.cos(CHI), v * math.sin(CHI), 0.0]
    led.guidance.leader = Leader([0.0, 0, 500], vel, [0.1, 0, 0, 0, 0])
    m = uavform.design_map(led, [6.0], [1.0], leader_gain=[0.05, 0.1, 0.4], delay=False)
    assert dict(m.dataset.sizes) == {"gamma": 1, "weight_scale": 1, "leader_gain": 3}
    b = uavform.critical_leader_gain(led)
    assert b is not None
    stable = m["stable"].values.ravel()
    assert list(stable) == [g < b for g in (0.05, 0.1, 0.4)]
    with pytest.raises(ValueError, match="leader_gain"):
        uavform.design_map(gm, [6.0], [1.0], leader_gain=[0.1])
    with pytest.raises(ValueError, match="weight_scale"):
        uavform.design_map(gm, [6.0], [0.0])
    with pytest.raises(ValueError, match="unknown override"):
        uavform.design_map(gm, [6.0], [1.0], no__such=1)


def test_the_plot_marks_the_designs(grid: uavform.DesignMap, tmp_path) -> None:
    fig = grid.plot(min_delay_margin=3.0, path=str(tmp_path / "map.png"))
    assert (tmp_path / "map.png").stat().st_size > 10_000
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["scenario's design", "best under constraints", "stability boundary",
                      "min delay margin 3.0 s"]  # fmt: skip


def test_the_command_line(tmp_path, capsys) -> None:
    from uavform.cli import main

    assert main(["design", "paper", "--gamma", "4:8:2", "--weight-scale", "1", "--no-delay",
                 "--json"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert len(out["grid"]) == 2 and out["best"]["gamma"] in (4.0, 8.0)
    assert main(["design", "paper", "--gamma", "6", "--weight-scale", "1", "--no-delay",
                 "--max-error", "1e-9"]) == 1  # fmt: skip
    assert "no design" in capsys.readouterr().out
    assert main(["design", "paper", "--gamma", "a:b", "--weight-scale", "1"]) == 2
    assert main(["covariance", "paper", "--loss", "0.3", "--json"]) == 0
    cov = json.loads(capsys.readouterr().out)
    assert cov["loss"] == pytest.approx(0.3) and cov["formation_error"] > 0.0
