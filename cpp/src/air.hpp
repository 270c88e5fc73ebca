// The wind field of the formation simulator (docs/wind.md): steady wind, 1 − cosine gusts and
// Dryden turbulence with its correlation across the formation, and how the plants take it.
// Private to the library. The loop holds one AirModel in the model, one AirUav per UAV and
// one AirField per run; everything here is idle while AirModel::on is false (still air).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "uavform/air.hpp"
#include "uavform/air_spec.hpp"
#include "uavform/noise.hpp"

namespace uavform {

struct ScenarioSpec;
struct SimulationModel;
struct SimulationWorkspace;
namespace loop {
struct UavWork;
}

namespace air {

// atan(x) and asin(x) by their series through x^15, for |x| <= 1/8 (truncation below
// 2.1e-16 of |x|, about one ulp, for atan, whose first omitted term is x^17/17, and below
// 5e-17 for asin): the angles the wind changes per step, the crab and the flight-path angle
// are mostly that small. Branch-free, so that a loop over the UAVs vectorizes, and evaluated
// by Estrin's scheme (powers of x² in parallel) for a short dependency chain.
// a0 + a1 z + … + a7 z⁷ by Estrin's scheme (also the moving-air plant step's sine and cosine,
// simulation_plant.cpp).
inline double estrin8(double z, const double (&a)[8]) {
  const double z2 = z * z, z4 = z2 * z2;
  return ((a[0] + a[1] * z) + z2 * (a[2] + a[3] * z)) +
         z4 * ((a[4] + a[5] * z) + z2 * (a[6] + a[7] * z));
}

inline double series8(double x, const double (&a)[8]) { return x * estrin8(x * x, a); }

inline double atan_series(double x) {
  static constexpr double a[8] = {1.0,     -1.0 / 3,  1.0 / 5,  -1.0 / 7,
                                  1.0 / 9, -1.0 / 11, 1.0 / 13, -1.0 / 15};
  return series8(x, a);
}

inline double asin_series(double x) {
  static constexpr double a[8] = {1.0,         1.0 / 6,     3.0 / 40,      5.0 / 112,
                                  35.0 / 1152, 63.0 / 2816, 231.0 / 13312, 143.0 / 10240};
  return series8(x, a);
}

// asin(x) through x^9 for |x| <= 1/32 (truncation below 2e-17 of |x|): the turn of the
// air-relative velocity over one step, which the change of the wind keeps that small.
inline double asin_series5(double x) {
  const double z = x * x;
  return x * (1.0 + z * (1.0 / 6 + z * (3.0 / 40 + z * (5.0 / 112 + z * (35.0 / 1152)))));
}

// The series within |x| <= 1/8, libm beyond. One branch, on the rare large argument:
// turbulent angles straddle any finer threshold at random.
inline double atan_small(double x) { return std::abs(x) <= 0.125 ? atan_series(x) : std::atan(x); }
inline double asin_small(double x) { return std::abs(x) <= 0.125 ? asin_series(x) : std::asin(x); }

// A horizontal velocity's angles against a reference direction (c, s) and the vertical, by
// one division: its turn from the direction (along > 0: asin of across / |v_h|, else atan2)
// and its flight-path angle atan(v_z / |v_h|), with 1 / |v_h| (0 when |v_h| = 0).
struct VelocityAngles {
  double turn = 0.0, flight_path = 0.0, inv_horizontal = 0.0;
};
inline VelocityAngles velocity_angles(const Eigen::Vector3d& v, double c, double s) {
  VelocityAngles a;
  const double along = v.x() * c + v.y() * s, across = v.y() * c - v.x() * s;
  const double hv = std::sqrt(v.x() * v.x() + v.y() * v.y());
  if (!(hv > 0.0)) {
    a.flight_path = std::atan2(v.z(), hv);
    return a;
  }
  a.inv_horizontal = 1.0 / hv;
  a.turn = along > 0.0 ? asin_small(across * a.inv_horizontal) : std::atan2(across, along);
  a.flight_path = atan_small(v.z() * a.inv_horizontal);
  return a;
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
  ZigguratStream rng;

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
  // The linear plant's wind map over the UAVs whose wind changed this step, one array per
  // quantity so that the map's arithmetic vectorizes (air.cpp): the UAV, its new air-relative
  // velocity and old course's cos/sin, then the map's along-track speed, turn, flight-path
  // angle, 1/|v_h| and airspeed.
  struct MapBatch {
    std::vector<int> uav;
    std::vector<double> vx, vy, vz, c, s, along, turn, path_angle, inv_h, speed;
    void resize(std::size_t n) {
      uav.resize(n);
      for (auto* v : {&vx, &vy, &vz, &c, &s, &along, &turn, &path_angle, &inv_h, &speed}) {
        v->resize(n);
      }
    }
  } map;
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
// Row r of the wind and ground-speed series.
void record(const SimulationModel& m, SimulationWorkspace& w, Eigen::Index r);
// Bytes those series add to one record.
std::uint64_t bytes_per_record(const SimulationModel& m);

}  // namespace air
}  // namespace uavform
