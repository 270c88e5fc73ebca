// The formation simulator's run (docs/architecture.md): a Simulation owns one run's
// workspace over a shared model and steps it through the phases of simulation_phases.cpp;
// simulate() is a Simulation run to its end.

#include "uavform/simulation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "simulation_loop.hpp"

namespace uavform {

Simulation::Simulation(const ScenarioSpec& spec, std::uint64_t seed, std::uint64_t run,
                       std::optional<std::uint64_t> max_output_bytes, int threads)
    : Simulation(make_simulation_model(spec), seed, run, max_output_bytes, threads) {}

Simulation::Simulation(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
                       std::uint64_t run, std::optional<std::uint64_t> max_output_bytes,
                       int threads)
    : Simulation(std::move(model), seed, run, max_output_bytes, threads, OutputStream{}) {}

Simulation::Simulation(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
                       std::uint64_t run, std::optional<std::uint64_t> max_output_bytes,
                       int threads, OutputStream stream)
    : work_(std::make_unique<SimulationWorkspace>()) {
  if (threads < 1 || threads > 1024) {
    throw std::invalid_argument("threads = " + std::to_string(threads) +
                                " must be between 1 and 1024");
  }
  // OutputStream{} (records 0, no sink): the whole output in memory.
  if (stream.records != 0 || stream.sink) {
    if (stream.records < 1) {
      throw std::invalid_argument(
          "stream.records (chunk_records) = " + std::to_string(stream.records) + " must be >= 1");
    }
    if (!stream.sink) throw std::invalid_argument("stream.sink: must be set");
    work_->chunk = stream.records;
    work_->sink = std::move(stream.sink);
  }
  if (threads > 1) work_->pool = std::make_unique<loop::Pool>(threads);
  reset(std::move(model), seed, run, max_output_bytes);
}

void Simulation::set_guidance(std::shared_ptr<GuidanceLaw> law) { work_->law = std::move(law); }

const GuidanceObservation& Simulation::observation() {
  loop::observation(*model_, *work_, work_->obs);
  return work_->obs;
}

int Simulation::threads() const { return work_->pool ? work_->pool->size() : 1; }

Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;
Simulation::~Simulation() = default;

void Simulation::reset(std::shared_ptr<const SimulationModel> model, std::uint64_t seed,
                       std::uint64_t run, std::optional<std::uint64_t> max_output_bytes) {
  if (!model) throw std::invalid_argument("model: must not be null");
  // Checked before the buffers grow (a run that fits where the last one did is not).
  if (!model_ || max_output_bytes || model->output_bytes > model_->output_bytes) {
    loop::check_output_budget(*model, max_output_bytes, work_ ? work_->chunk : 0);
  }
  model_ = std::move(model);
  if (!work_) work_ = std::make_unique<SimulationWorkspace>();
  loop::allocate(*model_, *work_);
  loop::start_run(*model_, seed, run, *work_);
  loop::observe(*model_, *work_);
}

bool Simulation::step(std::int64_t k) {
  if (k < 0) throw std::invalid_argument("k = " + std::to_string(k) + " must be >= 0");
  SimulationWorkspace& w = *work_;
  for (std::int64_t q = 0; q < k && !w.finished; ++q) {
    loop::advance(*model_, w);
    if (!w.finished) loop::observe(*model_, w);
  }
  return !w.finished;
}

void Simulation::run() {
  while (!work_->finished) step(1);
}

double Simulation::time() const { return static_cast<double>(work_->k) * model_->dt; }
std::int64_t Simulation::steps_done() const { return work_->k; }
std::int64_t Simulation::total_steps() const { return model_->steps; }
bool Simulation::finished() const { return work_->finished; }
const ScenarioSpec& Simulation::spec() const { return model_->spec; }
const SimulationOutput& Simulation::output() const { return work_->out; }

FleetState Simulation::state() const {
  const SimulationModel& m = *model_;
  FleetState s;
  s.position.resize(3, m.n);
  s.velocity.resize(3, m.n);
  for (auto* v : {&s.airspeed, &s.flight_path_angle, &s.course, &s.heading, &s.pitch, &s.bank}) {
    v->resize(m.n);
  }
  for (int i = 0; i < m.n; ++i) {
    const loop::UavWork& u = work_->uav[static_cast<std::size_t>(i)];
    s.position.col(i) = u.pos;
    s.velocity.col(i) = u.vel;
    const loop::FlightVariables f = loop::flight_variables(m, u);
    s.airspeed[i] = f.airspeed;
    s.flight_path_angle[i] = f.flight_path_angle;
    s.course[i] = f.course;
    s.heading[i] = f.heading;
    s.pitch[i] = f.pitch;
    s.bank[i] = f.bank;
  }
  return s;
}

SimulationOutput Simulation::result() const {
  const SimulationOutput& o = work_->out;
  const Eigen::Index N = o.records, rows = N - o.first;  // rows: of the per-UAV series
  SimulationOutput r;
  r.n = o.n;
  r.records = N;
  r.first = o.first;
  r.time = o.time.head(N);
  r.formation_error = o.formation_error.head(N);
  r.min_separation = o.min_separation.head(N);
  r.closest_pair = o.closest_pair.topRows(N);
  if (o.leader_position.size() != 0) r.leader_position = o.leader_position.topRows(N);
  for (auto series : SimulationOutput::kPerUavSeries) {
    if ((o.*series).size() != 0) r.*series = (o.*series).topRows(rows);
  }
  r.links = o.links;
  if (model_->net.on) loop::link_stats(*model_, *work_, r.links);
  r.diverged = o.diverged;
  r.diverged_at = o.diverged_at;
  r.diverged_uav = o.diverged_uav;
  r.reason = o.reason;
  loop::metrics(model_->spec, r);
  return r;
}

SimulationOutput Simulation::take_result() {
  if (model_->net.on) loop::finish_link_stats(*model_, *work_);
  SimulationOutput out = std::move(work_->out);
  work_->out = SimulationOutput{};
  work_->out.n = out.n;
  // Cut the buffers at the last record.
  const Eigen::Index N = out.records, rows = N - out.first;
  if (N < out.time.size()) {
    out.time.conservativeResize(N);
    out.formation_error.conservativeResize(N);
    out.min_separation.conservativeResize(N);
    for (auto* s : {&out.closest_pair, &out.leader_position}) {
      if (s->size() != 0) s->conservativeResize(N, Eigen::NoChange);
    }
  }
  if (rows < out.position.rows()) {
    for (auto series : SimulationOutput::kPerUavSeries) {
      if ((out.*series).size() != 0) (out.*series).conservativeResize(rows, Eigen::NoChange);
    }
  }
  if (!work_->finished) loop::metrics(model_->spec, out);
  work_->finished = true;  // nothing left to record into
  return out;
}

SimulationOutput simulate(const ScenarioSpec& s, std::uint64_t seed, std::uint64_t run,
                          std::optional<std::uint64_t> max_output_bytes, int threads) {
  Simulation sim(s, seed, run, max_output_bytes, threads);
  sim.run();
  return sim.take_result();
}

std::pair<double, double> estimator_gains(double pole1, double pole2) {
  if (!std::isfinite(pole1) || !std::isfinite(pole2) || !(pole1 < 0.0) || !(pole2 < 0.0)) {
    throw std::invalid_argument("sync: estimator poles must be finite and < 0");
  }
  return {-(pole1 + pole2), pole1 * pole2};
}

}  // namespace uavform
