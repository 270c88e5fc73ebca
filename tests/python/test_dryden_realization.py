"""The simulator's Dryden turbulence against its spectra (docs/wind.md): the recorded wind of a
long run, resolved into the along-course, right and up components, has Welch spectra (scipy)
within 15 % of the one-sided temporal spectra of uavform.dryden_psd at three frequencies
spanning the band, and the variance of each component is σ² (to the sampling error of a run
of this length). Both for turbulence drawn per UAV and for the field frozen in the air mass,
which is drawn on a grid 200 times finer than its shortest scale length and
interpolated between the samples (docs/wind.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import uavform
from documented_streams import domain_key, normals
from scipy import signal

DT_RECORD = 0.4  # s (record_every = 20 at dt = 0.02 s)


# Per correlation: σ, L, the run's length and the lower bound of the variance's tolerance.
# `independent`: five realizations. `frozen`: the UAVs' along-track fields mixed across the
# formation (docs/wind.md; each UAV's wind keeps the Dryden spectrum, the five strongly
# correlated), with lengths whose grid (min L / 200 = 1 m) is coarser than the path flown per
# step (0.76 m), run longer for the same sampling error (about 1.3 %).
CASES = {
    "independent": (np.array([1.5, 1.2, 1.0]), np.array([200.0, 150.0, 50.0]), 40_000.0),
    "frozen": (np.array([1.5, 1.2, 1.0]), np.array([300.0, 300.0, 200.0]), 100_000.0),
}


def _turbulent(
    sigma: np.ndarray, length: np.ndarray, correlation: str, duration: float
) -> uavform.Scenario:
    """The paper scenario on the point mass (its ground motion ignores the air: a straight,
    steady course), without noise, in Dryden turbulence of explicit σ and L."""
    sc = uavform.Scenario.paper()
    sc.plant = "point_mass"
    sc.noise.position_std = 0.0
    sc.turbulence.model = "dryden"
    sc.turbulence.sigma = sigma
    sc.turbulence.length = length
    sc.turbulence.correlation = correlation
    sc.duration = duration
    return sc


def _along_right_up(r: uavform.SimulationResult, keep: np.ndarray) -> list[np.ndarray]:
    """The recorded wind of the rows `keep` resolved along each UAV's course, to its right and
    up (the course through the air: there is no steady wind), each (rows, UAVs)."""
    w, chi = r.wind[keep], r.course[keep]
    c, s = np.cos(chi), np.sin(chi)
    return [w[..., 0] * c + w[..., 1] * s, -w[..., 0] * s + w[..., 1] * c, w[..., 2]]


@pytest.fixture(scope="module", params=sorted(CASES))
def case(request: pytest.FixtureRequest) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """σ, L, the speed that turns the spatial spectra into temporal ones, and (3, UAVs,
    samples): u, v, w of the turbulence at each UAV of a long run. The filters run in time at
    the trim airspeed for `independent`; a UAV crosses the frozen field at its own speed
    through the air (here its ground speed: there is no steady wind), about 40 m/s."""
    sigma, length, duration = CASES[request.param]
    sc = _turbulent(sigma, length, request.param, duration)
    sc.record_every = 20
    r = uavform.simulate(sc, seed=11)
    assert r.status == "ok"
    keep = r.time >= 100.0  # after the formation has settled onto its course
    u, v, w_up = _along_right_up(r, keep)
    speed = sc.trim_airspeed if request.param == "independent" else r.ground_speed[keep].mean()
    return sigma, length, speed, np.stack([u, v, w_up]).transpose(0, 2, 1)


def test_each_component_has_variance_sigma_squared(case: tuple) -> None:
    sigma, _, _, components = case
    var = components.var(axis=2).mean(axis=1)
    # Five realizations of 40,000 s of a process with correlation times L/V of 1.3–5.3 s, or
    # one of 100,000 s at 5.3–7.9 s: the sampling error of the variance is about 1 %.
    np.testing.assert_allclose(var, sigma**2, rtol=0.04)


def test_welch_spectra_match_the_dryden_forms(case: tuple) -> None:
    sigma, length, speed, components = case
    fs = 1.0 / DT_RECORD
    f, pxx = signal.welch(components, fs=fs, nperseg=2048, axis=-1)  # one-sided, per Hz
    pxx = pxx.mean(axis=1)  # over the five UAVs
    phi = uavform.dryden_psd(2 * np.pi * f[1:], speed, sigma, length)  # per rad/s
    expected = 2 * np.pi * phi  # per Hz
    for f0 in (0.01, 0.05, 0.2):  # below, at and above the corners V/(2πL) = 0.02–0.12 Hz
        band = (f[1:] >= f0 / 1.15) & (f[1:] <= f0 * 1.15)
        measured = pxx[:, 1:][:, band].mean(axis=1)
        model = expected[:, band].mean(axis=1)
        np.testing.assert_allclose(measured, model, rtol=0.15, err_msg=f"at {f0} Hz")


def test_per_uav_turbulence_has_variance_sigma_squared_within_two_percent() -> None:
    """The filters of `independent` turbulence in the simulator, with scale lengths short
    enough (correlation times L/V of 0.26–0.53 s) that five UAVs over 20,000 s pin the variance
    to about 0.3 %: each component's variance is σ² within 2 %. (The frozen field above is one
    realization of long scale lengths, whose sampling error is about 1.3 %.)"""
    sigma, length = np.array([1.5, 1.2, 1.0]), np.array([20.0, 15.0, 10.0])
    sc = _turbulent(sigma, length, "independent", 20_000.0)
    sc.record_every = 5
    r = uavform.simulate(sc, seed=12)
    assert r.status == "ok"
    var = np.array([x.var(axis=0).mean() for x in _along_right_up(r, r.time >= 100.0)])
    np.testing.assert_allclose(var, sigma**2, rtol=0.02)


@pytest.mark.parametrize("length_w", [0.005, 0.001, 1e-4])
def test_scale_lengths_far_below_the_step_keep_variance_sigma_squared(length_w: float) -> None:
    """A second-order filter whose time constant L/V is hundreds to tens of thousands of
    times shorter than the step (V dt / L of 150 to 7,600) is white at the step, and its
    samples still have variance σ². (The exponential of the Van Loan block held e^(V dt / L):
    it lost precision past V dt / L ≈ 400 and overflowed past 709, NaN winds in a run that
    reported ok.)"""
    sigma, length = np.array([1.0, 2.0, 3.0]), np.array([50.0, 50.0, length_w])
    sc = _turbulent(sigma, length, "independent", 2_000.0)
    r = uavform.simulate(sc, seed=13)
    assert r.status == "ok" and np.isfinite(r.wind).all()
    w_up = r.wind[r.time >= 100.0, :, 2]
    np.testing.assert_allclose(w_up.var(axis=0).mean(), sigma[2] ** 2, rtol=0.03)
    # White: no correlation from one step to the next.
    lag1 = np.mean([np.corrcoef(x[:-1], x[1:])[0, 1] for x in w_up.T])
    assert abs(lag1) < 0.02


TURBULENCE_DOMAIN = 0x5475726275  # "Turbu" (docs/montecarlo.md)


def test_per_uav_turbulence_starts_from_its_documented_stream() -> None:
    """The wind at t = 0 of `independent` turbulence, from docs/montecarlo.md's stream of UAV i
    (its key mixed with the turbulence's domain, normals by the polar method) and docs/wind.md's
    stationary start in closed form: u = σ_u ξ_0 along the UAV's course, and for the
    second-order filters P = diag(π/(4a³), π/(4a)), C = K a² (1, √3/a) give
    v = σ_v (ξ_1 + √3 ξ_2)/2 to the right of it and w = σ_w (ξ_3 + √3 ξ_4)/2 up."""
    sigma, length = np.array([1.5, 1.2, 1.0]), np.array([200.0, 150.0, 50.0])
    sc = _turbulent(sigma, length, "independent", 1.0)
    seed, root3 = 5, math.sqrt(3.0)
    r = uavform.simulate(sc, seed=seed)
    for i, uav in enumerate(sc.uavs):
        xi = normals(domain_key(TURBULENCE_DOMAIN, seed, 0, i), 5)
        u = sigma[0] * xi[0]
        v = sigma[1] * (xi[1] + root3 * xi[2]) / 2.0
        w = sigma[2] * (xi[3] + root3 * xi[4]) / 2.0
        c, s = math.cos(uav.course), math.sin(uav.course)
        np.testing.assert_allclose(
            r.wind[0, i], [u * c - v * s, u * s + v * c, w], rtol=1e-12, atol=1e-12
        )
