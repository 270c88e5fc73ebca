// The uavform C++ core used from C++ alone (docs/cpp.md): design the inner loop of the paper
// UAV, fly the paper scenario (paper_scenario.hpp) and print the trim, the settling time and
// the steady-state error (docs/metrics.md).
//
// usage: paper_formation [seed]     (seed: a non-negative integer, default 0)
//
// The run draws the same noise streams as uavform.simulate(uavform.Scenario.paper(),
// seed=seed), so both print the same settling time and steady-state error, bit for bit.
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>

#include "paper_scenario.hpp"
#include "uavform/simulation.hpp"

using example::exact;
using example::kRadToDeg;
using example::paper_scenario;
using example::parse_seed;

int main(int argc, char** argv) {
  try {
    if (argc > 2) throw std::invalid_argument("usage: paper_formation [seed]");
    const std::uint64_t seed = argc == 2 ? parse_seed(argv[1]) : 0;
    const uavform::ScenarioSpec spec = paper_scenario();
    const uavform::TrimPoint& t = spec.servo.trim;
    std::printf("trim at %.1f m/s, %.0f m: alpha %.4f deg, elevator %.4f deg, throttle %.4f\n",
                t.airspeed, t.altitude, t.alpha * kRadToDeg, t.elevator * kRadToDeg, t.throttle);

    const uavform::SimulationOutput out = uavform::simulate(spec, seed);
    if (out.diverged) {
      std::fprintf(stderr, "diverged at t = %g s (UAV %d): %s\n", out.diverged_at,
                   out.diverged_uav + 1, out.reason.c_str());
      return 1;
    }
    std::printf("seed %llu: %lld records over %.0f s\n", static_cast<unsigned long long>(seed),
                static_cast<long long>(out.records), spec.duration);
    if (!out.settling_time) {
      std::fprintf(stderr, "the formation error never settled below %g m\n", spec.settle_threshold);
      return 1;
    }
    std::printf("settling_time %s s\n", exact(*out.settling_time).c_str());
    std::printf("steady_state_error %s m\n", exact(out.steady_state_error).c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "paper_formation: %s\n", e.what());
    return 2;
  }
}
