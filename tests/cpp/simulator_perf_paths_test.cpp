// Checks of the simulator's and servo's fast paths against independent computations:
// the servo's written-out clipping against clip_controls, and the linear plant's position
// kinematics (course cos/sin by rotations, refreshed from libm) against the recorded
// airspeed, flight-path angle and course.
#include <gtest/gtest.h>

#include <cmath>

#include "uavform/noise.hpp"
#include "uavform/servo.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {
ServoConfig paper_servo(LinearModel& lin) {
  ServoConfig c;
  c.params = paper_uav();
  c.trim = trim(c.params, 38.0, 500.0);
  lin = linearize(c.params, c.trim);
  c.gains = design_servo_place(lin, default_poles_lon(), default_poles_lat());
  return c;
}
}  // namespace

TEST(SimulatorPerfPaths, ServoClipsLikeClipControlsAndIntegratesWhenUnclipped) {
  LinearModel lin;
  ServoConfig sat = paper_servo(lin);
  ServoConfig raw_cfg = sat;
  raw_cfg.saturation = false;
  NormalStream rng(42);
  int clipped = 0, unclipped = 0;
  for (int k = 0; k < 2000; ++k) {
    // Deviations from small to large enough to drive the commands into their limits.
    const double scale = (k % 4 == 0) ? 1.0 : 0.05;
    LonVector x_lon;
    LatVector x_lat;
    for (int i = 0; i < 6; ++i) x_lon[i] = scale * rng.normal();
    for (int i = 0; i < 7; ++i) x_lat[i] = scale * rng.normal();
    const ServoReference ref{sat.trim.airspeed + 5.0 * scale * rng.normal(),
                             sat.trim.theta + scale * rng.normal(), scale * rng.normal()};
    ServoIntegrators z0;
    z0.z_lon = {rng.normal(), rng.normal()};
    z0.z_lat = rng.normal();
    ServoIntegrators z_sat = z0, z_raw = z0;
    const ServoCommand c = servo_update(sat, x_lon, x_lat, ref, z_sat, 0.02);
    const ServoCommand r = servo_update(raw_cfg, x_lon, x_lat, ref, z_raw, 0.02);
    ASSERT_FALSE(r.saturated);
    const Control expected = clip_controls(sat.params, r.command);
    EXPECT_EQ(c.command, expected) << "sample " << k;
    EXPECT_EQ(c.saturated, expected != r.command) << "sample " << k;
    if (!c.saturated) {
      // Nothing clipped: anti-windup cannot freeze, the integrators move as without limits.
      EXPECT_EQ(z_sat.z_lon, z_raw.z_lon);
      EXPECT_EQ(z_sat.z_lat, z_raw.z_lat);
      ++unclipped;
    } else {
      ++clipped;
    }
  }
  EXPECT_GT(clipped, 100);
  EXPECT_GT(unclipped, 100);
}

TEST(SimulatorPerfPaths, LinearPositionFollowsRecordedVelocityThroughLongTurns) {
  ScenarioSpec s;
  s.plant = SimPlant::kLinear;
  s.servo = paper_servo(s.linear);
  // Two UAVs 120 degrees apart in course: both turn a long way before they agree, and
  // many steps pass between the course cos/sin refreshes.
  s.uavs = {UavInit{{0, 0, 500}, 38.0, 0.0, 0.3}, UavInit{{40, -30, 505}, 40.0, 0.02, 2.4}};
  s.offsets = Eigen::Matrix3Xd::Zero(3, 2);
  s.offsets.col(1) << -10, 10, 0;
  s.topology = Topology(2, {{0, 1, 0.05}, {1, 0, 0.05}});
  s.duration = 120.0;
  const SimulationOutput o = simulate(s, 1);
  ASSERT_FALSE(o.diverged) << o.reason;
  double turned = 0.0;
  for (int i = 0; i < 2; ++i) {
    turned = std::max(turned, std::abs(o.course(o.records - 1, i) - o.course(0, i)));
  }
  EXPECT_GT(turned, 0.5);
  // Ground velocity from the recorded V, γ, χ at the step ends; over one step the position
  // moves by their mean to within the curvature of the path (below 1e-3 m/s here; a wrong
  // rotation would be off by metres per second).
  auto velocity = [&](Eigen::Index r, int i) {
    const double V = o.airspeed(r, i), g = o.flight_path_angle(r, i), c = o.course(r, i);
    return Eigen::Vector3d(V * std::cos(g) * std::cos(c), V * std::cos(g) * std::sin(c),
                           V * std::sin(g));
  };
  double worst = 0.0;
  for (Eigen::Index r = 0; r + 1 < o.records; ++r) {
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d d(o.position(r + 1, 3 * i) - o.position(r, 3 * i),
                              o.position(r + 1, 3 * i + 1) - o.position(r, 3 * i + 1),
                              o.position(r + 1, 3 * i + 2) - o.position(r, 3 * i + 2));
      const Eigen::Vector3d mean = 0.5 * (velocity(r, i) + velocity(r + 1, i));
      worst = std::max(worst, (d / s.dt - mean).norm());
    }
  }
  EXPECT_LT(worst, 5e-3);
}
