// The params/state split of the simulator (docs/architecture.md): the model derived once
// from a spec, the output budget checked before anything is allocated, and the workspace of
// a run set to the initial states of docs/scenarios.md.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "simulation_loop.hpp"
#include "uavform/atmosphere.hpp"

namespace uavform {
namespace {

// Steps beyond 2^53 cannot be counted exactly in the double time t = k dt.
constexpr double kMaxSteps = 9007199254740992.0;

// Entries of one record row: time, formation error, minimum separation and its pair (the
// fleet's), positions and e* (3 per UAV), the six flight variables and the slot error (1 per
// UAV each).
constexpr std::uint64_t kFleetEntries = 5;
std::uint64_t bytes_per_record(int n) {
  return sizeof(double) * (kFleetEntries + 13 * static_cast<std::uint64_t>(n));
}

Eigen::Index step_count(const ScenarioSpec& s) {
  const double steps = s.duration / s.dt;
  if (!(steps <= kMaxSteps)) {
    std::ostringstream os;
    os.precision(10);
    os << "duration / dt = " << steps
       << " steps cannot be counted exactly (at most 2^53 = 9007199254740992)";
    throw SpecError("duration", os.str());
  }
  return static_cast<Eigen::Index>(std::llround(steps));
}

// Bytes of `records` rows of `row` bytes, saturated at the uint64 range.
std::uint64_t record_bytes(Eigen::Index records, std::uint64_t row) {
  const double bytes = static_cast<double>(records) * static_cast<double>(row);
  if (!(bytes < 1.8e19)) return std::numeric_limits<std::uint64_t>::max();
  return static_cast<std::uint64_t>(records) * row;
}

std::string what_of(std::uint64_t needed, std::uint64_t limit, std::int64_t fit) {
  std::string s = "the recorded series need " + std::to_string(needed) +
                  " bytes, more than the limit of " + std::to_string(limit) + " bytes";
  if (fit > 0) {
    s += "; record_every = " + std::to_string(fit) + " (or larger) would fit";
  } else {
    s += "; not even one record fits";
  }
  return s;
}

}  // namespace

OutputTooLarge::OutputTooLarge(std::uint64_t bytes_needed, std::uint64_t limit,
                               std::int64_t record_every_fit)
    : SpecError("record_every", what_of(bytes_needed, limit, record_every_fit)),
      bytes_needed_(bytes_needed),
      limit_(limit),
      record_every_fit_(record_every_fit) {}

std::uint64_t output_bytes(const ScenarioSpec& s) { return make_simulation_model(s)->output_bytes; }

std::uint64_t available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit) {
    if (key == "MemAvailable:") return kib * 1024;
  }
  const long pages = sysconf(_SC_AVPHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) {
    return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page);
  }
  return std::numeric_limits<std::uint64_t>::max();  // unknown: no limit of our own
}

