// The protections of the references (docs/guidance.md, "Protections of the references"),
// rule by rule as the page states them. The course hold: a lateral command clipped because the
// course reference asks for too much holds that reference against asking for more, checked
// against the servo law itself: a heading reference far to one side of the heading clips a
// lateral command (with the default poles the rudder: the heading error e_ψ = ψ − ψ_ref moves
// it by +1.11 rad per rad, the aileron by −0.09), and the hold must then forbid moving the
// reference further that way, and only that way. Then the throttle's and the elevator's
// holds, the flight-path limit, the drawing of V_ref after a lasting throttle clip, and the
// integrated conversion's removal of the held components of the desired acceleration.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "../../cpp/src/simulation_references.hpp"
#include "formation_test_support.hpp"
#include "uavform/servo.hpp"
#include "uavform/simulation.hpp"

namespace uavform {
namespace {

// The paper UAV at trim with the default servo, asked for heading ψ_ref = `heading_error`.
ServoCommand command_for_heading_error(const ServoConfig& cfg, double heading_error) {
  const LonVector x_lon = LonVector::Zero();
  LatVector x_lat = LatVector::Zero();  // ψ = 0
  const ServoReference ref{cfg.trim.airspeed, cfg.trim.theta, heading_error};
  ServoIntegrators z;
  return servo_update(cfg, x_lon, x_lat, ref, z, 0.02);
}

TEST(CourseHold, AClipCausedByTheCourseReferenceHoldsItAgainstAskingForMore) {
  const ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  for (const double err : {1.0, -1.0}) {
    const ServoCommand cmd = command_for_heading_error(s.servo, err);
    ASSERT_TRUE(cmd.saturated) << err;
    ASSERT_TRUE(cmd.clipped[kCmdAileron] != 0 || cmd.clipped[kCmdRudder] != 0) << err;
    const unsigned hold = loop::course_hold(s.servo.gains.K_lat, cmd);
    // A reference to the right (ψ_ref > ψ) is held against increase, to the left against
    // decrease, and never both ways by one clip.
    EXPECT_EQ(hold, err > 0.0 ? loop::kNoIncrease : loop::kNoDecrease) << err;
    // The rate that would ask for more is zeroed, the one that gives back is kept.
    EXPECT_EQ(loop::held(err, hold), 0.0);
    EXPECT_EQ(loop::held(-err, hold), -err);
  }
}

TEST(CourseHold, NothingIsHeldWithoutALateralClip) {
  const ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  const ServoCommand small = command_for_heading_error(s.servo, 1e-3);
  EXPECT_EQ(small.clipped[kCmdAileron], 0);
  EXPECT_EQ(small.clipped[kCmdRudder], 0);
  EXPECT_EQ(loop::course_hold(s.servo.gains.K_lat, small), loop::kFree);
  // A throttle or elevator clip alone does not hold the course.
  ServoCommand lon = small;
  lon.saturated = true;
  lon.clipped[kCmdThrottle] = -1;
  lon.clipped[kCmdElevator] = 1;
  EXPECT_EQ(loop::course_hold(s.servo.gains.K_lat, lon), loop::kFree);
}

TEST(CourseHold, FollowsTheSignOfEachLateralGain) {
  ServoGain K = ServoGain::Zero();
  K(0, 2) = 2.0;   // aileron rises with ψ_ref
  K(1, 2) = -0.5;  // rudder falls with ψ_ref
  ServoCommand cmd{Control::Zero(), true};
  cmd.clipped[kCmdAileron] = 1;
  EXPECT_EQ(loop::course_hold(K, cmd), loop::kNoIncrease);
  cmd.clipped[kCmdAileron] = -1;
  EXPECT_EQ(loop::course_hold(K, cmd), loop::kNoDecrease);
  cmd.clipped[kCmdAileron] = 0;
  cmd.clipped[kCmdRudder] = 1;
  EXPECT_EQ(loop::course_hold(K, cmd), loop::kNoDecrease);
  // Aileron at its top, rudder at its top: each forbids one way, so both are held.
  cmd.clipped[kCmdAileron] = 1;
  EXPECT_EQ(loop::course_hold(K, cmd), loop::kNoIncrease | loop::kNoDecrease);
}

// A model of the four-UAV test formation with the given protections and conversion.
std::shared_ptr<const SimulationModel> protected_model(bool anti_windup, double flight_path_max,
                                                       Conversion conversion) {
  ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  s.reference_anti_windup = anti_windup;
  s.flight_path_max = flight_path_max;
  s.conversion = conversion;
  return make_simulation_model(s);
}

ServoCommand clipped(int throttle, int elevator) {
  ServoCommand cmd{Control::Zero(), true};
  cmd.clipped[kCmdThrottle] = throttle;
  cmd.clipped[kCmdElevator] = elevator;
  return cmd;
}

TEST(ReferenceHold, ThrottleAndElevatorHoldTheLongitudinalReferences) {
  const auto m = protected_model(true, INFINITY, Conversion::kKinematic);
  // Full throttle: neither a faster nor a steeper reference (more energy rate).
  loop::ReferenceHold h = loop::reference_hold(*m, clipped(1, 0), 0.0);
  EXPECT_EQ(h.airspeed, loop::kNoIncrease);
  EXPECT_EQ(h.flight_path, loop::kNoIncrease);
  EXPECT_EQ(h.course, loop::kFree);
  // Idle: neither slower nor lower.
  h = loop::reference_hold(*m, clipped(-1, 0), 0.0);
  EXPECT_EQ(h.airspeed, loop::kNoDecrease);
  EXPECT_EQ(h.flight_path, loop::kNoDecrease);
  // The elevator at its nose-up limit (δe at its lower limit: a positive δe is nose-down)
  // holds γ_ref against increase, at its nose-down limit against decrease; the speed is free.
  h = loop::reference_hold(*m, clipped(0, -1), 0.0);
  EXPECT_EQ(h.flight_path, loop::kNoIncrease);
  EXPECT_EQ(h.airspeed, loop::kFree);
  h = loop::reference_hold(*m, clipped(0, 1), 0.0);
  EXPECT_EQ(h.flight_path, loop::kNoDecrease);
  // Idle with the elevator at its nose-up limit: γ_ref held both ways.
  h = loop::reference_hold(*m, clipped(-1, -1), 0.0);
  EXPECT_EQ(h.flight_path, loop::kNoIncrease | loop::kNoDecrease);
  // Without the anti-windup no clip holds anything.
  const auto off = protected_model(false, 0.1, Conversion::kKinematic);
  h = loop::reference_hold(*off, clipped(1, -1), 0.0);
  EXPECT_EQ(h.airspeed | h.flight_path | h.course, loop::kFree);
  // The flight-path limit holds at ±γ_max, with or without clips.
  EXPECT_EQ(loop::reference_hold(*off, clipped(0, 0), 0.1).flight_path, loop::kNoIncrease);
  EXPECT_EQ(loop::reference_hold(*off, clipped(0, 0), -0.1).flight_path, loop::kNoDecrease);
  EXPECT_EQ(loop::reference_hold(*off, clipped(0, 0), 0.09).flight_path, loop::kFree);
}

// V_ref after a step, `next`, while the throttle is clipped: held against the way the
// throttle cannot take the aircraft, and drawn toward the airspeed, V_ref += (dt / 2 s)
// (V − V_ref) within the speed band, once the clip has lasted 1 s and only when the aircraft
// is past V_ref that way.
TEST(ReferenceHold, ThrottleClipDrawsTheSpeedReferenceAfterOneSecond) {
  const auto m = protected_model(true, INFINITY, Conversion::kKinematic);
  const double V_trim = m->spec.servo.trim.airspeed, dt = m->dt;
  const auto with = [&](double airspeed, double v_ref, double clipped_for) {
    loop::UavWork u;
    u.lon[0] = airspeed - V_trim;
    u.V_ref = v_ref;
    u.throttle_clipped_for = clipped_for;
    return u;
  };
  const ServoCommand idle = clipped(-1, 0), full = clipped(1, 0);
  // At idle, 0.5 s into the clip: a slower reference is held at V_ref, nothing is drawn.
  EXPECT_EQ(loop::throttle_bounded<false>(*m, idle, with(40.0, 36.0, -0.5), 35.9), 36.0);
  // At idle for 1 s with the aircraft faster: drawn toward 40 m/s.
  EXPECT_NEAR(loop::throttle_bounded<false>(*m, idle, with(40.0, 36.0, -1.0), 36.0),
              36.0 + dt / 2.0 * 4.0, 1e-12);
  // ... but not when the aircraft is slower than V_ref: the idle throttle is not the cause.
  EXPECT_EQ(loop::throttle_bounded<false>(*m, idle, with(34.0, 36.0, -1.0), 36.0), 36.0);
  // At full throttle for 1 s with the aircraft slower: drawn toward it; a faster `next` is held.
  EXPECT_NEAR(loop::throttle_bounded<false>(*m, full, with(33.0, 36.0, 1.0), 36.5),
              36.0 + dt / 2.0 * (33.0 - 36.0), 1e-12);
  // The airspeed it is drawn toward is held in the band (46 m/s here).
  EXPECT_NEAR(loop::throttle_bounded<false>(*m, idle, with(50.0, 36.0, -2.0), 36.0),
              36.0 + dt / 2.0 * (m->spec.speed_max - 36.0), 1e-12);
  // No throttle clip: `next` as it is.
  EXPECT_EQ(loop::throttle_bounded<false>(*m, clipped(0, 1), with(40.0, 36.0, -2.0), 35.0), 35.0);
}

// With `integrated`, the held directions are taken out of the desired acceleration before v_d
// integrates it: the component along t̂ (the direction of v_d) when the speed is held that
// way, along n̂ = (−sin γ cos χ, −sin γ sin χ, cos γ) when the flight path is, along
// ĉ = (−sin χ, cos χ, 0) when the course is (γ, χ of v_d).
TEST(ReferenceHold, IntegratedConversionRemovesTheHeldComponents) {
  const auto m = protected_model(true, INFINITY, Conversion::kIntegrated);
  const Eigen::Vector3d v0(30.0, 20.0, 2.0);
  const double gam = std::atan2(v0.z(), std::hypot(v0.x(), v0.y()));
  const double chi = std::atan2(v0.y(), v0.x());
  const Eigen::Vector3d t = v0.normalized();
  const Eigen::Vector3d n(-std::sin(gam) * std::cos(chi), -std::sin(gam) * std::sin(chi),
                          std::cos(gam));
  const Eigen::Vector3d c(-std::sin(chi), std::cos(chi), 0.0);
  const auto step = [&](const Eigen::Vector3d& a, const ServoCommand& cmd) {
    loop::UavWork u;
    u.v_desired = v0;
    // V_ref on the side of |v_d| the throttle's clip holds it from (above it at full
    // throttle, below it at idle), so that the clip does not rescale v_d.
    const int thr = cmd.clipped[kCmdThrottle];
    u.V_ref = thr < 0 ? m->spec.speed_min : m->spec.speed_max;
    loop::references<false>(*m, RateCommand{}, a, cmd, u);
    return Eigen::Vector3d((u.v_desired - v0) / m->dt);
  };

  // Full throttle: a pushes along t̂ and n̂ (faster and steeper), both taken out; ĉ kept.
  const Eigen::Vector3d a = 0.7 * t + 0.4 * n - 0.3 * c;
  Eigen::Vector3d da = step(a, clipped(1, 0));
  EXPECT_LT((da - (-0.3 * c)).norm(), 1e-12);
  // Idle: the same a asks for more, not less: nothing is taken out.
  EXPECT_LT((step(a, clipped(-1, 0)) - a).norm(), 1e-12);
  // The elevator at its nose-down limit holds γ_ref against decrease: a descending a loses
  // its n̂ part only.
  const Eigen::Vector3d down = 0.2 * t - 0.5 * n + 0.1 * c;
  EXPECT_LT((step(down, clipped(0, 1)) - (0.2 * t + 0.1 * c)).norm(), 1e-12);
  // A lateral clip that holds the course against increase takes out a turn to the right
  // (+ĉ), not one to the left.
  const ScenarioSpec& s = m->spec;
  ServoCommand lateral{Control::Zero(), true};
  const int r = s.servo.gains.K_lat(1, 2) != 0.0 ? 1 : 0;  // the rudder, or the aileron
  lateral.clipped[r == 1 ? kCmdRudder : kCmdAileron] = s.servo.gains.K_lat(r, 2) > 0.0 ? 1 : -1;
  ASSERT_EQ(loop::course_hold(s.servo.gains.K_lat, lateral), loop::kNoIncrease);
  EXPECT_LT((step(0.2 * t + 0.6 * c, lateral) - 0.2 * t).norm(), 1e-12);
  EXPECT_LT((step(0.2 * t - 0.6 * c, lateral) - (0.2 * t - 0.6 * c)).norm(), 1e-12);
}

}  // namespace
}  // namespace uavform
