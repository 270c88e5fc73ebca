// The wind field of the formation simulator (docs/wind.md): steady wind, 1 − cosine gusts and
// Dryden turbulence with its correlation across the formation, and how the plants take it.
// Private to the library. The loop holds one AirModel in the model, one AirUav per UAV and
// one AirField per run; everything here is idle while AirModel::on is false (still air).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "small_angle.hpp"
#include "uavform/air_spec.hpp"
#include "uavform/dryden.hpp"
#include "uavform/noise.hpp"

namespace uavform {

struct ScenarioSpec;
struct SimulationModel;
struct SimulationWorkspace;
namespace loop {
struct UavWork;
}

namespace air {

// A velocity's angles against a course whose cos and sin are (c, s): its turn from the course
// (within ±π) and its flight-path angle (docs/wind.md).
struct VelocityAngles {
  double turn = 0.0, flight_path = 0.0;
};
inline VelocityAngles velocity_angles(const Eigen::Vector3d& v, double c, double s) {
  const double along = v.x() * c + v.y() * s, across = v.y() * c - v.x() * s;
  return {small_angle::atan2(across, along),
          small_angle::atan2(v.z(), std::sqrt(v.x() * v.x() + v.y() * v.y()))};
}

// G (north, east, up) to NED.
inline Eigen::Vector3d to_ned(const Eigen::Vector3d& g) { return {g.x(), g.y(), -g.z()}; }

// The Dryden forming filters over one step dt at airspeed V, discretized exactly: the state
// transition Φ = exp(A dt) and the driving noise's covariance Q_d = P − Φ P Φᵀ (P the
// continuous stationary covariance), drawn with its Cholesky factor, so that the discrete
// process has the stationary covariance P and each output the variance σ² whatever dt.
// States [x_u | x_v1, x_v2 | x_w1, x_w2].
struct DrydenStep {
  double phi_u = 0.0, q_u = 0.0, p_u = 0.0;  // transition, √Q_d, √P of the u filter
  Eigen::Matrix2d phi_v = Eigen::Matrix2d::Zero(), phi_w = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d q_v = Eigen::Matrix2d::Zero(), q_w = Eigen::Matrix2d::Zero();  // chol(Q_d)
  Eigen::Matrix2d p_v = Eigen::Matrix2d::Zero(), p_w = Eigen::Matrix2d::Zero();  // chol(P)
  Eigen::RowVector2d c_v = Eigen::RowVector2d::Zero(), c_w = Eigen::RowVector2d::Zero();

  static DrydenStep make(const Eigen::Vector3d& sigma, const Eigen::Vector3d& length,
                         double airspeed, double dt);
};

// One realization of the filters: its state and its random stream.
struct DrydenState {
  double u = 0.0;
  Eigen::Vector2d v = Eigen::Vector2d::Zero(), w = Eigen::Vector2d::Zero();
  NormalStream rng;

