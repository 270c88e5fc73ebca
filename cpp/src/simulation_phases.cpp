// One step of the formation simulator as named phases (docs/architecture.md).
// Observation at t_k: measure (Eqs. 27–28) → broadcast → network → sync (Eqs. 30–32) →
// record and the formation's divergence (docs/metrics.md). Move to t_k+1, per UAV:
// guidance (Eq. 2 with the leader and the acceleration-sync correction) → conversion
// (Eqs. 3–6 corrected, docs/errata.md) → servo (Eq. 19) → plant step → references (Eq. 14)
// → the vehicle's divergence. Neighbours are read only through what the network phase
// delivered, so the order of the UAVs does not matter.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "simulation_loop.hpp"
#include "simulation_references.hpp"

namespace uavform::loop {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Whether every entry is finite: x · 0 is ±0 for finite x and NaN for ±inf and NaN, so
// one vectorized sum decides (Eigen's allFinite tests entry by entry).
template <class V>
inline bool all_finite(const Eigen::MatrixBase<V>& v) {
  return (v.array() * 0.0).sum() == 0.0;
}

// ---- Observation -------------------------------------------------------------------------

// Truth plus noise (Eqs. 27–28). Per UAV the stream gives the position noise (x, y, z),
// then the velocity noise; the constant bias comes last. A Gauss–Markov or common-mode
// position error takes the same three normals as its innovation (docs/sensors.md).
template <bool C>
void measure(const SimulationModel& m, const SimulationWorkspace& w, int i, UavWork& u) {
  const NoiseSpec& noise = m.spec.noise;
  const double sigma_p = noise.position_std, sigma_v = noise.velocity_std;
  u.meas_p = u.pos;
  u.meas_v = u.vel;
  if ((C && m.position_error.active)) {
    u.meas_p += position_error(m.position_error, w.k, w.common_error, u.position_error, u.rng);
  } else if (sigma_p > 0.0) {
    for (int a = 0; a < 3; ++a) u.meas_p[a] += sigma_p * u.rng.normal();
  }
  if (sigma_v > 0.0) {
    for (int a = 0; a < 3; ++a) u.meas_v[a] += sigma_v * u.rng.normal();
  }
  if (m.has_bias) u.meas_p += noise.bias.col(i);
}

// What a UAV sends: the position its guidance uses (ρ̂, or ξ with the estimator, which
// starts from the first measurement, Eq. 29) and its measured velocity, with the formation
// coordinates every receiver in the ground frame forms from them.
template <bool C>
void broadcast(const SimulationModel& m, SimulationWorkspace& w, int i) {
  UavWork& u = w.uav[i];
  if (m.estimator && w.k == 0) u.xi = u.meas_p;
  Broadcast& b = w.sent[i];
  b.position = m.estimator ? u.xi : u.meas_p;
  const Eigen::Matrix3Xd& offsets = (C && m.net.events) ? w.net.offsets : m.spec.offsets;
  b.ground.p = b.position - offsets.col(i);
  b.ground.v = u.meas_v;
}

// The radio: fills, per link j → i, what UAV i received from j this step. The ideal network
// (every message arrives at once, unchanged) unless a radio or events are configured: then
// the links used are compacted per receiver (network.cpp, docs/network.md). On the ideal
// network in the ground frame the receivers read the senders' broadcasts in place (w.heard),
// so there is nothing to deliver.
template <bool C>
void network(const SimulationModel& m, SimulationWorkspace& w) {
  if ((C && m.net.on)) {
    radio(m, w);
    return;
  }
  if (m.messages_shared) return;
  const std::size_t links = m.link_sender.size();
  for (std::size_t l = 0; l < links; ++l) {
    const Broadcast& b = w.sent[m.link_sender[l]];
    w.received[l] = NeighbourState{b.position, b.ground.v};
  }
}

// UAV i's formation coordinates ρ_F = g − s (Eq. 1) of itself and, in place in what it
// received, of its neighbours, in its formation axes: G, or the direction of the mean horizontal
// velocity of itself and its neighbours (decentralized; all agree once the courses agree).
// With events, the slot velocities ṡ of the current transition (G, or turned by the axes
// (cf, sf)): UAV i's own kept for the guidance, the neighbours' taken from what it received.
void slot_rates(const SimulationModel& m, SimulationWorkspace& w, int i, int end, const int* from,
                double cf, double sf) {
  NetworkWork& net = w.net;
  const auto turn = [&](const Eigen::Vector3d& x) {
    return m.velocity_frame ? rotate_offset(x, cf, sf) : x;
  };
  net.sdot_g.col(i) = turn(net.sdot.col(i));
  net.sddot_g.col(i) = turn(net.sddot.col(i));
  for (int l = m.link_begin[i]; l < end; ++l) w.received[l].v -= turn(net.sdot.col(from[l]));
}

// Whether the radio left some of UAV i's links out this step: then the links it uses are
// compacted, with their weights and senders in w.net (network.cpp); else they are all of its
// in-links, in the topology's order.
template <bool C>
[[gnu::always_inline]] inline bool compacted(const SimulationModel& m, const SimulationWorkspace& w,
                                             int i) {
  return (C && m.net.on) && w.net.used[i] < m.link_begin[i + 1] - m.link_begin[i];
}

template <bool C>
void formation_view(const SimulationModel& m, SimulationWorkspace& w, int i) {
  UavWork& u = w.uav[i];
  const Eigen::Matrix3Xd& offsets = (C && m.net.events) ? w.net.offsets : m.spec.offsets;
  NeighbourState* heard = w.received.data();
  // The links used: all of them, or those the radio compacted.
  const int begin = m.link_begin[i];
  const int end = (C && m.net.on) ? begin + w.net.used[i] : m.link_begin[i + 1];
  const int* from = compacted<C>(m, w, i) ? w.net.sender.data() : m.link_sender.data();
  if (!m.velocity_frame) {
    u.p_f = w.sent[i].ground.p;
    if (m.messages_shared) return;  // the senders formed them
    // The radio formed them as it delivered them.
    if (!(C && m.net.on)) {
      for (int l = begin; l < end; ++l) heard[l].p -= offsets.col(from[l]);
    }
    if ((C && m.net.events)) slot_rates(m, w, i, end, from, 1.0, 0.0);
    return;
  }
  Eigen::Vector2d mv = u.meas_v.head<2>();
  for (int l = begin; l < end; ++l) mv += heard[l].v.head<2>();
  const double nm = mv.norm();
  const double cf = nm > 0 ? mv.x() / nm : 1.0, sf = nm > 0 ? mv.y() / nm : 0.0;
  u.axis_cos = cf;
  u.axis_sin = sf;
  u.p_f = w.sent[i].position - rotate_offset(offsets.col(i), cf, sf);
  for (int l = begin; l < end; ++l) heard[l].p -= rotate_offset(offsets.col(from[l]), cf, sf);
  if ((C && m.net.events)) slot_rates(m, w, i, end, from, cf, sf);
}

// The weights of the links UAV i uses this step (all of its in-links on the ideal network).
template <bool C>
[[gnu::always_inline]] inline std::span<const double> link_weights(const SimulationModel& m,
                                                                   const SimulationWorkspace& w,
                                                                   int i) {
  if (!compacted<C>(m, w, i)) return m.spec.topology.weights(i);
  return {w.net.weight.data() + m.link_begin[i], static_cast<std::size_t>(w.net.used[i])};
}

// UAV i's own velocity in the consensus terms: ρ̇_i, less the slot velocity ṡ_i with events.
template <bool C>
Eigen::Vector3d own_velocity(const SimulationModel& m, const SimulationWorkspace& w, int i) {
  if (!(C && m.net.events)) return w.uav[i].meas_v;
  return w.uav[i].meas_v - w.net.sdot_g.col(i);
}

// The consensus sums over the links of UAV i, in one pass: the consensus acceleration of
// Eq. (2) (gain γ) into u.consensus for the guidance phase and, when sync is on, the
// consensus error e of Eq. (31) (gain c), which is returned.
template <bool C>
[[gnu::always_inline]] inline Eigen::Vector3d consensus(const SimulationModel& m,
                                                        SimulationWorkspace& w, int i) {
  UavWork& u = w.uav[i];
  const auto wt = link_weights<C>(m, w, i);
  const NeighbourState* const* heard = w.heard.data() + m.link_begin[i];
  const auto nb = [heard](std::size_t q) -> const NeighbourState& { return *heard[q]; };
  const Eigen::Vector3d v_i = own_velocity<C>(m, w, i);
  const double gamma = (C && m.net.events) ? w.net.gamma : m.spec.gamma;
  if (!m.sync_on) {
    u.consensus = consensus_sums<1>(u.p_f, v_i, wt, nb, {gamma})[0];
    return Eigen::Vector3d::Zero();
  }
  const auto sums = consensus_sums<2>(u.p_f, v_i, wt, nb, {gamma, m.spec.sync.c});
  u.consensus = sums[0];
  return sums[1];
}

// The cross-coupled error e* of UAV i (Eqs. 30–32) from the consensus error e: plus the
// estimator's innovation or, with acceleration sync, the offset x̃ from the weighted mean of
// the neighbours.
template <bool C>
[[gnu::always_inline]] inline void synchronize(const SimulationModel& m, SimulationWorkspace& w,
                                               int i, const Eigen::Vector3d& e) {
  UavWork& u = w.uav[i];
  if (!m.sync_on) {
    u.estar.setZero();
    return;
  }
  Eigen::Vector3d xt;
  if (m.estimator) {
    xt = u.meas_p - u.xi;  // innovation
  } else {
    const auto wt = link_weights<C>(m, w, i);
    const NeighbourState* const* heard = w.heard.data() + m.link_begin[i];
    Eigen::Vector3d mean_nb = Eigen::Vector3d::Zero();
    for (std::size_t q = 0; q < wt.size(); ++q) mean_nb += wt[q] * heard[q]->p;
    double deg = m.spec.topology.in_degree(i);
    if ((C && m.net.on)) {  // the links used
      deg = 0.0;
      for (const double a : wt) deg += a;
    }
    xt = deg > 0.0 ? Eigen::Vector3d(u.p_f - mean_nb / deg) : Eigen::Vector3d::Zero();
  }
  u.estar = xt + m.spec.sync.d * e;
}

// Slot positions of the true states in the metrics' formation axes: those of the true mean
// horizontal velocity in the velocity frame.
template <bool C>
void slot_positions(const SimulationModel& m, SimulationWorkspace& w) {
  const Eigen::Matrix3Xd& offsets = (C && m.net.events) ? w.net.offsets : m.spec.offsets;
  if (!m.velocity_frame) {
    for (int i = 0; i < m.n; ++i) w.slot.col(i) = w.uav[i].pos - offsets.col(i);
    return;
  }
  // Over the UAVs still in the formation (docs/metrics.md): a lost one leaves its axes.
  const std::uint8_t* act = (C && m.net.events) ? w.net.active.data() : nullptr;
  Eigen::Vector2d mv = Eigen::Vector2d::Zero();
  for (int i = 0; i < m.n; ++i) {
    if (act == nullptr || act[i]) mv += w.uav[i].vel.head<2>();
  }
  const double nm = mv.norm();
  const double cf = nm > 0 ? mv.x() / nm : 1.0, sf = nm > 0 ? mv.y() / nm : 0.0;
  for (int i = 0; i < m.n; ++i) {
    w.slot.col(i) = w.uav[i].pos - rotate_offset(offsets.col(i), cf, sf);
  }
}

// Row r of a recorded series.
double* row(SimulationOutput::Series& s, Eigen::Index r) { return s.data() + r * s.cols(); }

// Positions, slot errors and the squared formation error (the largest squared distance
// between two slot positions) into record r (row q of the per-UAV series), over every UAV or, with
// events, over the UAVs still in the formation (docs/metrics.md; a lost UAV's slot error is NaN).
// Returns the largest slot error. Compiled apart for the two cases, so the paper's runs test
// nothing. Also the smallest distance between two UAVs of the formation and the pair (lowest i,
// then j, on a tie) into the row's min_separation and closest_pair (+inf and −1 below two UAVs).
// Both pairs without comparing every pair (proximity.hpp).
template <bool Events>
[[gnu::always_inline]] inline double slot_errors(const SimulationModel& m, SimulationWorkspace& w,
                                                 Eigen::Index r, Eigen::Index q, double& fe) {
  SimulationOutput& out = w.out;
  const std::uint8_t* act = Events ? w.net.active.data() : nullptr;
  const Eigen::Vector3d centre =
      Events ? active_centre(m, w) : Eigen::Vector3d(w.slot.rowwise().mean());
  w.rel = w.slot.colwise() - centre;
  double* pos_r = row(out.position, q);
  double* slot_r = row(out.slot_error, q);
  double worst_slot = 0.0;
  for (int i = 0; i < m.n; ++i) {
    const UavWork& u = w.uav[i];
    for (int a = 0; a < 3; ++a) pos_r[3 * i + a] = u.pos[a];
    w.prox.points.col(i) = u.pos;
    if (Events && !act[i]) {
      slot_r[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    slot_r[i] = w.rel.col(i).norm();
    worst_slot = std::max(worst_slot, slot_r[i]);
  }
  fe = proximity::farthest_squared(w.slot, slot_r, act, w.prox);
  int pair_i = -1, pair_j = -1;
  const double closest = proximity::closest_squared(w.prox.points, act, w.prox, pair_i, pair_j);
  out.min_separation[r] = std::sqrt(closest);
  out.closest_pair(r, 0) = pair_i;
  out.closest_pair(r, 1) = pair_j;
  return worst_slot;
}

// A streamed run's full chunk to its sink; the per-UAV series then start again at record r.
// A sink that throws ends the run (record r is not written and nothing can be recorded
// after it): the exception propagates out of step(), and the run is finished.
[[gnu::noinline]] void hand_over(SimulationWorkspace& w, Eigen::Index r) {
  try {
    w.sink(w.out);
  } catch (...) {
    w.finished = true;
    throw;
  }
  w.out.first = r;
}

// Positions, slot and formation errors (docs/metrics.md), flight variables and e* at t_k
// into record r = k / record_every (row r - out.first of the per-UAV series, which a
// streamed run first hands over when they are full); a slot error beyond the limit ends the
// run as diverged.
template <bool C>
[[gnu::always_inline]] inline void record(const SimulationModel& m, SimulationWorkspace& w) {
  SimulationOutput& out = w.out;
  const Eigen::Index r = w.k / m.spec.record_every;
  if (r - out.first >= w.window) hand_over(w, r);
  const Eigen::Index q = r - out.first;
  slot_positions<C>(m, w);
  out.time[r] = static_cast<double>(w.k) * m.dt;
  double fe = 0.0;
  const double worst_slot =
      (C && m.net.events) ? slot_errors<true>(m, w, r, q, fe) : slot_errors<false>(m, w, r, q, fe);
  const double* slot_r = row(out.slot_error, q);
  const std::uint8_t* act = (C && m.net.events) ? w.net.active.data() : nullptr;
  out.formation_error[r] = std::sqrt(fe);
  double* estar_r = row(out.cross_coupled, q);
  double* V_r = row(out.airspeed, q);
  double* gamma_r = row(out.flight_path_angle, q);
  double* chi_r = row(out.course, q);
  double* theta_r = row(out.pitch, q);
  double* psi_r = row(out.heading, q);
  double* phi_r = row(out.bank, q);
  for (int i = 0; i < m.n; ++i) {
    const FlightVariables f = flight_variables<C>(m, w.uav[i]);
    V_r[i] = f.airspeed;
    gamma_r[i] = f.flight_path_angle;
    chi_r[i] = f.course;
    theta_r[i] = f.pitch;
    psi_r[i] = f.heading;
    phi_r[i] = f.bank;
    // A lost UAV has no neighbours' data, hence no e*: NaN, as its slot error.
    const bool lost = act != nullptr && !act[i];
    for (int c = 0; c < 3; ++c) {
      estar_r[3 * i + c] = lost ? std::numeric_limits<double>::quiet_NaN() : w.uav[i].estar[c];
    }
  }
  if (m.leader) {
    for (int a = 0; a < 3; ++a) out.leader_position(r, a) = w.leader.position[a];
  }
  if ((C && m.air.on)) air::record(m, w, q);
  if ((C && m.net.on)) record_network(m, w, q);
  out.records = r + 1;
  if (w.k == 0) w.initial_max_slot = worst_slot;
  // Divergence of the formation (slot errors), reported with the UAV.
  const double limit = std::max(m.spec.max_slot_error, 100.0 * w.initial_max_slot);
  for (int i = 0; i < m.n && !out.diverged; ++i) {
    if (act && !act[i]) continue;
    if (!(slot_r[i] <= limit)) {
      out.diverged = true;
      out.diverged_uav = i;
      out.reason = "slot error of UAV " + std::to_string(i) + " exceeded " + num(limit) + " m";
    }
  }
}

// ---- Move to t_k+1 ------------------------------------------------------------------------

template <bool C>
Eigen::Vector3d avoidance(const SimulationModel& m, const SimulationWorkspace& w, int i);

// UAV i has been lost from the formation (events): it flies its last commands.
template <bool C>
[[gnu::always_inline]] inline bool lost(const SimulationModel& m, const SimulationWorkspace& w,
                                        int i) {
  return (C && m.net.events) && !w.net.active[i];
}

// The desired acceleration of UAV i (Eq. 2, +γ): the consensus sum formed at t_k, the
// virtual leader's term, and with acceleration sync −K3 e* − K4 ∫e*.
template <bool C>
Eigen::Vector3d guidance(const SimulationModel& m, const SimulationWorkspace& w, int i) {
  const ScenarioSpec& s = m.spec;
  const UavWork& u = w.uav[i];
  // A lost UAV flies its last commands (docs/network.md).
  if (lost<C>(m, w, i)) return Eigen::Vector3d::Zero();
  Eigen::Vector3d a = u.consensus;
  if (m.leader && s.leader.weights[i] > 0.0) {
    const Eigen::Vector3d v_i = own_velocity<C>(m, w, i);
    const double gamma = (C && m.net.events) ? w.net.gamma : s.gamma;
    a += leader_acceleration(s.leader.weights[i], u.p_f, v_i, w.leader.position, w.leader.velocity,
                             gamma);
  }
  if (m.acceleration_sync) a -= s.sync.K3 * u.estar + s.sync.K4 * u.e_int;
  if ((C && m.net.events)) a += w.net.sddot_g.col(i);    // the slot acceleration, fed forward
  if (m.leader_feedforward) a += w.leader.acceleration;  // the leader's, planned
  if (m.avoidance) a += avoidance<C>(m, w, i);
  return a;
}

// The avoidance of docs/missions.md from every UAV in the formation and in radio range closer
// than the radius R, by the measured positions of t_k: gain · Σ (R − d)/d · (u + r), u =
// (ρ_i − ρ_j)/d away from j and r = (u_y, −u_x, 0) to the right of the way to j. All pairs,
// in UAV order.
template <bool C>
Eigen::Vector3d avoidance(const SimulationModel& m, const SimulationWorkspace& w, int i) {
  const AvoidanceSpec& av = m.spec.avoidance;
  const double R = av.radius, range2 = m.net.range2;
  const std::uint8_t* act = (C && m.net.events) ? w.net.active.data() : nullptr;
  const Eigen::Vector3d& p = w.uav[i].meas_p;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (int j = 0; j < m.n; ++j) {
    if (j == i || (act && !act[j])) continue;
    const Eigen::Vector3d d = p - w.uav[j].meas_p;
    const double d2 = d.squaredNorm();
    if (!(d2 < R * R) || d2 > range2 || d2 == 0.0) continue;
    const double dist = std::sqrt(d2);
    // Away from j, and as much to the right of the way to j, so that two UAVs that meet
    // head on pass each other (each keeping right) instead of blocking each other.
    a += ((R - dist) / d2) * Eigen::Vector3d(d.x() + d.y(), d.y() - d.x(), d.z());
  }
  return av.gain * a;
}

// The guidance's acceleration across the velocity `v` (horizontal, to the right of it) held
// within g tan(bank_max), the lateral acceleration of a level coordinated turn at that bank
// (docs/guidance.md): the turn an autopilot allows.
Eigen::Vector3d bank_limited(const SimulationModel& m, const Eigen::Vector3d& a,
                             const Eigen::Vector3d& v) {
  const double h = std::hypot(v.x(), v.y());
  if (!(h > 0.0)) return a;
  const Eigen::Vector3d right{-v.y() / h, v.x() / h, 0.0};
  const double across = a.dot(right);
  const double held = std::clamp(across, -m.lateral_max, m.lateral_max);
  return held == across ? a : Eigen::Vector3d(a + (held - across) * right);
}

// The sync integrators over the step: ξ̇ = v̂ + K3 e* + K4 ∫e* (estimator), and ∫e*.
[[gnu::always_inline]] inline void advance_sync(const SimulationModel& m, UavWork& u) {
  if (!m.sync_on) return;
  if (m.estimator) u.xi += m.dt * (u.meas_v + m.spec.sync.K3 * u.estar + m.spec.sync.K4 * u.e_int);
  u.e_int += m.dt * u.estar;
}

// Rate commands from the desired acceleration at the measured (kinematic) or the desired
// (integrated) velocity.
template <bool C>
RateCommand conversion(const SimulationModel& m, const Eigen::Vector3d& a, const UavWork& u) {
  // In wind: the air-relative kinematics at the UAV's own air-relative velocity as it
  // measures it, with the velocity error of its measured ground velocity (docs/wind.md).
  if ((C && m.air.on) && m.kinematic) return acceleration_to_rates(a, u.meas_v - u.air.wind);
  return acceleration_to_rates(a, m.kinematic ? u.meas_v : u.v_desired);
}

// The servo command from the current references (Eq. 19).
template <bool C>
ServoCommand servo(const SimulationModel& m, UavWork& u) {
  const TrimPoint& trim = m.spec.servo.trim;
  LonVector x_lon;
  LatVector x_lat;
  if (m.linear) {
    x_lon = u.lon.head<6>();
    x_lat = u.lat.head<7>();
  } else if ((C && m.air.on)) {  // the controller reads air data
    channel_deviations(air_relative_state(u.x6, air::to_ned(u.air.wind)), trim, x_lon, x_lat);
  } else {
    channel_deviations(u.x6, trim, x_lon, x_lat);
  }
  const ServoReference ref{u.V_ref, u.gamma_ref + trim.alpha, u.chi_ref};
  return servo_update(m.spec.servo, x_lon, x_lat, ref, u.z, m.dt);
}

// The airframe over [t, t + dt) with the command held, in the wind `air` held over the step
// (docs/wind.md): the linear plant integrates its air-relative velocity plus the wind, the
// 6-DOF plant's ground-relative body velocities see the air-relative one in the aerodynamics.
template <bool C>
void plant_step(const SimulationModel& m, const ServoCommand& cmd, const AirMotion& air,
                UavWork& u) {
  const TrimPoint& trim = m.spec.servo.trim;
  if (m.linear) {
    u.lon[6] = cmd.command[kCmdThrottle] - trim.throttle;
    u.lon[7] = cmd.command[kCmdElevator] - trim.elevator;
    u.lat[7] = cmd.command[kCmdAileron] - trim.aileron;
    u.lat[8] = cmd.command[kCmdRudder] - trim.rudder;
    if (!(C && m.air.on)) {
      advance_linear(m.zoh, trim, m.h, m.substeps, u);
      return;
    }
    u.vel -= air.wind;
    advance_linear(m.zoh, trim, m.h, m.substeps, u);
    u.vel += air.wind;
    u.pos += m.dt * air.wind;
    return;
  }
  if ((C && m.air.on)) {
    const Eigen::Vector3d wind_ned = air::to_ned(air.wind);
    for (int q = 0; q < m.substeps; ++q) {
      rk4_step(m.spec.servo.params, u.x6, cmd.command, m.h, wind_ned, m.plant_options);
    }
  } else {
    for (int q = 0; q < m.substeps; ++q) {
      rk4_step(m.spec.servo.params, u.x6, cmd.command, m.h, m.plant_options);
    }
  }
  u.pos = {u.x6[kPn], u.x6[kPe], -u.x6[kPd]};
  u.vel = nonlinear_velocity(u.x6);
}

// The point-mass plant: an ideal inner loop, ρ̈ = a on the ground velocity (so the wind
// changes only its airspeed and heading), exact under the zero-order hold.
void point_mass_step(const SimulationModel& m, const Eigen::Vector3d& a,
                     [[maybe_unused]] const AirMotion& air, UavWork& u) {
  u.pos += m.dt * u.vel + 0.5 * m.dt * m.dt * a;
  u.vel += m.dt * a;
}

// Whether the vehicle's state is no longer trustworthy, and why (written only then).
[[gnu::always_inline]] inline bool vehicle_fault(const SimulationModel& m, const UavWork& u,
                                                 std::string& why) {
  constexpr double kHalfPi = std::numbers::pi / 2;
  if (m.nonlinear) {
    why = divergence_reason(u.x6, 10.0 * m.spec.servo.trim.airspeed);
    return !why.empty();
  }
  const char* fault = nullptr;
  // A position beyond kMaxFlightPosition has flown off: its distances would soon overflow
  // (docs/metrics.md), while every coordinate a scenario may give is within 1e9 m.
  constexpr double kMaxFlightPosition = 1e12;
  if (m.point_mass) {
    if (!u.pos.allFinite() || !u.vel.allFinite()) {
      fault = "non-finite state";
    } else if (u.pos.cwiseAbs().maxCoeff() > kMaxFlightPosition) {
      fault = "position beyond +/-1e12 m";
    }
  } else if (!all_finite(u.lon.head<6>()) || !all_finite(u.lat.head<7>()) || !all_finite(u.pos)) {
    fault = "non-finite state";
  } else if (std::abs(u.lon[0]) > m.max_airspeed_dev) {
    fault = "airspeed out of range";
  } else if (std::max(std::abs(u.lon[1]), std::abs(u.lon[2])) > kHalfPi ||
             std::abs(u.lat[1]) > kHalfPi) {
    fault = "attitude beyond +/-90 deg: the linear model is invalid";
  }
  if (fault) why = fault;
  return fault != nullptr;
}

// UAV i's slot offset `x` (or its rate) as its formation axes turn it into G.
Eigen::Vector3d turned(const SimulationModel& m, const UavWork& u, const Eigen::Vector3d& x) {
  return m.velocity_frame ? rotate_offset(x, u.axis_cos, u.axis_sin) : x;
}

}  // namespace

void observation(const SimulationModel& m, SimulationWorkspace& w, GuidanceObservation& o) {
  const int n = m.n;
  const auto links = static_cast<Eigen::Index>(m.link_sender.size());
  if (o.n != n || o.received_position.cols() != links) {  // once per model (allocate)
    o.n = n;
    for (auto* x : {&o.position, &o.velocity, &o.offsets, &o.offset_velocity,
                    &o.offset_acceleration, &o.sync_acceleration, &o.avoidance}) {
      x->setZero(3, n);
    }
    for (auto* x : {&o.received_position, &o.received_velocity, &o.received_offsets,
                    &o.received_offset_velocity}) {
      x->setZero(3, links);
    }
    o.indptr.assign(m.link_begin.begin(), m.link_begin.end());
    o.indices.assign(m.link_sender.begin(), m.link_sender.end());
    o.weights.resize(links);
    for (int i = 0; i < n; ++i) {
      const auto wt = m.spec.topology.weights(i);
      for (std::size_t q = 0; q < wt.size(); ++q) o.weights[m.link_begin[i] + q] = wt[q];
    }
    o.age.resize(links);
    o.active.assign(static_cast<std::size_t>(links), 0);
    o.alive.assign(static_cast<std::size_t>(n), 1);
    o.leader_weights = Eigen::VectorXd::Zero(n);
    for (int i = 0; m.leader && i < n; ++i) o.leader_weights[i] = m.spec.leader.weights[i];
  }
  const ScenarioSpec& s = m.spec;
  o.time = static_cast<double>(w.k) * m.dt;
  o.step = w.k;
  const bool events = m.net.events;
  o.gamma = events ? w.net.gamma : s.gamma;
  const Eigen::Matrix3Xd& offsets = events ? w.net.offsets : s.offsets;
  for (int i = 0; i < n; ++i) {
    const UavWork& u = w.uav[i];
    o.position.col(i) = w.sent[i].position;
    o.velocity.col(i) = u.meas_v;
    o.offsets.col(i) = turned(m, u, offsets.col(i));
    if (events) {
      o.offset_velocity.col(i) = w.net.sdot_g.col(i);
      o.offset_acceleration.col(i) = w.net.sddot_g.col(i);
      o.alive[static_cast<std::size_t>(i)] = w.net.active[i];
    }
    if (m.acceleration_sync)
      o.sync_acceleration.col(i) = -(s.sync.K3 * u.estar + s.sync.K4 * u.e_int);
    if (m.avoidance) o.avoidance.col(i) = avoidance<true>(m, w, i);
    // The links used now, in the topology's order (the radio compacts them in that order).
    const int begin = m.link_begin[i], end = m.link_begin[i + 1];
    const int used = m.net.on ? w.net.used[i] : end - begin;
    const int* from = compacted<true>(m, w, i) ? w.net.sender.data() : m.link_sender.data();
    int c = begin;
    for (int l = begin; l < end; ++l) {
      const int j = m.link_sender[l];
      const bool on = c < begin + used && from[c] == j;
      o.active[static_cast<std::size_t>(l)] = on;
      if (!on) {
        o.received_position.col(l).setZero();
        o.received_velocity.col(l).setZero();
        o.received_offsets.col(l).setZero();
        o.received_offset_velocity.col(l).setZero();
        o.age[l] = std::numeric_limits<double>::infinity();
        continue;
      }
      const NeighbourState& h = *w.heard[c++];
      const Eigen::Vector3d off = turned(m, u, offsets.col(j));
      const Eigen::Vector3d off_v =
          events ? turned(m, u, w.net.sdot.col(j)) : Eigen::Vector3d::Zero();
      o.received_offsets.col(l) = off;
      o.received_offset_velocity.col(l) = off_v;
      o.received_position.col(l) = h.p + off;
      o.received_velocity.col(l) = h.v + off_v;
      o.age[l] = m.net.on ? static_cast<double>(w.k - w.net.held[l].stamp) * m.dt : 0.0;
    }
  }
  o.leader = m.leader;
  o.leader_feedforward = m.leader_feedforward;
  if (m.leader) {
    o.leader_position = w.leader.position;
    o.leader_velocity = w.leader.velocity;
    o.leader_acceleration = w.leader.acceleration;
  }
}

// body(part, begin, end) over the UAVs, on the run's threads when it has them: each UAV's
// work in a phase reads only what the phases before left (docs/architecture.md, "Threads").
template <class Body>
void for_uavs(const SimulationModel& m, SimulationWorkspace& w, const Body& body) {
  if (w.pool) {
    w.pool->run(m.n, body);
  } else {
    body(0, 0, m.n);
  }
}

template <bool C>
void observe_steps(const SimulationModel& m, SimulationWorkspace& w) {
  if (m.leader) w.leader = m.leader_path.at(static_cast<double>(w.k) * m.dt);
  if ((C && m.net.events)) apply_events(m, w);
  if ((C && m.position_error.active)) advance_common_error(m.position_error, w.k, w.common_error);
  for_uavs(m, w, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      measure<C>(m, w, i, w.uav[i]);
      broadcast<C>(m, w, i);
    }
  });
  network<C>(m, w);
  for_uavs(m, w, [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      formation_view<C>(m, w, i);
      synchronize<C>(m, w, i, consensus<C>(m, w, i));
    }
  });
  if (w.k % m.spec.record_every == 0) record<C>(m, w);
  if (w.out.diverged) {
    w.out.diverged_at = static_cast<double>(w.k) * m.dt;
    w.finished = true;
  } else if (w.k == m.steps) {
    w.finished = true;
    metrics(m.spec, w.out);
  }
}

