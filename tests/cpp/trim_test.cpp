// Trim and linearization of the paper UAV (docs/airframe.md).
#include "uavform/trim.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

using namespace uavform;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

std::string trim_error_message(double v, double h = 500.0) {
  try {
    trim(paper_uav(), v, h);
  } catch (const TrimError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Trim, PaperUavAt38MatchesSpec) {
  const TrimPoint t = trim(paper_uav(), 38.0, 500.0);
  EXPECT_NEAR(t.alpha / kDeg, 4.153, 1e-3);
  EXPECT_NEAR(t.elevator / kDeg, -10.71, 5e-3);
  EXPECT_NEAR(t.throttle, 0.6075, 1e-4);
  EXPECT_NEAR(t.theta, t.alpha, 1e-15);
  EXPECT_NEAR(t.beta, 0.0, 1e-12);
  EXPECT_LT(t.residual, 1e-10);
}

TEST(Trim, DerivativeAtTrimIsZero) {
  const AirframeParams p = paper_uav();
  for (double v : {32.0, 38.0, 46.0}) {
    for (double g_deg : {-5.0, -2.5, 0.0, 2.5, 5.0}) {
      const TrimPoint t = trim(p, v, 500.0, g_deg * kDeg);
      EXPECT_LT(trim_residual(p, t).lpNorm<Eigen::Infinity>(), 1e-10) << v << " " << g_deg;
      const State dx = derivative(p, t.state(0.4), t.controls());
      // Scaled by the size of each term: accelerations by g, angular rates by 1 rad/s^2.
      EXPECT_LT(dx.segment<3>(kU).norm() / 9.80665, 1e-10);
      EXPECT_LT(dx.segment<6>(kPhi).norm(), 1e-10);
      EXPECT_LT(dx.segment<4>(kElevator).norm(), 1e-14);
      // The velocity points along the requested flight path.
      const double climb = -dx[kPd];
      EXPECT_NEAR(climb, v * std::sin(g_deg * kDeg), 1e-9);
    }
  }
}

TEST(Trim, FullThrottleSpeedNear68) {
  EXPECT_NO_THROW(trim(paper_uav(), 67.5, 500.0));
  EXPECT_NE(trim_error_message(69.0).find("throttle"), std::string::npos);
}

TEST(Trim, OutsideEnvelopeSaysWhichLimit) {
  EXPECT_NE(trim_error_message(15.0).find("stall"), std::string::npos);
  EXPECT_NE(trim_error_message(120.0).find("throttle"), std::string::npos);
  EXPECT_NE(trim_error_message(22.0).find("elevator"), std::string::npos);
  EXPECT_THROW(trim(paper_uav(), 0.0, 500.0), std::invalid_argument);
  EXPECT_THROW(trim(paper_uav(), -3.0, 500.0), std::invalid_argument);
  EXPECT_THROW(trim(paper_uav(), std::nan(""), 500.0), std::invalid_argument);
}

TEST(Linearize, TwoMethodsAgree) {
  const AirframeParams p = paper_uav();
  for (double v : {32.0, 38.0, 46.0}) {
    const TrimPoint t = trim(p, v, 500.0);
    const LinearModel a = linearize(p, t);
    LinearizeOptions opt;
    opt.method = DiffMethod::kCentral;
    opt.step = 1e-6;
    const LinearModel b = linearize(p, t, opt);
    EXPECT_LT((a.A - b.A).lpNorm<Eigen::Infinity>(), 1e-6 * a.A.lpNorm<Eigen::Infinity>());
    EXPECT_LT((a.B - b.B).lpNorm<Eigen::Infinity>(), 1e-6 * a.B.lpNorm<Eigen::Infinity>());
    EXPECT_LT(a.max_cross_coupling, 1e-9);
  }
}

TEST(Linearize, KnownEntries) {
  const AirframeParams p = paper_uav();
  const TrimPoint t = trim(p, 38.0, 500.0);
  const LinearModel m = linearize(p, t);
  // theta-dot = q; psi-dot = r / cos(theta) at wings level; actuator lags.
  EXPECT_NEAR(m.A_lon(2, 3), 1.0, 1e-9);
  EXPECT_NEAR(m.A_lat(2, 4), 1.0 / std::cos(t.theta), 1e-9);
  EXPECT_NEAR(m.A_lon(4, 4), -1.0 / p.T_throttle, 1e-9);
  EXPECT_NEAR(m.B_lon(5, 1), 1.0 / p.T_elevator, 1e-9);
  // dV/dtheta = -g cos(gamma) in level flight.
  EXPECT_NEAR(m.A_lon(0, 2), -9.80665, 1e-7);
  // Lateral beta-dot due to phi: g cos(theta) / V.
  EXPECT_NEAR(m.A_lat(0, 1), 9.80665 * std::cos(t.theta) / 38.0, 1e-8);
}
