// Trim for straight wings-level flight and numerical linearization (docs/airframe.md) into the
// paper's longitudinal (Eqs. 7–9) and lateral (Eqs. 10–12) orderings, in deviation
// variables.
#pragma once

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>

#include "uavform/airframe.hpp"
#include "uavform/dynamics.hpp"

namespace uavform {

// A trim request that has no solution inside the flight envelope; the message names the
// limit that was hit (stall, elevator, throttle, ...).
class TrimError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrimPoint {
  double airspeed = 0.0;           // m/s
  double altitude = 0.0;           // m
  double flight_path_angle = 0.0;  // rad
  double alpha = 0.0;              // rad
  double beta = 0.0;               // rad (zero for a symmetric airframe)
  double theta = 0.0;              // rad
  double elevator = 0.0;           // rad
  double aileron = 0.0;            // rad
  double rudder = 0.0;             // rad
  double throttle = 0.0;           // [0, 1]
  double residual = 0.0;           // scaled force/moment residual at the solution
  int iterations = 0;

  // 6-DOF state at the trim (position (0, 0, -altitude), heading psi) and the commands.
  [[nodiscard]] State state(double heading = 0.0) const;
  [[nodiscard]] Control controls() const;
};

struct TrimOptions {
  double tolerance = 1e-12;  // on the scaled residual
  int max_iterations = 100;
};

// Straight flight at airspeed, altitude and flight-path angle, wings level (phi = 0,
// p = q = r = 0). Unknowns alpha, beta, elevator, aileron, rudder, throttle.
// Throws std::invalid_argument for bad arguments and TrimError outside the envelope.
TrimPoint trim(const AirframeParams& p, double airspeed, double altitude,
               double flight_path_angle = 0.0, const TrimOptions& opt = {});

// Scaled residual (non-dimensional force and moment coefficients) of a trim point.
Eigen::Matrix<double, 6, 1> trim_residual(const AirframeParams& p, const TrimPoint& t);

// Aerodynamic-state form of the model used for linearization:
// z = [V, alpha, beta, phi, theta, psi, p, q, r, de, da, dr, dt] (13), u = [de, da, dr, dt]_cmd.
inline constexpr int kAeroStateSize = 13;
using AeroState = Eigen::Matrix<double, kAeroStateSize, 1>;
enum AeroIndex : int {
  kZV = 0,
  kZAlpha,
  kZBeta,
  kZPhi,
  kZTheta,
  kZPsi,
  kZP,
  kZQ,
  kZR,
  kZElevator,
  kZAileron,
  kZRudder,
  kZThrottle,
};
AeroState aero_state_derivative(const AirframeParams& p, const AeroState& z, const Control& u,
                                double altitude);
AeroState aero_state_at_trim(const TrimPoint& t);

enum class DiffMethod { kFivePoint, kCentral };
struct LinearizeOptions {
  DiffMethod method = DiffMethod::kFivePoint;
  double step = 0.0;  // relative step; 0 picks the method's default
};

struct LinearModel {
  Eigen::Matrix<double, 6, 6> A_lon;
  Eigen::Matrix<double, 6, 2> B_lon;
  Eigen::Matrix<double, 2, 6> C_lon;
  Eigen::Matrix<double, 7, 7> A_lat;
  Eigen::Matrix<double, 7, 2> B_lat;
  Eigen::Matrix<double, 1, 7> C_lat;
  // Full Jacobians in aerodynamic-state coordinates (13 x 13, 13 x 4).
  Eigen::Matrix<double, kAeroStateSize, kAeroStateSize> A;
  Eigen::Matrix<double, kAeroStateSize, kControlSize> B;
  double max_cross_coupling = 0.0;  // largest |entry| coupling lon and lat (A and B)
};

// Index maps from the paper orderings into the aerodynamic state / controls.
inline constexpr std::array<int, 6> kLonStates = {kZV, kZAlpha,    kZTheta,
                                                  kZQ, kZThrottle, kZElevator};
inline constexpr std::array<int, 2> kLonInputs = {kCmdThrottle, kCmdElevator};
inline constexpr std::array<int, 7> kLatStates = {kZBeta, kZPhi,     kZPsi,   kZP,
                                                  kZR,    kZAileron, kZRudder};
inline constexpr std::array<int, 2> kLatInputs = {kCmdAileron, kCmdRudder};

LinearModel linearize(const AirframeParams& p, const TrimPoint& t,
                      const LinearizeOptions& opt = {});

}  // namespace uavform
