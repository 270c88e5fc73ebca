"""The air-relative plant states and the ground velocity in moving air (docs/wind.md), on every
plant, checked from the recorded series against closed forms and the recorded positions:

* the scenario's initial airspeed, flight-path angle and course are air-relative, and the
  ground velocity at t = 0 is v_a(0) + w(0);
* `course` and `flight_path_angle` are the angles of the ground velocity (the finite
  differences of the recorded positions), `airspeed` is |v_g − w| and the heading is not the
  ground course (the crab);
* through a sudden change of the wind the ground velocity is continuous and the air-relative
  velocity takes the change.

The ground velocity is rebuilt from `ground_speed`, `course` and `flight_path_angle`."""

from __future__ import annotations

import numpy as np
import pytest
import uavform
from uavform.scenario import Gust

PLANTS = ["linear", "nonlinear", "point_mass"]


def _direction(gamma: np.ndarray, chi: np.ndarray) -> np.ndarray:
    return np.stack(
        [np.cos(gamma) * np.cos(chi), np.cos(gamma) * np.sin(chi), np.sin(gamma)], axis=-1
    )


def _ground_velocity(r: uavform.SimulationResult) -> np.ndarray:
    """(N, n, 3): the ground velocity from its recorded speed and angles."""
    return r.ground_speed[..., None] * _direction(r.flight_path_angle, r.course)


def _windy(plant: str, duration: float) -> uavform.Scenario:
    """The paper scenario without noise, in a 10 m/s crosswind with a vertical part and moderate
    turbulence frozen in the air mass."""
    sc = uavform.Scenario.paper()
    sc.plant = plant
    sc.noise.position_std = 0.0
    sc.duration = duration
    sc.wind.steady = np.array([-8.0, 6.0, 0.5])
    sc.turbulence.model = "dryden"
    sc.turbulence.intensity = "moderate"
    return sc


@pytest.mark.parametrize("plant", PLANTS)
def test_the_initial_states_are_air_relative(plant: str) -> None:
    sc = _windy(plant, 1.0)
    r = uavform.simulate(sc, seed=3)
    assert r.status == "ok"
    speed = np.array([u.airspeed for u in sc.uavs])
    gamma = np.array([u.flight_path_angle for u in sc.uavs])
    chi = np.array([u.course for u in sc.uavs])
    np.testing.assert_allclose(r.airspeed[0], speed, rtol=0.0, atol=1e-9)
    v_air = speed[:, None] * _direction(gamma, chi)
    assert np.abs(r.wind[0]).max() > 5.0  # the wind at t = 0 is there ...
    # ... and the ground velocity at t = 0 is the scenario's air-relative one plus it.
    np.testing.assert_allclose(_ground_velocity(r)[0], v_air + r.wind[0], rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("plant", PLANTS)
def test_course_and_flight_path_are_those_of_the_ground_velocity(plant: str) -> None:
    sc = _windy(plant, 40.0)
    r = uavform.simulate(sc, seed=4)
    assert r.status == "ok"
    vg = _ground_velocity(r)
    # The recorded positions' central differences (every step is recorded): O(dt²) off the
    # velocity at the middle, about 1e-4 of it here.
    fd = (r.position[2:] - r.position[:-2]) / (2.0 * sc.dt)
    np.testing.assert_allclose(vg[1:-1], fd, rtol=0.0, atol=0.02)
    np.testing.assert_allclose(
        np.linalg.norm(vg - r.wind, axis=-1), r.airspeed, rtol=0.0, atol=1e-9
    )
    # The aircraft crabs into the crosswind: heading and ground course differ by degrees.
    crab = np.abs(np.angle(np.exp(1j * (r.heading - r.course))))
    assert np.median(crab[len(crab) // 2 :]) > np.radians(5.0)


@pytest.mark.parametrize("plant", PLANTS)
def test_the_ground_velocity_is_continuous_through_a_wind_change(plant: str) -> None:
    """A 1 − cosine gust of 5 m/s against the flight direction over 4 m of path (about five
    steps): the airspeed rises by about 5 m/s within them, by over 1 m/s in one step, while
    the ground velocity moves only as fast as the aircraft accelerates (the drag of the
    faster air: under 0.1 m/s per step)."""
    sc = uavform.Scenario.paper()
    sc.plant = plant
    sc.noise.position_std = 0.0
    sc.duration = 100.0
    course = np.radians(55.3)
    start = 90.0
    headwind = -5.0 * np.array([np.cos(course), np.sin(course), 0.0])
    sc.wind.gusts = [Gust(start=start, length=2.0, amplitude=headwind)]
    r = uavform.simulate(sc, seed=5)
    assert r.status == "ok"
    k = int(np.searchsorted(r.time, start))
    window = slice(k - 2, k + 8)
    assert (r.airspeed[window] - r.airspeed[k - 2]).max() > 4.5
    assert np.abs(np.diff(r.airspeed[window], axis=0)).max() > 1.0  # m/s within one step
    vg = _ground_velocity(r)[window]
    step = np.linalg.norm(np.diff(vg, axis=0), axis=-1)
    assert step.max() < 0.1  # m/s per step: an acceleration below half a g
    np.testing.assert_allclose(
        np.linalg.norm(vg - r.wind[window], axis=-1), r.airspeed[window], rtol=0.0, atol=1e-9
    )


@pytest.mark.parametrize("plant", ["linear", "nonlinear"])
def test_a_vanishing_wind_changes_a_run_with_velocity_noise_by_rounding_only(plant: str) -> None:
    """The kinematic conversion reads the air-relative velocity with the same measurement error
    as the ground velocity, so with velocity noise a wind of 1e-9 m/s leaves the run as it is
    in still air, up to the rounding of the moving-air arithmetic."""
    sc = uavform.Scenario.paper()
    sc.plant = plant
    sc.noise.velocity_std = 1.0
    sc.duration = 100.0
    still = uavform.simulate(sc, seed=1)
    sc.wind.steady = np.array([1e-9, 0.0, 0.0])
    breeze = uavform.simulate(sc, seed=1)
    assert still.status == breeze.status == "ok"
    np.testing.assert_allclose(breeze.formation_error, still.formation_error, rtol=0.0, atol=1e-6)


def test_the_integrated_conversions_wind_estimate_runs_only_in_moving_air() -> None:
    """docs/wind.md: in still air ŵ = 0 exactly (the paper's model); in moving air the
    estimate low-passes the measured ground velocity minus the air-relative one, velocity
    noise included, so with the integrated conversion and velocity noise a vanishing wind
    changes the run by the noise the estimate lets through (the documented 0.63 → 0.87 m),
    while without velocity noise it changes it by rounding only."""
    sc = uavform.Scenario.paper()
    sc.guidance.conversion = "integrated"
    sc.noise.velocity_std = 0.5
    still = uavform.simulate(sc, seed=2)
    sc.wind.steady = np.array([1e-9, 0.0, 0.0])
    breeze = uavform.simulate(sc, seed=2)
    assert still.status == breeze.status == "ok"
    assert round(still.steady_state_error, 2) == 0.63
    assert round(breeze.steady_state_error, 2) == 0.87
    sc.noise.velocity_std = 0.0
    quiet = uavform.simulate(sc, seed=2)
    sc.wind.steady = np.zeros(3)
    quiet_still = uavform.simulate(sc, seed=2)
    np.testing.assert_allclose(quiet.formation_error, quiet_still.formation_error, atol=1e-6)
