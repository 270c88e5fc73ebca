// The virtual leader's planned path (docs/missions.md): closed forms against the numerical
// integral of the velocity and the acceleration, continuity at the joints, the turn radius.
#include "uavform/leader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace uavform {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<LeaderSegment> mission_segments() {
  std::vector<LeaderSegment> g(5);
  g[0] = {SegmentKind::kStraight, 10.0};
  g[1] = {SegmentKind::kClimb, 25.0, 2.0};
  g[2] = {SegmentKind::kTurn, 60.0, 3.0 * kDeg};
  g[3] = {SegmentKind::kSpeed, 0.0, 0.0, 30.0, 0.5};
  g[4] = {SegmentKind::kTurn, 20.0, -5.0 * kDeg};
  return g;
}

TEST(Leader, PositionIsTheIntegralOfTheVelocityAndVelocityOfTheAcceleration) {
  // |v_h| = 38 m/s exactly, so that the speed change (to 30 m/s at 0.5 m/s²) ends on the grid.
  const LeaderPath p({100.0, -50.0, 500.0}, {22.8, 30.4, 0.5}, mission_segments());
  // Simpson's rule over steps of 0.01 s: exact to ~1e-9 m for these smooth pieces. The ends
  // are taken just inside each step, so that a joint on the grid (where the acceleration
  // jumps) is seen from the side of the step it bounds.
  const double h = 0.01, eps = 1e-9;
  Eigen::Vector3d pos = p.at(0.0).position, vel = p.at(0.0).velocity;
  for (int k = 0; k < 20000; ++k) {
    const double t = k * h;
    const LeaderState a = p.at(t + eps), m = p.at(t + h / 2), b = p.at(t + h - eps);
    pos += h / 6.0 * (a.velocity + 4.0 * m.velocity + b.velocity);
    vel += h / 6.0 * (a.acceleration + 4.0 * m.acceleration + b.acceleration);
    if (k % 997 == 0) {
      EXPECT_LT((pos - b.position).norm(), 1e-5) << "t = " << t + h;
      EXPECT_LT((vel - b.velocity).norm(), 1e-6) << "t = " << t + h;
    }
  }
}

TEST(Leader, ContinuousAtEveryJoint) {
  const LeaderPath p({0.0, 0.0, 500.0}, {38.0, 0.0, 0.0}, mission_segments());
  for (const double t : {10.0, 35.0, 95.0, 95.0 + 8.0 / 0.5, p.end_time()}) {
    const LeaderState a = p.at(t - 1e-9), b = p.at(t + 1e-9);
    EXPECT_LT((a.position - b.position).norm(), 1e-6) << t;
    EXPECT_LT((a.velocity - b.velocity).norm(), 1e-6) << t;
  }
  EXPECT_NEAR(p.at(35.0).position.z() - p.at(10.0).position.z(), 50.0, 1e-9);  // climb r T
  EXPECT_NEAR(p.at(200.0).velocity.head<2>().norm(), 30.0, 1e-12);  // after the speed change
}

TEST(Leader, TurnIsACircleOfRadiusSpeedOverRate) {
  const double V = 38.0, w = 3.0 * kDeg;
  const LeaderPath p({0.0, 0.0, 500.0}, {V, 0.0, 0.0}, {{SegmentKind::kTurn, 60.0, w}});
  // Heading north, turning right (towards east): the centre is V/ω to the east.
  const Eigen::Vector2d centre{0.0, V / w};
  for (double t = 0.0; t <= 60.0; t += 3.7) {
    const LeaderState s = p.at(t);
    EXPECT_NEAR((s.position.head<2>() - centre).norm(), V / w, 1e-8) << t;
    EXPECT_NEAR(s.course, w * t, 1e-12);
    EXPECT_NEAR(s.acceleration.norm(), V * w, 1e-12);
  }
  EXPECT_NEAR(p.at(60.0).course, std::numbers::pi, 1e-12);
}

TEST(Leader, BadSegmentsNameTheirField) {
  const auto err = [](std::vector<LeaderSegment> g, Eigen::Vector3d v = {38.0, 0.0, 0.0}) {
    try {
      LeaderPath({0.0, 0.0, 0.0}, v, g);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(err({{SegmentKind::kStraight, -1.0}}).rfind("trajectory[0].duration", 0), 0u);
  EXPECT_EQ(err({{SegmentKind::kStraight, 1.0}, {SegmentKind::kClimb, 0.0, 1.0}})
                .rfind("trajectory[1].duration", 0),
            0u);
  EXPECT_EQ(err({{SegmentKind::kSpeed, 0.0, 0.0, -3.0, 1.0}}).rfind("trajectory[0].target", 0), 0u);
  EXPECT_EQ(err({{SegmentKind::kTurn, 5.0, 0.1}}, {0.0, 0.0, 2.0}).rfind("trajectory[0].rate", 0),
            0u);
  EXPECT_THROW(LeaderPath({0, 0, 0}, {0, 0, 1}, {}, true), std::invalid_argument);
}

}  // namespace
}  // namespace uavform
