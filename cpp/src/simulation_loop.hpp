// Inside the formation simulator (docs/architecture.md): the model every run of a scenario
// shares (the spec and what is derived from it once), the per-run workspace, and the phases
// one step is made of. Private to the library: users see simulation.hpp.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "air.hpp"
#include "network.hpp"
#include "pool.hpp"
#include "position_error.hpp"
#include "proximity.hpp"
#include "uavform/dynamics.hpp"
#include "uavform/guidance.hpp"
#include "uavform/guidance_law.hpp"
#include "uavform/noise.hpp"
#include "uavform/scenario_spec.hpp"
#include "uavform/servo.hpp"
#include "uavform/simulation.hpp"

// The hot functions of the step are compiled twice on x86-64: for the baseline and for AVX,
// the copy chosen when the library is loaded. AVX here is the VEX encoding of the same SSE2
// operations (three-operand, fewer register moves) and no FMA, so both copies round every
// operation alike and give the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__)
#define UAVFORM_STEP_CLONES gnu::target_clones("avx", "default"),
#else
#define UAVFORM_STEP_CLONES
#endif

namespace uavform {

namespace loop {

// Offset s in G, given in formation axes whose forward axis has the heading psi (x fwd,
// y left, z up): the velocity frame's and the leader's axes (docs/guidance.md,
// docs/missions.md).
inline Eigen::Vector3d rotate_offset(const Eigen::Vector3d& s, double cpsi, double spsi) {
  return {s.x() * cpsi + s.y() * spsi, s.x() * spsi - s.y() * cpsi, s.z()};
}

// Zero-order-hold step of the block-diagonal linear plant over h, one matrix per channel
// acting on the channel's state with its held inputs appended, [x; u] (u the (δt, δe) or
// (δa, δr) deviations): the first rows give the state at the step end (Φ x + Γ u), the next
// ones the entries the position kinematics need at mid-step (lon: V, α, θ; lat: β, ψ). The
// tenth row is padding, so each product is five whole SSE2 packets per column.
using LonAug = Eigen::Matrix<double, 8, 1>;  // x_lon (6), δt, δe
using LatAug = Eigen::Matrix<double, 9, 1>;  // x_lat (7), δa, δr
using StepRows = Eigen::Matrix<double, 10, 1>;
constexpr int kLonMid = 6;  // first mid-step row of LinearStep::lon (V, α, θ)
constexpr int kLatMid = 7;  // first mid-step row of LinearStep::lat (β, ψ)

struct LinearStep {
  Eigen::Matrix<double, 10, 8> lon = Eigen::Matrix<double, 10, 8>::Zero();
  Eigen::Matrix<double, 10, 9> lat = Eigen::Matrix<double, 10, 9>::Zero();

