#include "uavform/atmosphere.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace uavform {

double isa_density(double altitude) {
  if (!std::isfinite(altitude) || altitude < kIsaFloor || altitude > kIsaTropopause) {
    throw std::invalid_argument("altitude = " + std::to_string(altitude) +
                                " m must be within the ISA troposphere [-1000, 11000] m");
  }
  return isa_density_unchecked(altitude);
}

}  // namespace uavform
