// Inner-loop design and tracking on the linear and nonlinear plants (docs/inner_loop.md).
#include "uavform/servo.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "formation_test_support.hpp"
#include "uavform/place.hpp"
#include "uavform/scenario_spec.hpp"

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

// design_inner_loop is trim, linearize and design_servo_* in one call: the same arithmetic, so
// every number is equal to the chained steps' (bit for bit, not within a tolerance).
namespace {
void expect_same_trim(const TrimPoint& a, const TrimPoint& b) {
  for (auto f :
       {&TrimPoint::airspeed, &TrimPoint::altitude, &TrimPoint::flight_path_angle,
        &TrimPoint::alpha, &TrimPoint::beta, &TrimPoint::theta, &TrimPoint::elevator,
        &TrimPoint::aileron, &TrimPoint::rudder, &TrimPoint::throttle, &TrimPoint::residual}) {
    EXPECT_EQ(a.*f, b.*f);
  }
  EXPECT_EQ(a.iterations, b.iterations);
}

void expect_same_model(const LinearModel& a, const LinearModel& b) {
  EXPECT_EQ(a.A, b.A);
  EXPECT_EQ(a.B, b.B);
  EXPECT_EQ(a.A_lon, b.A_lon);
  EXPECT_EQ(a.B_lon, b.B_lon);
  EXPECT_EQ(a.C_lon, b.C_lon);
  EXPECT_EQ(a.A_lat, b.A_lat);
  EXPECT_EQ(a.B_lat, b.B_lat);
  EXPECT_EQ(a.C_lat, b.C_lat);
  EXPECT_EQ(a.max_cross_coupling, b.max_cross_coupling);
}

void expect_same_gains(const ServoGains& a, const ServoGains& b) {
  EXPECT_EQ(a.K_lon, b.K_lon);
  EXPECT_EQ(a.K_lat, b.K_lat);
  EXPECT_EQ(a.poles_lon, b.poles_lon);
  EXPECT_EQ(a.poles_lat, b.poles_lat);
  EXPECT_EQ(a.method, b.method);
}

// The SpecError path of design_inner_loop(p, V, h, r), or "" when it does not throw one.
std::string error_path(const AirframeParams& p, double V, double h, const ServoDesignSpec& r) {
  try {
    design_inner_loop(p, V, h, r);
  } catch (const SpecError& e) {
    return e.path();
  }
  return "";
}
}  // namespace

TEST(InnerLoopDesign, PlaceAtTheDefaultPolesEqualsTheChainedSteps) {
  const AirframeParams p = paper_uav();
  const InnerLoopDesign d = design_inner_loop(p, 38.0, 500.0, ServoDesignSpec{});
  const TrimPoint t = trim(p, 38.0, 500.0);
  const LinearModel lin = linearize(p, t);
  expect_same_trim(d.trim, t);
  expect_same_model(d.linear, lin);
  expect_same_gains(d.gains, design_servo_place(lin, default_poles_lon(), default_poles_lat()));
  EXPECT_EQ(d.gains.method, "place");
}

TEST(InnerLoopDesign, GivenPolesLqrAndGainsEqualTheChainedSteps) {
  const AirframeParams p = paper_uav();
  const TrimPoint t = trim(p, 41.0, 800.0);
  const LinearModel lin = linearize(p, t);
  ServoDesignSpec r;
  r.poles_lon = default_poles_lon();
  r.poles_lon[7] = -1.1;
  const InnerLoopDesign placed = design_inner_loop(p, 41.0, 800.0, r);
  expect_same_trim(placed.trim, t);
  expect_same_model(placed.linear, lin);
  expect_same_gains(placed.gains, design_servo_place(lin, r.poles_lon, default_poles_lat()));

  r.method = ServoMethod::kLqr;  // Q_lon set, the others identity
  r.Q_lon = Eigen::MatrixXd::Identity(8, 8);
  r.Q_lon.diagonal() << 1, 2, 3, 1, 1, 1, 4, 5;
  const InnerLoopDesign weighted = design_inner_loop(p, 41.0, 800.0, r);
  const Eigen::MatrixXd I8 = Eigen::MatrixXd::Identity(8, 8), I2 = Eigen::MatrixXd::Identity(2, 2);
  expect_same_gains(weighted.gains, design_servo_lqr(lin, r.Q_lon, I2, I8, I2));
  EXPECT_EQ(weighted.gains.method, "lqr");

  r.method = ServoMethod::kGiven;
  r.K_lon = 1.01 * placed.gains.K_lon;
  r.K_lat = placed.gains.K_lat;
  const InnerLoopDesign given = design_inner_loop(p, 41.0, 800.0, r);
  EXPECT_EQ(given.gains.K_lon, ServoGain(r.K_lon));
  EXPECT_EQ(given.gains.K_lat, placed.gains.K_lat);
  EXPECT_EQ(given.gains.method, "given");
  // The achieved poles of given gains are the eigenvalues of A_aug − B_aug K: unchanged for
  // the lateral channel, moved for the longitudinal one.
  EXPECT_LT(pole_set_distance(given.gains.poles_lat, placed.gains.poles_lat), 1e-9);
  EXPECT_GT(pole_set_distance(given.gains.poles_lon, placed.gains.poles_lon), 1e-3);
  const AugmentedPair lon = augmented_lon(lin);
  const Eigen::Matrix<double, 8, 8> Acl = lon.A - lon.B * given.gains.K_lon;
  EXPECT_LT(pole_set_distance(given.gains.poles_lon, Acl.eigenvalues()), 1e-12);
}