// The acceleration a law from outside commanded for UAV i; a lost UAV flies its last
// commands, as with the built-in law.
template <bool C>
Eigen::Vector3d law_acceleration(const SimulationModel& m, const SimulationWorkspace& w, int i) {
  if (lost<C>(m, w, i)) return Eigen::Vector3d::Zero();
  return w.law_acceleration.col(i);
}

template <bool C>
void advance_steps(const SimulationModel& m, SimulationWorkspace& w) {
  const double t = static_cast<double>(w.k) * m.dt;
  // A law from outside, asked once for every UAV on this thread (docs/own_law.md); if it
  // throws, the run stays at t_k.
  if (w.law) {
    observation(m, w, w.obs);
    w.law_acceleration.setZero(3, m.n);
    w.law->command(w.obs, w.law_acceleration);
  }
  // Per part the first faulty UAV; the lowest part's is reported (the first UAV found).
  for (int& f : w.part_fault) f = -1;
  for_uavs(m, w, [&](int part, int begin, int end) {
    AirMotion air;  // the wind at the UAV, held over the step (still air when off)
    int& faulty = w.part_fault[static_cast<std::size_t>(part)];
    for (int i = begin; i < end; ++i) {
      UavWork& u = w.uav[i];
      Eigen::Vector3d a = w.law ? law_acceleration<C>(m, w, i) : guidance<C>(m, w, i);
      advance_sync(m, u);
      if ((C && m.air.on)) {
        air.wind = u.air.wind;
        if (!m.kinematic) air::estimate_wind(m, u);
      }
      if (m.point_mass) {
        point_mass_step(m, a, air, u);
      } else {
        if (m.bank_limited) a = bank_limited(m, a, m.kinematic ? u.meas_v : u.v_desired);
        const RateCommand rc = conversion<C>(m, a, u);
        const ServoCommand cmd = servo<C>(m, u);
        plant_step<C>(m, cmd, air, u);
        references<C>(m, rc, a, cmd, u);
      }
      if (faulty < 0 && vehicle_fault(m, u, w.part_why[static_cast<std::size_t>(part)])) {
        faulty = i;
      }
    }
  });
  int faulty = -1;
  std::string why;
  for (std::size_t p = 0; p < w.part_fault.size() && faulty < 0; ++p) {
    if (w.part_fault[p] >= 0) {
      faulty = w.part_fault[p];
      why = w.part_why[p];
    }
  }
  if ((C && m.air.on)) air::update(m, w, t + m.dt);  // the wind at t_k+1 (docs/wind.md)
  ++w.k;
  if (faulty >= 0) {
    w.out.diverged = true;
    w.out.diverged_uav = faulty;
    w.out.reason = "UAV " + std::to_string(faulty) + ": " + why;
    w.out.diverged_at = static_cast<double>(w.k) * m.dt;
    w.finished = true;
  }
}

// The paper's loop and the loop with real-world conditions are one code, compiled twice:
// with C = false every test of the air, the radio, the events and the shaped position
// error folds away (docs/architecture.md).
void observe(const SimulationModel& m, SimulationWorkspace& w) {
  if (m.conditions) {
    observe_steps<true>(m, w);
  } else {
    observe_steps<false>(m, w);
  }
}

void advance(const SimulationModel& m, SimulationWorkspace& w) {
  if (m.conditions) {
    advance_steps<true>(m, w);
  } else {
    advance_steps<false>(m, w);
  }
}

}  // namespace uavform::loop
