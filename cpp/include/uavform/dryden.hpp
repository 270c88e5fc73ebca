// The air a formation flies in (docs/wind.md): the Dryden turbulence intensities of the
// MIL-F-8785C tables as Beard & McLain (2012, Table 4.1) give them.
#pragma once

#include <Eigen/Core>

#include "uavform/air_spec.hpp"

namespace uavform {

// Standard deviations σ_u, σ_v, σ_w [m/s] and scale lengths L_u, L_v, L_w [m] of the Dryden
// model: u along the air-relative horizontal course, v to its right, w up.
struct DrydenParameters {
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d length = Eigen::Vector3d::Zero();
};

// The light or moderate intensity at `altitude` [m]: the 50 m and 600 m rows of the table,
// linear in altitude between them, the end rows outside. Throws SpecError
// ("turbulence.intensity") for kExplicit (whose values are the spec's own sigma and length)
// and ("turbulence.altitude") for a non-finite altitude.
DrydenParameters dryden_parameters(TurbulenceIntensity intensity, double altitude);

// The parameters a turbulence spec means at `altitude`: the table's for light and moderate,
// the spec's sigma and length for kExplicit.
DrydenParameters dryden_parameters(const TurbulenceSpec& spec, double altitude);

}  // namespace uavform
