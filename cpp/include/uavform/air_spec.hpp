// The air a formation flies in (docs/wind.md): a steady wind, discrete 1 − cosine gusts and
// Dryden turbulence, with the turbulence's correlation across the formation. All off by
// default (still air).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uavform {

// A discrete gust (MIL-F-8785C "1 − cosine"): w = A/2 (1 − cos(π s / d_m)) for
// 0 <= s <= 2 d_m, s the distance a UAV has flown through the air since `start`.
struct GustSpec {
  double start = 0.0;                                   // [s]
  double length = 0.0;                                  // d_m [m], > 0
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();  // A in G [m/s]
};

struct WindSpec {
  Eigen::Vector3d steady = Eigen::Vector3d::Zero();  // G [m/s]
  std::vector<GustSpec> gusts;
};

enum class TurbulenceModel { kNone, kDryden };
// The intensity tables of the Dryden model (light, moderate, interpolated in altitude), or
// the explicit sigma and length of the spec.
enum class TurbulenceIntensity { kExplicit, kLight, kModerate };
// independent: one stream per UAV; common: one stream, the same gust at every UAV at the
// same time; frozen: one field frozen in the air mass along the mean direction of flight,
// met by each UAV at its own along-track coordinate.
enum class TurbulenceCorrelation { kIndependent, kCommon, kFrozen };

struct TurbulenceSpec {
  TurbulenceModel model = TurbulenceModel::kNone;
  TurbulenceIntensity intensity = TurbulenceIntensity::kExplicit;
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();   // σ_u, σ_v, σ_w [m/s] (explicit)
  Eigen::Vector3d length = Eigen::Vector3d::Zero();  // L_u, L_v, L_w [m] (explicit)
  TurbulenceCorrelation correlation = TurbulenceCorrelation::kFrozen;
  double altitude = 0.0;  // where the intensity tables are read [m]; 0: the trim altitude
  double airspeed = 0.0;  // the airspeed the forming filters are made for [m/s]; 0: the trim's
};

}  // namespace uavform
