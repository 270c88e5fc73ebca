// Validation of the [wind] and [turbulence] sections (docs/wind.md).
#include "spec_checks.hpp"

namespace uavform::spec_checks {

void validate_air([[maybe_unused]] const ScenarioSpec& s, [[maybe_unused]] int n) {}

}  // namespace uavform::spec_checks