  static LinearStep make(const LinearModel& m, double h);
  // M [x; u] column by column: one broadcast of an entry of [x; u] per column, the rows in
  // packets (a lazy Eigen product here evaluates row packet by row packet and spills).
  template <class M, class V>
  static StepRows apply(const M& m, const V& x) {
    StepRows y = m.col(0) * x[0];
    for (int c = 1; c < V::RowsAtCompileTime; ++c) y += m.col(c) * x[c];
    return y;
  }
  [[nodiscard]] StepRows step_lon(const LonAug& x) const { return apply(lon, x); }
  [[nodiscard]] StepRows step_lat(const LatAug& x) const { return apply(lat, x); }
};

// The air the plant flies in, in G [m/s]. Still air today: the plant-step phase takes it so
// that a wind model plugs in there (docs/architecture.md).
struct AirMotion {
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();
};

// What a UAV sends its neighbours each step: the position its guidance uses (measured ρ̂
// or the estimator's ξ, Eqs. 27–32) and its measured velocity, both in G. In the ground
// frame every receiver forms the same formation coordinates ρ_F = position − s_i from it
// (Eq. 1), so they are formed once, by the sender, in `ground` (with the velocity).
struct Broadcast {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  NeighbourState ground;  // (position − s_i, measured velocity)
};

// Everything one UAV carries through a run.
struct UavWork {
  // Linear plant: deviations from trim, each channel followed by its held inputs.
  LonAug lon = LonAug::Zero();
  LatAug lat = LatAug::Zero();
  State x6 = State::Zero();  // nonlinear plant
  // True position and velocity in G, kept current with the plant state.
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel = Eigen::Vector3d::Zero();
  ServoIntegrators z;
  double V_ref = 0.0, gamma_ref = 0.0, chi_ref = 0.0;
  // How long the throttle has been clipped the same way, up to now [s]: > 0 at its top, < 0
  // at idle (the reference anti-windup, docs/guidance.md).
  double throttle_clipped_for = 0.0;
  Eigen::Vector3d v_desired = Eigen::Vector3d::Zero();  // `integrated` conversion
  Eigen::Vector3d xi = Eigen::Vector3d::Zero();         // sync estimator state
  Eigen::Vector3d e_int = Eigen::Vector3d::Zero();      // ∫ e* dt
  NormalStream rng;
  // The position error's own part (docs/sensors.md).
  Eigen::Vector3d position_error = Eigen::Vector3d::Zero();
  // Linear plant: the course χ = ψ + β at the last step end and its cos/sin, which the plant
  // step turns by the small change of χ (docs/performance.md, "Hand-written numerics"), and the
  // steps since they last came from libm.
  double course = 0.0, cos_course = 1.0, sin_course = 0.0;
  int course_rotations = 0;
  void set_course(double chi) {
    course = chi;
    cos_course = std::cos(chi);
    sin_course = std::sin(chi);
    course_rotations = 0;
  }
  // This step's observation: measured position and velocity, the own coordination
  // variable p_i in the own formation axes, and the cross-coupled error e*.
  Eigen::Vector3d meas_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d meas_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_f = Eigen::Vector3d::Zero();
  // The velocity frame's formation axes at t_k (cos, sin of their turn from north).
  double axis_cos = 1.0, axis_sin = 0.0;
  Eigen::Vector3d estar = Eigen::Vector3d::Zero();
  // The consensus sum of Eq. (2) over what the UAV holds about its neighbours at t_k, formed
  // with the sync error in one pass over the links and used by the guidance phase.
  Eigen::Vector3d consensus = Eigen::Vector3d::Zero();
  air::AirUav air;  // the wind at the UAV (docs/wind.md)
};

// Airspeed, flight-path angle, course, pitch, heading and bank of one UAV.
struct FlightVariables {
  double airspeed, flight_path_angle, course, pitch, heading, bank;
};

}  // namespace loop

// The immutable half: built once from a spec, shared by every run (and thread) of it.
struct SimulationModel {
  ScenarioSpec spec;
  int n = 0;
  Eigen::Index steps = 0;    // dt steps in a run
  Eigen::Index records = 0;  // rows of the recorded series
  double dt = 0.0;
  double h = 0.0;  // plant substep dt / substeps
  int substeps = 1;
  bool linear = false, nonlinear = false, point_mass = false;
  bool sync_on = false, estimator = false, acceleration_sync = false;
  bool kinematic = false, velocity_frame = false, has_bias = false;
  bool protect_references = false;     // a flight-path limit or the reference anti-windup
  bool reference_anti_windup = false;  // as set, or on in turbulence when unset
  bool flight_path_limited = false;    // a finite flight_path_max
  bool bank_limited = false;           // a finite bank_max
  double lateral_max = 0.0;            // g tan(bank_max) [m/s²]
  bool leader = false;                 // a virtual leader
  bool leader_frame = false;           // formation.frame = "leader": slots turn with it
  bool leader_feedforward = false;     // the slots' planned accelerations fed forward
  bool avoidance = false;              // avoidance.radius > 0
  LeaderPath leader_path;              // the leader's planned path (docs/missions.md)
  // The receivers read the senders' broadcasts in place (ideal network, ground frame).
  bool messages_shared = false;
  // Some real-world condition is on (air, radio or events, a shaped position error): the
  // loop compiled with their tests runs (simulation_phases.cpp).
  bool conditions = false;
  double max_airspeed_dev = 0.0;  // linear plant: |V − V*| beyond this is divergence
  loop::LinearStep zoh;           // linear plant's transition over h
  ModelOptions plant_options;
  std::vector<int> link_begin;         // links heard by UAV i: [link_begin[i], link_begin[i + 1])
  std::vector<int> link_sender;        // per link: the UAV heard
  loop::NetworkModel net;              // the radio and the events (network.hpp); off: ideal
  std::uint64_t record_row_bytes = 0;  // every series of one record
  std::uint64_t fleet_row_bytes = 0;   // of it, the fleet's series (SimulationOutput)
  std::uint64_t output_bytes = 0;      // all records, saturated at the uint64 range
  // Gauss–Markov and common-mode position error (docs/sensors.md).
  loop::PositionErrorModel position_error;
  air::AirModel air;  // wind, gusts, turbulence (docs/wind.md); off: still air
};

// The per-run half: the UAVs, the messages of this step, the output buffers.
struct SimulationWorkspace {
  std::vector<loop::UavWork> uav;
  std::vector<loop::Broadcast> sent;  // per UAV
  // Per link (the topology's CSR order): what the receiver holds about the sender, its
  // position in the receiver's formation coordinates. `heard[l]` points at it: at the
  // sender's own `ground` entry when the network is ideal and the frame is G (nothing is
  // copied), else at `received[l]`, which the network phase fills and the receiver then
  // re-expresses in its formation axes.
  std::vector<NeighbourState> received;
  std::vector<const NeighbourState*> heard;
  Eigen::Matrix3Xd slot, rel;  // record phase scratch
  proximity::Workspace prox;   // the farthest and closest pairs' (record phase)
  // The run's thread team (none: one thread) and, per part, the first vehicle fault found.
  std::unique_ptr<loop::Pool> pool;
  std::vector<int> part_fault;
  std::vector<std::string> part_why;
  SimulationOutput out;  // rows [0, out.records) are valid (per-UAV: from out.first)
  // Streamed output (OutputStream): records per chunk (0: not streamed) and the sink; `window`
  // is the rows of the per-UAV series (every record of the run when not streamed).
  Eigen::Index chunk = 0, window = 0;
  std::function<void(const SimulationOutput&)> sink;
  loop::NetworkWork net;  // the radio's and the events' state (network.hpp)
  Eigen::Index k = 0;     // steps done
  double initial_max_slot = 0.0;
  bool finished = false;
  // The common part of the formation's position error (docs/sensors.md).
  loop::CommonPositionError common_error;
  air::AirField air;   // the run's turbulence field and gust bookkeeping
  LeaderState leader;  // the virtual leader at t_k (docs/missions.md)
  // A guidance law from outside (docs/own_law.md; none: the built-in law), what it sees and
  // what it commanded for this step.
  std::shared_ptr<GuidanceLaw> law;
  GuidanceObservation obs;
  Eigen::Matrix3Xd law_acceleration;
};

namespace loop {

// Workspace set-up (simulation_model.cpp). check_output_budget throws OutputTooLarge when the
// model's records (per-UAV series: `chunk` of them when streamed, > 0) exceed the limit
// (default: the available memory).
void check_output_budget(const SimulationModel& m, std::optional<std::uint64_t> limit,
                         Eigen::Index chunk = 0);
void allocate(const SimulationModel& m, SimulationWorkspace& w);
void start_run(const SimulationModel& m, std::uint64_t seed, std::uint64_t run,
               SimulationWorkspace& w);

// One step's phases (simulation_phases.cpp, where each phase is a short function of its
// own). observe: measure → broadcast → network → sync → record → divergence of the
// formation, at t_k. advance: per UAV guidance → conversion → servo → plant step →
// references → divergence of the vehicle, from t_k to t_k+1. A run is observe at t_0,
// then (advance, observe) per step: the cycle measure → … → references → record.
void observe(const SimulationModel& m, SimulationWorkspace& w);
void advance(const SimulationModel& m, SimulationWorkspace& w);
// What a guidance law sees at t_k (after observe), into `o` (set up once per model: allocate
// marks it).
void observation(const SimulationModel& m, SimulationWorkspace& w, GuidanceObservation& o);

// Settling time and steady-state error of the recorded rows (docs/metrics.md).
void metrics(const ScenarioSpec& s, SimulationOutput& out);
// What the record phase writes and Simulation::state reads (inline: per UAV and record).
// C = false: the air is still (compiled out of the paper's loop, simulation_phases.cpp).
template <bool C = true>
inline FlightVariables flight_variables(const SimulationModel& m, const UavWork& u) {
  const TrimPoint& trim = m.spec.servo.trim;
  FlightVariables f{};
  if (m.linear) {  // the plant's own kinematics (docs/guidance.md)
    f.airspeed = trim.airspeed + u.lon[0];
    f.pitch = trim.theta + u.lon[2];
    f.flight_path_angle = f.pitch - (trim.alpha + u.lon[1]);
    f.heading = u.lat[2];
    f.course = u.lat[2] + trim.beta + u.lat[0];
    f.bank = u.lat[1];
    if ((C && m.air.on)) {  // flight-path angle and course of the ground velocity (docs/wind.md)
      // The crab: the ground course from the air-relative one.
      const air::VelocityAngles a = air::velocity_angles(u.vel, u.cos_course, u.sin_course);
      f.flight_path_angle = a.flight_path;
      f.course += a.turn;
    }
  } else if (m.nonlinear) {
    const double hv = std::hypot(u.vel.x(), u.vel.y());
    f.airspeed = (C && m.air.on) ? (u.vel - u.air.wind).norm() : air_data(u.x6).airspeed;
    f.flight_path_angle = std::atan2(u.vel.z(), hv);
    f.pitch = u.x6[kTheta];
    f.heading = u.x6[kPsi];
    f.bank = u.x6[kPhi];
    // Course continuous with the (unwrapped) heading.
    f.course = u.x6[kPsi] + detail::wrap_pi(std::atan2(u.vel.y(), u.vel.x()) - u.x6[kPsi]);
  } else {
    const double hv = std::hypot(u.vel.x(), u.vel.y());
    f.airspeed = u.vel.norm();
    f.flight_path_angle = std::atan2(u.vel.z(), hv);
    f.course = std::atan2(u.vel.y(), u.vel.x());
    f.pitch = f.flight_path_angle;
    f.heading = f.course;
    f.bank = 0.0;
    if ((C && m.air.on)) {  // airspeed and heading of the air-relative velocity
      const Eigen::Vector3d va = u.vel - u.air.wind;
      f.airspeed = va.norm();
      f.heading = f.course + detail::wrap_pi(std::atan2(va.y(), va.x()) - f.course);
      f.pitch = std::atan2(va.z(), std::hypot(va.x(), va.y()));
    }
  }
  return f;
}

// The plants (simulation_plant.cpp).
Eigen::Vector3d linear_velocity(const LonAug& lon, const LatAug& lat, const TrimPoint& t);
Eigen::Vector3d nonlinear_velocity(const State& x);
void advance_linear(const LinearStep& ls, const TrimPoint& trim, double h, int sub, UavWork& u);

}  // namespace loop
}  // namespace uavform