std::shared_ptr<const SimulationModel> make_simulation_model(const ScenarioSpec& s) {
  validate(s);
  auto model = std::make_shared<SimulationModel>();
  SimulationModel& m = *model;
  m.spec = s;
  m.n = static_cast<int>(s.uavs.size());
  m.steps = step_count(s);
  m.records = m.steps / s.record_every + 1;
  m.dt = s.dt;
  m.substeps = s.substeps;
  m.h = s.dt / s.substeps;
  m.linear = s.plant == SimPlant::kLinear;
  m.nonlinear = s.plant == SimPlant::kNonlinear;
  m.point_mass = s.plant == SimPlant::kPointMass;
  m.sync_on = s.sync.mode != SyncMode::kOff;
  m.estimator = s.sync.mode == SyncMode::kEstimator;
  m.acceleration_sync = s.sync.mode == SyncMode::kAcceleration;
  m.kinematic = s.conversion == Conversion::kKinematic;
  m.reference_anti_windup = s.reference_anti_windup;
  m.flight_path_limited = s.flight_path_max < std::numeric_limits<double>::infinity();
  m.protect_references = m.reference_anti_windup || m.flight_path_limited;
  m.velocity_frame = s.frame == FormationFrame::kVelocity;
  m.bank_limited = s.bank_max < std::numeric_limits<double>::infinity();
  m.lateral_max = m.bank_limited ? kGravity * std::tan(s.bank_max) : 0.0;
  m.leader = s.leader.enabled;
  m.leader_frame = s.frame == FormationFrame::kLeader;
  m.leader_feedforward = m.leader && s.leader.feedforward;
  m.avoidance = s.avoidance.radius > 0.0 && s.avoidance.gain > 0.0;
  if (m.leader) {
    m.leader_path =
        LeaderPath(s.leader.position0, s.leader.velocity, s.leader.trajectory, m.leader_frame);
  }
  m.has_bias = s.noise.bias.size() != 0;
  m.position_error = loop::PositionErrorModel::make(s.noise, s.dt);
  m.max_airspeed_dev = 9.0 * s.servo.trim.airspeed;
  if (m.linear) m.zoh = loop::LinearStep::make(s.linear, m.h);
  m.plant_options.clip_commands = s.servo.saturation;
  m.link_begin.assign(1, 0);
  for (int i = 0; i < m.n; ++i) {
    for (int j : s.topology.neighbours(i)) m.link_sender.push_back(j);
    m.link_begin.push_back(static_cast<int>(m.link_sender.size()));
  }
  m.air = air::make_model(s, m.dt);
  m.net = loop::make_network_model(s, m.link_begin, m.link_sender);
  m.messages_shared = !m.velocity_frame && !m.net.on;
  m.conditions = m.air.on || m.net.on || m.position_error.active;
  // One record row: the series every run records, and those of the features that are on
  // (wind and ground speed; message ages; the UAVs still in the formation).
  const auto n = static_cast<std::uint64_t>(m.n);
  m.record_row_bytes =
      bytes_per_record(m.n) + air::bytes_per_record(m) +
      sizeof(double) * ((m.net.on ? n : 0) + (m.net.events ? n : 0) + (m.leader ? 3 : 0));
  m.fleet_row_bytes = sizeof(double) * (kFleetEntries + (m.leader ? 3 : 0));
  m.output_bytes = record_bytes(m.records, m.record_row_bytes);
  return model;
}

