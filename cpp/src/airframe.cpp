// Airframe parameter table, the paper UAV (docs/airframe.md) and validation.
#include "uavform/airframe.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace uavform {
namespace {

enum Constraint { kPositive, kNonNegative, kAny };

constexpr double kDeg = std::numbers::pi / 180.0;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

const std::array<AirframeField, kAirframeFieldCount>& airframe_fields() {
  static const std::array<AirframeField, kAirframeFieldCount> fields = {{
#define UAVFORM_FIELD_ENTRY(name, group, constraint, doc) \
  AirframeField{#name, group, doc, &AirframeParams::name},
      UAVFORM_AIRFRAME_FIELDS(UAVFORM_FIELD_ENTRY)
#undef UAVFORM_FIELD_ENTRY
  }};
  return fields;
}

AirframeParams paper_uav() {
  AirframeParams p;
  // Mass and span from the paper; inertias scaled from the Aerosonde (docs/airframe.md).
  p.mass = 85.0;
  p.Jx = 3.6;
  p.Jy = 10.7;
  p.Jz = 13.9;
  p.Jxz = 0.9;
  p.S = 1.6;
  p.b = 2.4;
  p.c = 0.667;
  p.e = 0.9;
  // Aerosonde non-dimensional coefficients (Beard & McLain 2012).
  p.C_L0 = 0.23;
  p.C_D0 = 0.043;
  p.C_m0 = 0.0135;
  p.C_L_alpha = 5.61;
  p.C_D_alpha = 0.03;
  p.C_m_alpha = -2.74;
  p.C_L_q = 7.95;
  p.C_D_q = 0.0;
  p.C_m_q = -38.21;
  p.C_L_delta_e = 0.13;
  p.C_D_delta_e = 0.0135;
  p.C_m_delta_e = -0.99;
  p.M = 50.0;
  p.alpha0 = 0.47;
  p.epsilon = 0.16;
  p.C_Dp = 0.043;
  p.C_Y0 = 0.0;
  p.C_l0 = 0.0;
  p.C_n0 = 0.0;
  p.C_Y_beta = -0.98;
  p.C_l_beta = -0.13;
  p.C_n_beta = 0.073;
  p.C_Y_p = 0.0;
  p.C_l_p = -0.51;
  p.C_n_p = -0.069;
  p.C_Y_r = 0.0;
  p.C_l_r = 0.25;
  p.C_n_r = -0.095;
  p.C_Y_delta_a = 0.075;
  p.C_l_delta_a = 0.17;
  p.C_n_delta_a = -0.011;
  p.C_Y_delta_r = 0.19;
  p.C_l_delta_r = 0.0024;
  p.C_n_delta_r = -0.069;
  p.S_prop = 0.2027;
  p.C_prop = 1.0;
  p.k_motor = 80.0;
  p.T_throttle = 0.3;
  p.T_elevator = 0.05;
  p.T_aileron = 0.05;
  p.T_rudder = 0.05;
  p.elevator_max = 30.0 * kDeg;
  p.aileron_max = 30.0 * kDeg;
  p.rudder_max = 30.0 * kDeg;
  p.throttle_min = 0.0;
  p.throttle_max = 1.0;
  return p;
}

void validate(const AirframeParams& p) {
  auto fail = [](std::string_view name, double v, std::string_view want) {
    throw std::invalid_argument("airframe: " + std::string(name) + " = " + fmt(v) + " must be " +
                                std::string(want));
  };
#define UAVFORM_CHECK_FIELD(name, group, constraint, doc)                  \
  {                                                                        \
    const double v = p.name;                                               \
    if (!std::isfinite(v)) fail(#name, v, "finite");                       \
    if (constraint == kPositive && !(v > 0.0)) fail(#name, v, "> 0");      \
    if (constraint == kNonNegative && !(v >= 0.0)) fail(#name, v, ">= 0"); \
  }
  UAVFORM_AIRFRAME_FIELDS(UAVFORM_CHECK_FIELD)
#undef UAVFORM_CHECK_FIELD
  if (!(p.Jx * p.Jz - p.Jxz * p.Jxz > 0.0)) {
    throw std::invalid_argument("airframe: Jxz = " + fmt(p.Jxz) +
                                " makes the inertia tensor singular or indefinite (need Jx*Jz > "
                                "Jxz^2, Jx = " +
                                fmt(p.Jx) + ", Jz = " + fmt(p.Jz) + ")");
  }
  if (!(p.throttle_max > p.throttle_min)) {
    throw std::invalid_argument("airframe: throttle_max = " + fmt(p.throttle_max) +
                                " must be > throttle_min = " + fmt(p.throttle_min));
  }
  if (p.alpha0 >= std::numbers::pi / 2) fail("alpha0", p.alpha0, "< pi/2");
}

}  // namespace uavform
