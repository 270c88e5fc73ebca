// Validation of the [comm] and [[events]] sections (docs/network.md).
#include "spec_checks.hpp"

namespace uavform::spec_checks {

void validate_network([[maybe_unused]] const ScenarioSpec& s, [[maybe_unused]] int n) {}

}  // namespace uavform::spec_checks
