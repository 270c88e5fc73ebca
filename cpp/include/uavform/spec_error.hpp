// The error of a parameter out of range or inconsistent, named by its key path as a scenario
// TOML file spells it (docs/scenarios.md): scenario validation (scenario_spec.hpp) and the
// inner-loop design (servo.hpp) throw it.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace uavform {

// path() is the key path of the field ("uavs[3].airspeed", "sync.c", "servo.poles_lon"),
// detail() says what is wrong; what() is "path: detail".
class SpecError : public std::invalid_argument {
 public:
  SpecError(std::string path, const std::string& detail)
      : std::invalid_argument(path + ": " + detail), path_(std::move(path)), detail_(detail) {}
  const std::string& path() const noexcept { return path_; }
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string path_;
  std::string detail_;
};

}  // namespace uavform