namespace loop {

void check_output_budget(const SimulationModel& m, std::optional<std::uint64_t> limit,
                         Eigen::Index chunk) {
  const std::uint64_t cap = limit ? *limit : available_memory_bytes();
  if (chunk > 0) {  // streamed: the fleet's series whole, one chunk of the per-UAV ones
    constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
    const std::uint64_t fleet = record_bytes(m.records, m.fleet_row_bytes);
    const std::uint64_t row = m.record_row_bytes - m.fleet_row_bytes;
    const std::uint64_t per_uav = record_bytes(std::min(chunk, m.records), row);
    const std::uint64_t bytes = fleet > kMax - per_uav ? kMax : fleet + per_uav;
    if (bytes <= cap) return;
    std::ostringstream os;
    os << "the fleet's series and a chunk of " << std::min(chunk, m.records) << " records need "
       << bytes << " bytes, more than the limit of " << cap << " bytes; ";
    if (fleet < cap && (cap - fleet) / row >= 1) {
      os << "chunk_records = " << (cap - fleet) / row << " (or fewer) would fit";
    } else {
      os << "not even a chunk of one record fits beside the fleet's series (" << fleet
         << " bytes): record less often (record_every)";
    }
    throw SpecError("chunk_records", os.str());
  }
  if (m.output_bytes <= cap) return;
  const std::uint64_t fitting_records = cap / m.record_row_bytes;
  const std::int64_t fit =
      fitting_records == 0
          ? 0
          : static_cast<std::int64_t>(static_cast<std::uint64_t>(m.steps) / fitting_records + 1);
  throw OutputTooLarge(m.output_bytes, cap, fit);
}

void allocate(const SimulationModel& m, SimulationWorkspace& w) {
  const auto n = static_cast<std::size_t>(m.n);
  w.uav.resize(n);
  w.sent.resize(n);
  w.received.resize(m.link_sender.size());
  w.heard.resize(m.link_sender.size());
  for (std::size_t l = 0; l < w.heard.size(); ++l) {
    w.heard[l] = m.messages_shared ? &w.sent[static_cast<std::size_t>(m.link_sender[l])].ground
                                   : &w.received[l];
  }
  w.slot.resize(3, m.n);
  w.rel.resize(3, m.n);
  const std::size_t parts = w.pool ? static_cast<std::size_t>(w.pool->size()) : 1;
  w.part_fault.assign(parts, -1);
  w.part_why.resize(parts);
  w.prox.points.resize(3, m.n);
  w.prox.candidates.reserve(static_cast<std::size_t>(m.n));
  w.prox.grid.scratch.reserve(static_cast<std::size_t>(m.n));
  w.prox.grid.key.reserve(static_cast<std::size_t>(m.n));
  w.prox.grid.index.reserve(static_cast<std::size_t>(m.n));
  w.obs.n = -1;  // a guidance law's observation: sized and set up again for this model
  SimulationOutput& out = w.out;
  const Eigen::Index N = m.records;
  // The per-UAV series hold one chunk of records when the run streams, else every record.
  w.window = w.chunk > 0 ? std::min(w.chunk, N) : N;
  const Eigen::Index W = w.window;
  const auto n3 = 3 * static_cast<Eigen::Index>(m.n);
  // Every recorded entry is written, so the buffers are not zero-filled.
  out.time.resize(N);
  out.position.resize(W, n3);
  out.cross_coupled.resize(W, n3);
  for (auto* s : {&out.airspeed, &out.flight_path_angle, &out.course, &out.pitch, &out.heading,
                  &out.bank, &out.slot_error}) {
    s->resize(W, m.n);
  }
  out.formation_error.resize(N);
  out.min_separation.resize(N);
  out.closest_pair.resize(N, 2);
  out.leader_position.resize(m.leader ? N : 0, 3);
  air::allocate(m, w);
  allocate_network(m, w);
}

namespace {

void start_uav(const SimulationModel& m, const UavInit& in, UavWork& u) {
  const TrimPoint& trim = m.spec.servo.trim;
  u.pos = in.position;
  const double cg = std::cos(in.flight_path_angle), sg = std::sin(in.flight_path_angle);
  u.vel = in.airspeed * Eigen::Vector3d(cg * std::cos(in.course), cg * std::sin(in.course), sg);
  u.V_ref = in.airspeed;
  u.gamma_ref = in.flight_path_angle;
  u.chi_ref = in.course;
  u.v_desired = u.vel;
  if (m.linear) {
    // Trim angle of attack, zero rates, sideslip and bank; pitch = γ0 + α*.
    u.lon[0] = in.airspeed - trim.airspeed;
    u.lon[2] = in.flight_path_angle + trim.alpha - trim.theta;
    u.lat[2] = in.course;
    u.set_course(u.lat[2] + (trim.beta + u.lat[0]));
    u.vel = linear_velocity(u.lon, u.lat, trim);
  } else if (m.nonlinear) {
    TrimPoint t0 = trim;
    t0.airspeed = in.airspeed;
    t0.theta = in.flight_path_angle + trim.alpha;
    u.x6 = t0.state(in.course - trim.beta);
    u.x6[kPn] = in.position.x();
    u.x6[kPe] = in.position.y();
    u.x6[kPd] = -in.position.z();
    u.pos = {u.x6[kPn], u.x6[kPe], -u.x6[kPd]};
    u.vel = nonlinear_velocity(u.x6);
  }
}

}  // namespace

void start_run(const SimulationModel& m, std::uint64_t seed, std::uint64_t run,
               SimulationWorkspace& w) {
  for (int i = 0; i < m.n; ++i) {
    UavWork& u = w.uav[static_cast<std::size_t>(i)];
    u = UavWork{};
    u.rng = NormalStream(stream_key(seed, run, static_cast<std::uint64_t>(i)));
    start_uav(m, m.spec.uavs[static_cast<std::size_t>(i)], u);
  }
  start_common_error(m.position_error, seed, run, w.common_error);
  air::start(m, seed, run, w);
  SimulationOutput& out = w.out;
  out.n = m.n;
  out.records = 0;
  out.first = 0;
  out.diverged = false;
  out.diverged_at = 0.0;
  out.diverged_uav = -1;
  out.reason.clear();
  out.settling_time.reset();
  out.steady_state_error = 0.0;
  start_network(m, seed, run, w);
  w.k = 0;
  w.initial_max_slot = 0.0;
  w.finished = false;
}

}  // namespace loop
}  // namespace uavform