TEST(InnerLoopDesign, BadInputNamesItsScenarioKey) {
  const AirframeParams p = paper_uav();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ServoDesignSpec place;
  AirframeParams heavy = p;
  heavy.mass = -1.0;
  EXPECT_EQ(error_path(heavy, 38.0, 500.0, place), "airframe");
  EXPECT_EQ(error_path(p, -5.0, 500.0, place), "trim_airspeed");
  EXPECT_EQ(error_path(p, nan, 500.0, place), "trim_airspeed");
  EXPECT_EQ(error_path(p, nan, nan, place), "trim_airspeed");
  EXPECT_EQ(error_path(p, 38.0, nan, place), "trim_altitude");
  try {
    design_inner_loop(p, -5.0, 500.0, place);
  } catch (const SpecError& e) {  // the trim's own message, below the key
    EXPECT_STREQ(e.what(), "trim_airspeed: trim: airspeed = -5 m/s must be > 0");
  }
  EXPECT_THROW(design_inner_loop(p, 38.0, 20000.0, place), TrimError);  // outside the ISA

  auto with = [](auto&& edit) {
    ServoDesignSpec r;
    edit(r);
    return r;
  };
  EXPECT_EQ(error_path(p, 38, 500, with([](auto& r) { r.poles_lon = Eigen::VectorXcd::Ones(3); })),
            "servo.poles_lon");
  EXPECT_EQ(error_path(p, 38, 500, with([&](auto& r) {
                         r.poles_lat = default_poles_lat();
                         r.poles_lat[0] = nan;
                       })),
            "servo.poles_lat");
  // Poles the channel cannot be given (the eigenvector matrix is singular), from place.
  EXPECT_EQ(error_path(p, 38, 500, with([](auto& r) {
                         r.poles_lon.resize(8);
                         r.poles_lon << 1e308, 1e308, -1e308, -1e308, 1e30, 1e30, -1e30, -1e30;
                       })),
            "servo.poles_lon");
  const auto lqr = [&](auto&& edit) {
    return with([&](auto& r) {
      r.method = ServoMethod::kLqr;
      edit(r);
    });
  };
  EXPECT_EQ(error_path(p, 38, 500, lqr([](auto& r) { r.Q_lon = Eigen::MatrixXd::Identity(3, 3); })),
            "servo.Q_lon");
  EXPECT_EQ(error_path(p, 38, 500, lqr([](auto& r) { r.R_lon = Eigen::MatrixXd::Identity(8, 8); })),
            "servo.R_lon");
  EXPECT_EQ(
      error_path(p, 38, 500, lqr([](auto& r) { r.Q_lat = -Eigen::MatrixXd::Identity(8, 8); })),
      "servo.Q_lat");  // not positive semidefinite: from the Riccati solver
  EXPECT_EQ(error_path(p, 38, 500, lqr([](auto& r) { r.R_lat = Eigen::MatrixXd::Zero(2, 2); })),
            "servo.R_lat");
  const auto given = [&](auto&& edit) {
    return with([&](auto& r) {
      r.method = ServoMethod::kGiven;
      r.K_lon = r.K_lat = Eigen::MatrixXd::Zero(2, 8);
      edit(r);
    });
  };
  EXPECT_EQ(error_path(p, 38, 500, given([](auto& r) { r.K_lon.resize(0, 0); })), "servo.K_lon");
  EXPECT_EQ(error_path(p, 38, 500, given([&](auto& r) { r.K_lat(1, 3) = nan; })), "servo.K_lat");
  EXPECT_EQ(error_path(p, 38, 500, given([](auto&) {})), "");  // zero gains are gains
  // An airframe whose lateral servo has a transmission zero at the origin.
  AirframeParams rolling = p;
  rolling.Jx = 613583387863072.0;
  EXPECT_THROW(design_inner_loop(rolling, 38.0, 500.0, place), ControllabilityError);
}

TEST(InnerLoopDesign, TheSpecGetsItsServoFromOneCall) {
  ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  s.inner_loop.trim_airspeed = 40.0;
  s.inner_loop.saturation = false;
  design_inner_loop(s);
  EXPECT_NO_THROW(validate(s));
  const AirframeParams p = paper_uav();
  const InnerLoopDesign d = design_inner_loop(p, 40.0, 500.0, ServoDesignSpec{});
  expect_same_trim(s.servo.trim, d.trim);
  expect_same_gains(s.servo.gains, d.gains);
  expect_same_model(s.linear, d.linear);
  EXPECT_EQ(s.servo.params.mass, p.mass);
  EXPECT_FALSE(s.servo.saturation);
  EXPECT_TRUE(s.servo.anti_windup);

  // A design for another trim is refused, and so is a spec whose request changed since.
  const InnerLoopDesign other = design_inner_loop(p, 38.0, 500.0, ServoDesignSpec{});
  try {
    set_inner_loop(s, other);
    FAIL();
  } catch (const SpecError& e) {
    EXPECT_EQ(e.path(), "servo");
  }
  s.inner_loop.trim_airspeed = 38.0;
  try {
    validate(s);
    FAIL();
  } catch (const SpecError& e) {
    EXPECT_EQ(e.path(), "servo") << e.what();
  }

  ScenarioSpec point;  // no inner loop to design
  point.plant = SimPlant::kPointMass;
  point.inner_loop.trim_airspeed = -1.0;
  design_inner_loop(point);
  EXPECT_EQ(point.servo.trim.airspeed, 0.0);
}
