// The course hold of the reference anti-windup (docs/guidance.md, "Protections of the
// references"): a lateral command clipped because the course reference asks for too much holds
// that reference against asking for more. Checked against the servo law itself: a heading
// reference far to one side of the heading clips a lateral command (with the default poles the
// rudder: the heading error moves it by −1.11 rad per rad, the aileron by 0.09), and the hold
// must then forbid moving the reference further that way, and only that way.
#include <gtest/gtest.h>

#include "../../cpp/src/simulation_references.hpp"
#include "formation_test_support.hpp"
#include "uavform/servo.hpp"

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

}  // namespace
}  // namespace uavform
