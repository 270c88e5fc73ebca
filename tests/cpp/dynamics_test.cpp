// Physics invariants of the 6-DOF model (docs/airframe.md): torque-free body, free fall, ISA.
#include "uavform/dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "uavform/atmosphere.hpp"

using namespace uavform;

namespace {

Eigen::Matrix3d inertia(const AirframeParams& p) {
  Eigen::Matrix3d J;
  J << p.Jx, 0, -p.Jxz, 0, p.Jy, 0, -p.Jxz, 0, p.Jz;
  return J;
}

Eigen::Matrix3d body_to_ned(double phi, double theta, double psi) {
  return (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

TEST(Dynamics, TorqueFreeBodyConservesEnergyAndAngularMomentum) {
  const AirframeParams p = paper_uav();
  ModelOptions opt;
  opt.aerodynamics = opt.thrust = opt.gravity = false;
  State x = State::Zero();
  x[kU] = 3.0;
  x[kP] = 0.05;
  x[kQ] = -0.03;
  x[kR] = 1.0;  // spin about the major axis keeps the Euler angles away from gimbal lock
  const Eigen::Matrix3d J = inertia(p);
  auto energy = [&](const State& s) {
    const Eigen::Vector3d w = s.segment<3>(kP);
    return 0.5 * w.dot(J * w);
  };
  auto momentum = [&](const State& s) {
    return Eigen::Vector3d(body_to_ned(s[kPhi], s[kTheta], s[kPsi]) * (J * s.segment<3>(kP)));
  };
  const double e0 = energy(x);
  const Eigen::Vector3d h0 = momentum(x);
  const Control u = Control::Zero();
  const double dt = 1e-3;
  double max_e = 0.0, max_h = 0.0;
  for (int k = 0; k < 100000; ++k) {  // 100 s
    rk4_step(p, x, u, dt, opt);
    if (k % 100 == 0) {
      max_e = std::max(max_e, std::abs(energy(x) - e0) / e0);
      max_h = std::max(max_h, (momentum(x) - h0).norm() / h0.norm());
    }
  }
  EXPECT_LT(max_e, 1e-9);
  EXPECT_LT(max_h, 1e-9);
  // The spin really precesses: the body rates are not trivially constant.
  EXPECT_GT(std::abs(x[kPsi]), 1.0);
}

TEST(Dynamics, GravityOnlyFreeFallMatchesClosedForm) {
  const AirframeParams p = paper_uav();
  ModelOptions opt;
  opt.aerodynamics = opt.thrust = false;
  State x = State::Zero();
  x[kPd] = -500.0;
  x[kU] = 12.0;
  x[kW] = -1.0;
  x[kTheta] = 0.3;
  x[kPhi] = -0.2;
  x[kPsi] = 0.7;
  const Eigen::Vector3d v0 = body_to_ned(x[kPhi], x[kTheta], x[kPsi]) * x.segment<3>(kU);
  const Eigen::Vector3d p0 = x.segment<3>(kPn);
  const double dt = 0.01;
  for (int k = 0; k < 1000; ++k) rk4_step(p, x, Control::Zero(), dt, opt);
  const double t = 10.0;
  const Eigen::Vector3d expected = p0 + v0 * t + Eigen::Vector3d(0, 0, 0.5 * kGravity * t * t);
  EXPECT_LT((x.segment<3>(kPn) - expected).norm(), 1e-9 * expected.norm());
  const Eigen::Vector3d v = body_to_ned(x[kPhi], x[kTheta], x[kPsi]) * x.segment<3>(kU);
  EXPECT_NEAR(v.z(), v0.z() + kGravity * t, 1e-10);
  EXPECT_NEAR(x[kTheta], 0.3, 1e-14);  // no torque, no rotation
}

TEST(Dynamics, ActuatorsAreFirstOrderLags) {
  const AirframeParams p = paper_uav();
  State x = State::Zero();
  x[kPd] = -500;
  x[kU] = 38;
  Control u;
  u << 0.1, -0.05, 0.02, 0.7;
  const State dx = derivative(p, x, u);
  EXPECT_DOUBLE_EQ(dx[kElevator], 0.1 / p.T_elevator);
  EXPECT_DOUBLE_EQ(dx[kAileron], -0.05 / p.T_aileron);
  EXPECT_DOUBLE_EQ(dx[kRudder], 0.02 / p.T_rudder);
  EXPECT_DOUBLE_EQ(dx[kThrottle], 0.7 / p.T_throttle);
  // Commands beyond the limits are clipped.
  u << 1.0, -1.0, 1.0, 2.0;
  const State dc = derivative(p, x, u);
  EXPECT_DOUBLE_EQ(dc[kElevator], p.elevator_max / p.T_elevator);
  EXPECT_DOUBLE_EQ(dc[kAileron], -p.aileron_max / p.T_aileron);
  EXPECT_DOUBLE_EQ(dc[kThrottle], p.throttle_max / p.T_throttle);
}

TEST(Atmosphere, IsaDensityMatchesTable) {
  // ISA table values (ICAO Doc 7488): 1.2250 at sea level, 1.1673 at 500 m, 0.6601 at 6 km.
  EXPECT_NEAR(isa_density(0.0), 1.2250, 5e-4);
  EXPECT_NEAR(isa_density(500.0), 1.1673, 5e-4);
  EXPECT_NEAR(isa_density(6000.0), 0.6601, 5e-4);
  EXPECT_THROW(isa_density(20000.0), std::invalid_argument);
  EXPECT_THROW(isa_density(std::nan("")), std::invalid_argument);
}

TEST(Airframe, ValidateNamesTheField) {
  AirframeParams p = paper_uav();
  EXPECT_NO_THROW(validate(p));
  p.mass = -1.0;
  try {
    validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass"), std::string::npos);
  }
  p = paper_uav();
  p.Jxz = 10.0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = paper_uav();
  p.C_L_alpha = std::nan("");
  try {
    validate(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("C_L_alpha"), std::string::npos);
  }
}

TEST(Airframe, FieldTableCoversEveryMember) {
  const auto& f = airframe_fields();
  EXPECT_EQ(f.size(), kAirframeFieldCount);
  EXPECT_EQ(f.front().name, "mass");
  AirframeParams p = paper_uav();
  EXPECT_DOUBLE_EQ(p.*(f[0].member), 85.0);
}
