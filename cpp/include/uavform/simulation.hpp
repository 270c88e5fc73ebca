// The formation simulator as an object that steps (docs/architecture.md): the closed loop
// of Eqs. (1)–(6), (13), (19), (27)–(32) over a params/state split. A SimulationModel is
// built once from a ScenarioSpec (validated; the zero-order-hold matrices, step and record
// counts) and shared, read-only, by every run of it; a Simulation owns one run's workspace
// (the UAVs, the messages of a step, the output buffers), allocated once.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "uavform/scenario_spec.hpp"
#include "uavform/simulator.hpp"

namespace uavform {

// The recorded series of a run would not fit: thrown before anything is allocated. A
// SpecError at record_every (the field that makes them fit), so every entry point reports
// it as a scenario error with its key path.
class OutputTooLarge : public SpecError {
 public:
  OutputTooLarge(std::uint64_t bytes_needed, std::uint64_t limit, std::int64_t record_every_fit);
  [[nodiscard]] std::uint64_t bytes_needed() const { return bytes_needed_; }
  [[nodiscard]] std::uint64_t limit() const { return limit_; }
  // The smallest record_every whose output fits the limit; 0 when none does.
  [[nodiscard]] std::int64_t record_every_fit() const { return record_every_fit_; }

 private:
  std::uint64_t bytes_needed_, limit_;
  std::int64_t record_every_fit_;
};

// Bytes of every recorded series of one run of s (time, positions, e*, the six flight
// variables, slot and formation errors, and those of the features on: wind and ground speed,
// message ages, the UAVs in the formation). Validates s.
std::uint64_t output_bytes(const ScenarioSpec& s);
// Memory the system can still hand out: MemAvailable of /proc/meminfo, else the free pages.
std::uint64_t available_memory_bytes();

struct SimulationModel;  // defined inside the library
// Validates s (std::invalid_argument naming the field; "duration" when duration / dt steps
// cannot be counted exactly, beyond 2^53) and derives what every run of it shares.
std::shared_ptr<const SimulationModel> make_simulation_model(const ScenarioSpec& s);

struct SimulationWorkspace;  // defined inside the library

// The state of every UAV now (columns / entries are UAVs; G: north, east, up).
struct FleetState {
  Eigen::Matrix3Xd position, velocity;  // true position [m] and velocity [m/s] in G
  Eigen::VectorXd airspeed, flight_path_angle, course, heading, pitch, bank;  // [m/s], [rad]
};

class Simulation {
 public:
  // One run: the noise of UAV i is drawn from NormalStream(stream_key(seed, run, i)). Throws
  // OutputTooLarge, before allocating, when the recorded series need more than
  // max_output_bytes (default: the available memory).
  Simulation(const ScenarioSpec& spec, std::uint64_t seed, std::uint64_t run = 0,
             std::optional<std::uint64_t> max_output_bytes = std::nullopt);
  Simulation(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
             std::uint64_t run = 0, std::optional<std::uint64_t> max_output_bytes = std::nullopt);
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;
  ~Simulation();

  // Start again as run `run` of `seed` on `model`, reusing the buffers when the sizes allow
  // (the output budget is checked again when they would grow, or with an explicit limit).
  void reset(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
             std::uint64_t run = 0, std::optional<std::uint64_t> max_output_bytes = std::nullopt);

  // Advance k steps of dt (k >= 0), stopping early at the end or at a divergence. Returns
  // whether the run can go on: false once finished, and a no-op then.
  bool step(std::int64_t k = 1);
  void run();  // to the end

  [[nodiscard]] double time() const;
  [[nodiscard]] std::int64_t steps_done() const;
  [[nodiscard]] std::int64_t total_steps() const;
  [[nodiscard]] bool finished() const;
  [[nodiscard]] const ScenarioSpec& spec() const;
  [[nodiscard]] FleetState state() const;
  // The buffers: rows [0, records) hold what has been recorded so far; settling time and
  // steady-state error are set once the run has finished.
  [[nodiscard]] const SimulationOutput& output() const;
  // A copy of the rows recorded so far, with the metrics of those rows.
  [[nodiscard]] SimulationOutput result() const;
  // The output itself, cut at the last record; ends the run (its output is left empty).
  SimulationOutput take_result();

 private:
  std::shared_ptr<const SimulationModel> model_;
  std::unique_ptr<SimulationWorkspace> work_;
};

}  // namespace uavform
