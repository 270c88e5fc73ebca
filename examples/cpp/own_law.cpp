// A guidance law of one's own flown from C++ (docs/own_law.md): a saturated
// proportional–derivative law on the consensus errors, written as a uavform::GuidanceLaw, flies
// the paper scenario (paper_scenario.hpp) through the same conversion, servo, plant and noise as
// the built-in law. Prints the settling time, the steady-state error and the final positions.
//
// usage: own_law [seed]     (seed: a non-negative integer, default 0)
//
// uavform.laws.saturated_pd_law(kp, kd, max_acceleration) is the same law in Python;
// check_own_law.py flies both and compares what they print.
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>

#include "paper_scenario.hpp"
#include "uavform/guidance_law.hpp"
#include "uavform/simulation.hpp"

namespace {

// a_i = a_ff − sat(kp e_i + kd ė_i): e_i, ė_i the weighted sums over the links in use of the
// formation-coordinate differences (position and velocity, each less its slot's), sat scaling
// a vector down to the norm a_max, a_ff the slots' acceleration (docs/own_law.md).
class SaturatedPd final : public uavform::GuidanceLaw {
 public:
  SaturatedPd(double kp, double kd, double a_max) : kp_(kp), kd_(kd), a_max_(a_max) {}

  void command(const uavform::GuidanceObservation& o,
               Eigen::Ref<Eigen::Matrix3Xd> acceleration) override {
    for (int i = 0; i < o.n; ++i) {
      const Eigen::Vector3d p = o.position.col(i) - o.offsets.col(i);
      const Eigen::Vector3d v = o.velocity.col(i) - o.offset_velocity.col(i);
      Eigen::Vector3d ep = Eigen::Vector3d::Zero(), ev = Eigen::Vector3d::Zero();
      for (int l = o.indptr[static_cast<std::size_t>(i)];
           l < o.indptr[static_cast<std::size_t>(i) + 1]; ++l) {
        if (!o.active[static_cast<std::size_t>(l)]) continue;
        ep += o.weights[l] * (p - (o.received_position.col(l) - o.received_offsets.col(l)));
        ev += o.weights[l] * (v - (o.received_velocity.col(l) - o.received_offset_velocity.col(l)));
      }
      const Eigen::Vector3d u = kp_ * ep + kd_ * ev;
      const double norm = u.norm();
      const double scale = norm > a_max_ ? a_max_ / norm : 1.0;
      acceleration.col(i) = o.offset_acceleration.col(i) - scale * u;
    }
  }

 private:
  double kp_, kd_, a_max_;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc > 2) throw std::invalid_argument("usage: own_law [seed]");
    const std::uint64_t seed = argc == 2 ? example::parse_seed(argv[1]) : 0;
    uavform::Simulation sim(example::paper_scenario(), seed);
    sim.set_guidance(std::make_shared<SaturatedPd>(1.0, 6.0, 0.5));
    sim.run();
    const uavform::SimulationOutput out = sim.take_result();
    if (out.diverged) {
      std::fprintf(stderr, "diverged at t = %g s (UAV %d): %s\n", out.diverged_at,
                   out.diverged_uav + 1, out.reason.c_str());
      return 1;
    }
    std::printf("saturated PD law (kp 1, kd 6, max 0.5 m/s^2), seed %llu\n",
                static_cast<unsigned long long>(seed));
    std::printf("settling_time %s s\n",
                out.settling_time ? example::exact(*out.settling_time).c_str() : "none");
    std::printf("steady_state_error %s m\n", example::exact(out.steady_state_error).c_str());
    const Eigen::Index last = out.records - 1;
    for (int i = 0; i < out.n; ++i) {
      std::printf("final_position %d %s %s %s\n", i,
                  example::exact(out.position(last, 3 * i)).c_str(),
                  example::exact(out.position(last, 3 * i + 1)).c_str(),
                  example::exact(out.position(last, 3 * i + 2)).c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "own_law: %s\n", e.what());
    return 2;
  }
}
