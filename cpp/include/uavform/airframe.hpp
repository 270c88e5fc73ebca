// Fixed-wing airframe parameters (docs/airframe.md) and their validation.
//
// The parameter list is written once, in UAVFORM_AIRFRAME_FIELDS, and expanded into
// the struct members, the name table used by the TOML loader and the bindings, and
// the validation. The paper gives only mass (85 kg) and span (2.4 m); the rest is the
// assumed Aerosonde-derived set documented in docs/airframe.md.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace uavform {

// X(member, group, constraint, description)
// constraint: kPositive (> 0), kNonNegative (>= 0), kAny (finite)
#define UAVFORM_AIRFRAME_FIELDS(X)                                                         \
  X(mass, "inertia", kPositive, "mass [kg]")                                               \
  X(Jx, "inertia", kPositive, "roll moment of inertia [kg m^2]")                           \
  X(Jy, "inertia", kPositive, "pitch moment of inertia [kg m^2]")                          \
  X(Jz, "inertia", kPositive, "yaw moment of inertia [kg m^2]")                            \
  X(Jxz, "inertia", kAny, "product of inertia [kg m^2]")                                   \
  X(S, "geometry", kPositive, "wing area [m^2]")                                           \
  X(b, "geometry", kPositive, "wing span [m]")                                             \
  X(c, "geometry", kPositive, "mean aerodynamic chord [m]")                                \
  X(e, "geometry", kPositive, "Oswald efficiency [-]")                                     \
  X(C_L0, "longitudinal", kAny, "lift coefficient at zero alpha")                          \
  X(C_D0, "longitudinal", kAny, "zero-lift drag (informational; the polar uses C_Dp)")     \
  X(C_m0, "longitudinal", kAny, "pitching moment at zero alpha")                           \
  X(C_L_alpha, "longitudinal", kAny, "lift slope [1/rad]")                                 \
  X(C_D_alpha, "longitudinal", kAny, "drag slope (informational; the polar is quadratic)") \
  X(C_m_alpha, "longitudinal", kAny, "pitch stiffness [1/rad]")                            \
  X(C_L_q, "longitudinal", kAny, "lift due to pitch rate")                                 \
  X(C_D_q, "longitudinal", kAny, "drag due to pitch rate")                                 \
  X(C_m_q, "longitudinal", kAny, "pitch damping")                                          \
  X(C_L_delta_e, "longitudinal", kAny, "lift due to elevator [1/rad]")                     \
  X(C_D_delta_e, "longitudinal", kAny, "drag due to elevator [1/rad]")                     \
  X(C_m_delta_e, "longitudinal", kAny, "elevator effectiveness [1/rad]")                   \
  X(M, "longitudinal", kPositive, "stall blending sharpness [-]")                          \
  X(alpha0, "longitudinal", kPositive, "stall angle of attack [rad]")                      \
  X(epsilon, "longitudinal", kAny, "informational (unused by the model)")                  \
  X(C_Dp, "longitudinal", kNonNegative, "parasite drag coefficient")                       \
  X(C_Y0, "lateral", kAny, "side force at zero sideslip")                                  \
  X(C_l0, "lateral", kAny, "rolling moment at zero sideslip")                              \
  X(C_n0, "lateral", kAny, "yawing moment at zero sideslip")                               \
  X(C_Y_beta, "lateral", kAny, "side force due to sideslip [1/rad]")                       \
  X(C_l_beta, "lateral", kAny, "dihedral effect [1/rad]")                                  \
  X(C_n_beta, "lateral", kAny, "weathercock stability [1/rad]")                            \
  X(C_Y_p, "lateral", kAny, "side force due to roll rate")                                 \
  X(C_l_p, "lateral", kAny, "roll damping")                                                \
  X(C_n_p, "lateral", kAny, "yaw due to roll rate")                                        \
  X(C_Y_r, "lateral", kAny, "side force due to yaw rate")                                  \
  X(C_l_r, "lateral", kAny, "roll due to yaw rate")                                        \
  X(C_n_r, "lateral", kAny, "yaw damping")                                                 \
  X(C_Y_delta_a, "lateral", kAny, "side force due to aileron [1/rad]")                     \
  X(C_l_delta_a, "lateral", kAny, "aileron effectiveness [1/rad]")                         \
  X(C_n_delta_a, "lateral", kAny, "adverse yaw [1/rad]")                                   \
  X(C_Y_delta_r, "lateral", kAny, "side force due to rudder [1/rad]")                      \
  X(C_l_delta_r, "lateral", kAny, "roll due to rudder [1/rad]")                            \
  X(C_n_delta_r, "lateral", kAny, "rudder effectiveness [1/rad]")                          \
  X(S_prop, "propulsion", kPositive, "propeller disc area [m^2]")                          \
  X(C_prop, "propulsion", kPositive, "propeller thrust coefficient [-]")                   \
  X(k_motor, "propulsion", kPositive, "motor constant: exit speed at full throttle [m/s]") \
  X(T_throttle, "actuators", kPositive, "throttle lag time constant [s]")                  \
  X(T_elevator, "actuators", kPositive, "elevator lag time constant [s]")                  \
  X(T_aileron, "actuators", kPositive, "aileron lag time constant [s]")                    \
  X(T_rudder, "actuators", kPositive, "rudder lag time constant [s]")                      \
  X(elevator_max, "limits", kPositive, "elevator deflection limit, symmetric [rad]")       \
  X(aileron_max, "limits", kPositive, "aileron deflection limit, symmetric [rad]")         \
  X(rudder_max, "limits", kPositive, "rudder deflection limit, symmetric [rad]")           \
  X(throttle_min, "limits", kNonNegative, "lowest throttle [-]")                           \
  X(throttle_max, "limits", kPositive, "highest throttle [-]")

struct AirframeParams {
#define UAVFORM_DECLARE_FIELD(name, group, constraint, doc) double name = 0.0;
  UAVFORM_AIRFRAME_FIELDS(UAVFORM_DECLARE_FIELD)
#undef UAVFORM_DECLARE_FIELD

  // Derived quantities used by the dynamics.
  [[nodiscard]] double aspect_ratio() const { return b * b / S; }
};

#define UAVFORM_COUNT_FIELD(name, group, constraint, doc) +1
inline constexpr std::size_t kAirframeFieldCount = 0 UAVFORM_AIRFRAME_FIELDS(UAVFORM_COUNT_FIELD);
#undef UAVFORM_COUNT_FIELD

struct AirframeField {
  std::string_view name;
  std::string_view group;
  std::string_view description;
  double AirframeParams::*member;
};

// Every parameter, in declaration order.
const std::array<AirframeField, kAirframeFieldCount>& airframe_fields();

// The built-in paper UAV; docs/airframe.md says where each number comes from.
AirframeParams paper_uav();

// Throws std::invalid_argument naming the offending field when a value is non-finite,
// out of its sign constraint, or physically inconsistent (inertia not positive definite,
// throttle_min >= throttle_max).
void validate(const AirframeParams& params);

}  // namespace uavform
