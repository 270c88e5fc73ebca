// The scenario's parameters shared by every run of it (the "params" half of the loop's
// params/state split, docs/architecture.md): initial states (docs/scenarios.md), formation
// and topology, guidance (Eq. 2, docs/guidance.md), measurement noise and synchronization
// (Eqs. 27–32, docs/synchronization.md), plant and inner loop (docs/inner_loop.md).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "uavform/servo.hpp"
#include "uavform/topology.hpp"

namespace uavform {

enum class SimPlant { kLinear, kNonlinear, kPointMass };
enum class Conversion { kKinematic, kIntegrated };
enum class SyncMode { kOff, kEstimator, kAcceleration };
enum class FormationFrame { kGround, kVelocity };

struct UavInit {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // G: north, east, up [m]
  double airspeed = 0.0;
  double flight_path_angle = 0.0;
  double course = 0.0;
};

struct LeaderSpec {
  bool enabled = false;
  Eigen::Vector3d position0 = Eigen::Vector3d::Zero();  // reference point at t = 0 (G)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  std::vector<double> weights;  // b_i >= 0 per UAV
};

struct NoiseSpec {
  double position_std = 0.0;  // σ per axis [m]
  double velocity_std = 0.0;  // σ_v per axis [m/s]
  Eigen::Matrix3Xd bias;      // constant position bias per UAV (3 x n) or empty
};

struct SyncSpec {
  SyncMode mode = SyncMode::kOff;
  double c = 0.2;  // Eq. (30), 0 < c < 1
  double d = 0.3;  // Eq. (31), d > 0
  double K3 = 0.0;
  double K4 = 0.0;
};

struct ScenarioSpec {
  std::vector<UavInit> uavs;
  Eigen::Matrix3Xd offsets;  // slot offsets s_i (3 x n): G, or formation axes (fwd, left, up)
  FormationFrame frame = FormationFrame::kGround;
  Topology topology;
  double gamma = 6.0;  // velocity gain of Eq. (2), +γ (E1)
  Conversion conversion = Conversion::kKinematic;
  double speed_min = 32.0;
  double speed_max = 46.0;
  LeaderSpec leader;
  NoiseSpec noise;
  SyncSpec sync;
  SimPlant plant = SimPlant::kLinear;
  ServoConfig servo;   // airframe, trim, gains, saturation, anti-windup
  LinearModel linear;  // the linearization the gains were designed on (linear plant)
  double duration = 200.0;
  double dt = 0.02;
  int substeps = 1;
  int record_every = 1;
  double settle_threshold = 1.0;   // formation-error threshold of the settling time [m]
  double max_slot_error = 1000.0;  // a slot error above this is reported as divergence [m]
};

// Throws std::invalid_argument naming the field.
void validate(const ScenarioSpec& s);

}  // namespace uavform
