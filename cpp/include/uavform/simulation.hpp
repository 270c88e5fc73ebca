// The formation simulator (docs/architecture.md): the paper's whole closed loop, Eqs. (1)–(6),
// (13), (19), (27)–(32) (docs/guidance.md, docs/synchronization.md, docs/metrics.md), what one
// run records (SimulationOutput), simulate() for a whole run and Simulation, which steps it
// over a params/state split. A SimulationModel is
// built once from a ScenarioSpec (validated; the zero-order-hold matrices, step and record
// counts) and shared, read-only, by every run of it; a Simulation owns one run's workspace
// (the UAVs, the messages of a step, the output buffers), allocated once.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "uavform/guidance_law.hpp"
#include "uavform/scenario_spec.hpp"

namespace uavform {

// What a run records (docs/metrics.md). The series of the fleet (time, formation error,
// minimum separation and its pair, the leader) hold rows [0, records). The per-UAV series
// (positions, e*, flight variables, slot errors, wind, ground speed, in-formation flags,
// message ages) hold records [first, records) in rows [0, records - first): first is 0
// unless the run streams its output (OutputStream below).
struct SimulationOutput {
  int n = 0;
  Eigen::Index records = 0;
  Eigen::Index first = 0;
  using Series = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::VectorXd time;  // (N)
  Series position;       // (N, 3 n): row r holds x, y, z of UAV 0, 1, ...
  Series cross_coupled;  // (N, 3 n): e*_i, zeros when sync is off
  Series airspeed, flight_path_angle, course, pitch, heading, bank, slot_error;  // (N, n)
  Eigen::VectorXd formation_error;                                               // (N)
  // The smallest distance between two UAVs in the formation [m] (+inf below two), and the
  // pair (i < j; −1 below two) (docs/missions.md).
  Eigen::VectorXd min_separation;  // (N)
  Series closest_pair;             // (N, 2)
  Series leader_position;          // (N, 3): the virtual leader, G (with a leader, else 0 x 0)
  // Series of the real-world conditions, recorded only when their feature is on (else 0 x 0):
  Series wind;          // (N, 3 n): the total wind at each UAV, G [m/s] (wind or turbulence on)
  Series ground_speed;  // (N, n): |ground velocity| [m/s] (wind or turbulence on)
  Series active;        // (N, n): 1 while the UAV is in the formation, 0 once lost (events on)
  Series message_age;   // (N, n): mean age of the neighbour data a UAV used [s] (network on)
  // Per link of the topology (its CSR order: receivers in turn, senders in order), when the
  // network or events are on (else empty).
  struct LinkStats {
    std::vector<int> sender, receiver;
    std::vector<std::int64_t> sent, delivered, lost;
    std::vector<double> mean_age, max_age;  // of the data used [s]
  } links;
  // The per-UAV series (rows counted from `first`), for code that treats them alike; the
  // series of a feature that is off are 0 x 0.
  static constexpr std::array<Series SimulationOutput::*, 13> kPerUavSeries = {
      &SimulationOutput::position,     &SimulationOutput::cross_coupled,
      &SimulationOutput::airspeed,     &SimulationOutput::flight_path_angle,
      &SimulationOutput::course,       &SimulationOutput::pitch,
      &SimulationOutput::heading,      &SimulationOutput::bank,
      &SimulationOutput::slot_error,   &SimulationOutput::wind,
      &SimulationOutput::ground_speed, &SimulationOutput::active,
      &SimulationOutput::message_age};
  bool diverged = false;
  double diverged_at = 0.0;
  int diverged_uav = -1;
  std::string reason;
  std::optional<double> settling_time;
  double steady_state_error = 0.0;  // 0 when diverged; NaN when its window is empty
};

// One run. The noise of UAV i is drawn from NormalStream(stream_key(seed, run, i)). Throws
// OutputTooLarge (below) before allocating when the recorded series would need more
// than max_output_bytes (default: the available memory).
SimulationOutput simulate(const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run = 0,
                          std::optional<std::uint64_t> max_output_bytes = std::nullopt,
                          int threads = 1);

// Per-axis estimator gains K3, K4 from two error-dynamics poles (s^2 + K3 s + K4).
std::pair<double, double> estimator_gains(double pole1, double pole2);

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

// A run that streams its output (docs/architecture.md, "Streamed output"): the per-UAV
// series hold at most `records` records (>= 1). When they are full and the next record is
// due, `sink` is called with the output (rows [0, records - first) of its per-UAV series are
// records [first, records); the fleet series hold every record so far) and the per-UAV rows
// are emptied: memory stays O(n · records) for any duration, plus a few scalars a record. An
// exception from the sink ends the run (finished(); the chunk stays in output()) and
// propagates out of step().
struct OutputStream {
  Eigen::Index records = 0;
  std::function<void(const SimulationOutput&)> sink;
};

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
  // `threads` (>= 1) run the per-UAV phases of each step (docs/architecture.md, "Threads");
  // the results are the same bit for bit for any number.
  Simulation(const ScenarioSpec& spec, std::uint64_t seed, std::uint64_t run = 0,
             std::optional<std::uint64_t> max_output_bytes = std::nullopt, int threads = 1);
  Simulation(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
             std::uint64_t run = 0, std::optional<std::uint64_t> max_output_bytes = std::nullopt,
             int threads = 1);
  // A run that streams its output into `stream.sink` (OutputStream above); the budget then
  // covers the fleet series and one chunk.
  Simulation(std::shared_ptr<const SimulationModel> model, std::uint64_t seed, std::uint64_t run,
             std::optional<std::uint64_t> max_output_bytes, int threads, OutputStream stream);
  Simulation(Simulation&&) noexcept;
  Simulation& operator=(Simulation&&) noexcept;
  ~Simulation();

  // Start again as run `run` of `seed` on `model`, reusing the buffers when the sizes allow
  // (the output budget is checked again when they would grow, or with an explicit limit).
  void reset(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
             std::uint64_t run = 0, std::optional<std::uint64_t> max_output_bytes = std::nullopt);
  [[nodiscard]] int threads() const;

  // Fly `law` in place of the built-in guidance from the next step on (docs/own_law.md):
  // once per step it gets the observation at t_k and commands every UAV's acceleration in G;
  // null restores the built-in law. Kept across reset().
  void set_guidance(std::shared_ptr<GuidanceLaw> law);
  // What a guidance law sees now, at t_k (valid until the next step or reset).
  const GuidanceObservation& observation();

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
  // The buffers: rows [0, records) hold what has been recorded so far (the per-UAV series from
  // `first`, see SimulationOutput); settling time and steady-state error are set once the run
  // has finished.
  [[nodiscard]] const SimulationOutput& output() const;
  // A copy of the rows recorded so far, with the metrics of those rows.
  [[nodiscard]] SimulationOutput result() const;
  // The output itself, cut at the last record; ends the run (its output is left empty). A
  // streamed run's per-UAV series hold the records not yet handed to the sink.
  SimulationOutput take_result();

 private:
  std::shared_ptr<const SimulationModel> model_;
  std::unique_ptr<SimulationWorkspace> work_;
};

}  // namespace uavform
