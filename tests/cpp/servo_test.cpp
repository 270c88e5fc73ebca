// Inner-loop design and tracking on the linear and nonlinear plants (docs/inner_loop.md).
#include "uavform/servo.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <vector>

#include "uavform/place.hpp"

using namespace uavform;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

double pole_set_distance(const Eigen::VectorXcd& got, const Eigen::VectorXcd& want) {
  std::vector<std::complex<double>> left(got.data(), got.data() + got.size());
  double worst = 0.0;
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < left.size(); ++k) {
      if (std::abs(left[k] - want[i]) < std::abs(left[best] - want[i])) best = k;
    }
    worst = std::max(worst, std::abs(left[best] - want[i]) / std::max(1.0, std::abs(want[i])));
    left.erase(left.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return worst;
}

struct Fixture {
  AirframeParams p = paper_uav();
  TrimPoint t = trim(p, 38.0, 500.0);
  LinearModel lin = linearize(p, t);
  ServoGains g = design_servo_place(lin, default_poles_lon(), default_poles_lat());
  ServoConfig cfg() const {
    ServoConfig c;
    c.params = p;
    c.trim = t;
    c.gains = g;
    return c;
  }
};
}  // namespace

TEST(Servo, DefaultPolesAchieved) {
  Fixture f;
  EXPECT_LT(pole_set_distance(f.g.poles_lon, default_poles_lon()), 1e-8);
  EXPECT_LT(pole_set_distance(f.g.poles_lat, default_poles_lat()), 1e-8);
}

TEST(Servo, LinearStepsTrackWithCoordinatedSteadyState) {
  Fixture f;
  ServoConfig c = f.cfg();
  c.saturation = false;
  const ServoStepResult r =
      servo_step_response(c, f.lin, PlantKind::kLinear, 2.0, 2.0 * kDeg, 10.0 * kDeg, 60.0, 0.02);
  ASSERT_FALSE(r.diverged);
  const auto last = r.series.row(r.series.rows() - 1);
  EXPECT_NEAR(last[1], 40.0, 1e-6);                    // airspeed
  EXPECT_NEAR(last[4], f.t.theta + 2.0 * kDeg, 1e-6);  // pitch
  EXPECT_NEAR(last[5], 10.0 * kDeg, 1e-6);             // heading
  EXPECT_NEAR(last[6], 0.0, 1e-6);                     // sideslip
  EXPECT_NEAR(last[7], 0.0, 1e-6);                     // bank
}

TEST(Servo, NonlinearHeadingStepSettles) {
  Fixture f;
  const ServoStepResult r =
      servo_step_response(f.cfg(), f.lin, PlantKind::kNonlinear, 0.0, 0.0, 10.0 * kDeg, 60.0, 0.02);
  ASSERT_FALSE(r.diverged) << r.reason;
  const auto last = r.series.row(r.series.rows() - 1);
  EXPECT_NEAR(last[5], 10.0 * kDeg, 0.02 * 10.0 * kDeg);
  EXPECT_NEAR(last[1], 38.0, 0.02 * 2.0);
}

TEST(Servo, AntiWindupFreezesIntegratorWhileClipped) {
  Fixture f;
  ServoConfig c = f.cfg();
  LonVector x_lon = LonVector::Zero();
  LatVector x_lat = LatVector::Zero();
  // A huge speed error saturates the throttle at its maximum.
  const ServoReference ref{f.t.airspeed + 30.0, f.t.theta, 0.0};
  ServoIntegrators z;
  const ServoCommand cmd = servo_update(c, x_lon, x_lat, ref, z, 0.02);
  EXPECT_TRUE(cmd.saturated);
  EXPECT_DOUBLE_EQ(cmd.command[kCmdThrottle], f.p.throttle_max);
  // The speed integrator would push the throttle further up: frozen.
  EXPECT_EQ(z.z_lon[0], 0.0);
  c.anti_windup = false;
  ServoIntegrators z2;
  servo_update(c, x_lon, x_lat, ref, z2, 0.02);
  EXPECT_NEAR(z2.z_lon[0], -30.0 * 0.02, 1e-15);
}

TEST(Servo, UncontrollableChannelNamed) {
  Fixture f;
  LinearModel broken = f.lin;
  broken.B_lat.setZero();
  try {
    check_servo_design(broken);
    FAIL();
  } catch (const ControllabilityError& e) {
    EXPECT_NE(std::string(e.what()).find("lateral"), std::string::npos);
  }
}
