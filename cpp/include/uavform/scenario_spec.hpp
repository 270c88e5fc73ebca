// The scenario's parameters shared by every run of it (the "params" half of the loop's
// params/state split, docs/architecture.md): initial states (docs/scenarios.md), formation
// and topology, guidance (Eq. 2, docs/guidance.md), measurement noise and synchronization
// (Eqs. 27–32, docs/synchronization.md), plant and inner loop (docs/inner_loop.md).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "uavform/air_spec.hpp"
#include "uavform/leader.hpp"
#include "uavform/network_spec.hpp"
#include "uavform/servo.hpp"
#include "uavform/spec_error.hpp"
#include "uavform/topology.hpp"

namespace uavform {

enum class SimPlant { kLinear, kNonlinear, kPointMass };
enum class Conversion { kKinematic, kIntegrated };
enum class SyncMode { kOff, kEstimator, kAcceleration };
// Where the slot offsets are given (docs/guidance.md): G; the axes of each UAV's mean
// horizontal velocity with its neighbours (forward, left, up); or the virtual leader's axes
// (forward along its horizontal velocity, left, up), known to every UAV (docs/missions.md).
enum class FormationFrame { kGround, kVelocity, kLeader };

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
  // The planned path from position0 and velocity (docs/missions.md); empty: a straight line.
  std::vector<LeaderSegment> trajectory;
  // Each UAV adds its slot's planned acceleration a_L + R̈_L s_i to its guidance.
  bool feedforward = false;
};

// Repulsion from every UAV closer than `radius` [m] (docs/missions.md): gain · Σ (R − d)/d ·
// (ρ_i − ρ_j)/d over the measured positions of the UAVs in radio range. Off when radius = 0.
struct AvoidanceSpec {
  double radius = 0.0;
  double gain = 0.0;  // [1/s²]
};

// white: a fresh normal every step (the paper); gauss_markov: a first-order Gauss–Markov
// process per axis with correlation time τ, started stationary (docs/sensors.md).
enum class NoiseModel { kWhite, kGaussMarkov };

struct NoiseSpec {
  double position_std = 0.0;              // σ per axis [m]
  double velocity_std = 0.0;              // σ_v per axis [m/s]
  Eigen::Matrix3Xd bias;                  // constant position bias per UAV (3 x n) or empty
  NoiseModel model = NoiseModel::kWhite;  // of the position error
  double correlation_time = 60.0;         // τ [s] (gauss_markov)
  double common_fraction = 0.0;           // c in [0, 1]: the share every UAV has in common
};

// K3, K4 used when a scenario does not set them (docs/synchronization.md): the estimator's
// error dynamics s^2 + K3 s + K4 with poles -0.1, -0.1 (0.2, 0.01); the acceleration
// variant's smaller (0.01, 0.001), since it adds a loop around the outer loop; (0, 0) off.
std::pair<double, double> sync_default_gains(SyncMode mode);

struct SyncSpec {
  SyncMode mode = SyncMode::kOff;
  double c = 0.2;   // Eq. (30), 0 < c < 1
  double d = 0.3;   // Eq. (31), d > 0
  double K3 = 0.0;  // the off mode's gains; see sync_default_gains
  double K4 = 0.0;
};

// What the inner loop is designed from (docs/inner_loop.md): the airframe, the straight
// level flight it is trimmed and linearized at, the design request, and the switches of the
// command limits. design_inner_loop(spec) makes the design and fills spec.servo and
// spec.linear from it.
struct InnerLoopSpec {
  AirframeParams airframe = paper_uav();
  double trim_airspeed = 38.0;   // m/s
  double trim_altitude = 500.0;  // m
  ServoDesignSpec design;        // default: pole placement at the default poles
  bool saturation = true;        // clip commands to the airframe's limits
  bool anti_windup = true;       // conditional integration while clipped (needs saturation)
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
  // Protections of the references (docs/guidance.md; the paper has none): |γ_ref| held at or
  // below flight_path_max [rad] (no limit by default); and, with reference_anti_windup, V_ref
  // and γ_ref held while the throttle or the elevator is clipped the way they ask for, χ_ref
  // while the aileron or the rudder is, and V_ref drawn toward the airspeed after a lasting
  // throttle clip. On by default, whatever the air (an aircraft cannot know which air a
  // simulation gives it); false flies the paper's references, Eq. (14), as the paper's
  // built-in scenarios state.
  double flight_path_max = std::numeric_limits<double>::infinity();
  // The bank an autopilot allows [rad] (no limit by default): the guidance's horizontal
  // acceleration across the velocity is held within g tan(bank_max), the lateral acceleration
  // of a level coordinated turn at that bank (docs/guidance.md).
  double bank_max = std::numeric_limits<double>::infinity();
  bool reference_anti_windup = true;
  LeaderSpec leader;
  AvoidanceSpec avoidance;
  NoiseSpec noise;
  SyncSpec sync;
  SimPlant plant = SimPlant::kLinear;
  InnerLoopSpec inner_loop;  // what the inner loop is designed from (not read by a point mass)
  // Made from inner_loop by design_inner_loop(spec): the control law's airframe, trim, gains,
  // saturation and anti-windup, and the linearization the gains were designed on (the linear
  // plant flies it).
  ServoConfig servo;
  LinearModel linear;
  double duration = 200.0;
  double dt = 0.02;
  int substeps = 1;
  int record_every = 1;
  double settle_threshold = 1.0;   // formation-error threshold of the settling time [m]
  double max_slot_error = 1000.0;  // a slot error above this is reported as divergence [m]
  WindSpec wind;                   // still air by default (air_spec.hpp)
  TurbulenceSpec turbulence;
  CommSpec comm;                  // an ideal network by default (network_spec.hpp)
  std::vector<EventSpec> events;  // in time order
};

// Limits of a run's size: more substeps than this per step buys no accuracy, and more steps
// than this would overflow the step counters (about 500 days at dt = 0.02 s).
inline constexpr int kMaxSubsteps = 1000;
inline constexpr double kMaxSteps = 2147483647.0;

// Every range, shape and consistency check of a scenario, in one place. Throws SpecError.
// The inner-loop design request is checked by design_inner_loop, which makes the design.
void validate(const ScenarioSpec& s);

// Designs the inner loop s.inner_loop asks for (design_inner_loop of servo.hpp: trim,
// linearization, gains, in one call) and sets s.servo and s.linear from it. A point-mass
// plant has no inner loop: nothing is designed. Errors as design_inner_loop's.
void design_inner_loop(ScenarioSpec& s);

// Sets s.servo and s.linear from a design made earlier from s.inner_loop (the Python package
// caches designs); a design for another trim than the request's is a SpecError of "servo".
void set_inner_loop(ScenarioSpec& s, const InnerLoopDesign& d);

}  // namespace uavform