  // A draw from the stationary distribution (normals in the order u, v1, v2, w1, w2).
  void start(const DrydenStep& d, std::uint64_t key);
  void advance(const DrydenStep& d);
  // (u, v, w) turbulence components [m/s].
  [[nodiscard]] Eigen::Vector3d output(const DrydenStep& d) const {
    return {u, d.c_v.dot(v), d.c_w.dot(w)};
  }
};

// The frozen field's grid spacing per shortest scale length (docs/wind.md, "The frozen
// field"): linear interpolation between samples this far apart keeps each component's
// variance within 0.4 % of σ² everywhere between them.
inline constexpr double kFrozenGridPerLength = 1.0 / 200;
// The frozen field's mixing across the formation (docs/wind.md, "Across the formation's width
// and height"): its factor is recomputed once a slot's cross-track position has moved this far
// (per shortest scale length) from where it was factored, which bounds the error of each
// correlation to about 1.5 / 1000 (0.15 %).
inline constexpr double kAcrossTolerancePerLength = 1.0 / 1000;
// At most this many UAVs in one frozen field: the mixing costs O(n²) per step and n² doubles
// per component, its factorization O(n³).
inline constexpr int kMaxFrozenUavs = 2048;
// At most this many samples in the frozen field (every UAV's along-track field together).
inline constexpr double kMaxFrozenSamples = 1 << 24;

// The model's part (built once from the spec).
struct AirModel {
  bool on = false;          // any wind at all: off ⇒ the still-air loop, untouched
  bool turbulence = false;  // Dryden on
  TurbulenceCorrelation correlation = TurbulenceCorrelation::kFrozen;
  DrydenParameters dryden;  // what the filters were made of
  DrydenStep step;          // the filters over dt (`frozen`: over ds / V) at the trim airspeed
  double ds = 0.0;          // frozen field: grid spacing [m]
  double inv_ds = 0.0;      // and its reciprocal
  int ring = 0;             // frozen field: samples kept (per UAV's field)
  double across_tolerance = 0.0;  // frozen field: slot movement that refactors the mixing [m]
  double estimate_gain = 0.0;     // wind estimate: 1 − exp(−dt/τ)
};

// One UAV's part.
struct AirUav {
  Eigen::Vector3d wind = Eigen::Vector3d::Zero();      // total wind at the UAV now, G
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();  // ŵ, low-passed (`integrated`)
  double path = 0.0;        // with gusts: air-relative path length flown since t = 0 [m]
  double coordinate = 0.0;  // `frozen`: along-track coordinate in the air mass [m]
  DrydenState turbulence;   // `independent`
};

// The frozen field's mixing across the formation (docs/wind.md): per component a the
// symmetric square root C_a of the correlation matrix of the slots' cross-track separations,
// and the cross-track positions (right, up) it was made for.
struct AcrossMixing {
  Eigen::MatrixXd mix[3];          // C_u, C_v, C_w (n × n, symmetric)
  Eigen::Matrix2Xd factored, now;  // slots' (right, up) when factored, and this step's
  Eigen::MatrixXd corr, scaled;    // scratch: R_a, V_a Λ_a^½
  bool valid = false;              // a factor made this run
};

// The run's shared part: the common stream, the frozen field, the gusts' start paths.
struct AirField {
  DrydenState state;  // `common`
  // `frozen`: one along-track field per UAV (stream index = the UAV), and the ring over grid
  // indices of their samples, slot k at [3 n k, 3 n (k + 1)): component a of field j at
  // 3 n k + a n + j.
  std::vector<DrydenState> fields;
  std::vector<double> samples;
  AcrossMixing across;
  std::int64_t newest = 0;              // grid index of the newest sample
  std::int64_t oldest = 0;              // lowest grid index ever generated
  Eigen::Vector2d direction{1.0, 0.0};  // formation's mean air-relative horizontal course
  double path = 0.0;                    // `frozen`: the centre's path along it [m]
  std::vector<double> gust_path0;       // per (gust, UAV): path at the gust's start, NaN before
};

// Whether the scenario's air moves (a steady wind, a gust or turbulence): the plants then
// fly air-relative and the integrated conversion estimates the wind.
bool moving(const ScenarioSpec& s);
AirModel make_model(const ScenarioSpec& s, double dt);
void allocate(const SimulationModel& m, SimulationWorkspace& w);
// The wind at t = 0 at every UAV; the plants' air-relative start becomes ground velocity
// v_g(0) = v_a(0) + w(0, ρ(0)).
void start(const SimulationModel& m, std::uint64_t seed, std::uint64_t run, SimulationWorkspace& w);
// After the plant step to t (all UAVs): the path lengths, the turbulence, the new wind at
// every UAV, and the change of the wind taken by the air-relative velocity.
void update(const SimulationModel& m, SimulationWorkspace& w, double t);
// The UAV's wind estimate ŵ over the step (`integrated` conversion): a first-order low-pass
// of measured ground velocity minus air-relative velocity.
void estimate_wind(const SimulationModel& m, loop::UavWork& u);
// Row q of the wind and ground-speed series (per-UAV series: q counts from out.first).
void record(const SimulationModel& m, SimulationWorkspace& w, Eigen::Index q);
// Bytes those series add to one record.
std::uint64_t bytes_per_record(const SimulationModel& m);

}  // namespace air
}  // namespace uavform
