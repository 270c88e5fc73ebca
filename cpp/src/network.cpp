// The radio and the event schedule (docs/network.md). Per link j → i, at each broadcast
// step: the link's random stream decides the loss (Bernoulli or a Gilbert–Elliott chain) and
// the jitter; a message that got through waits in the link's ring until its arrival step;
// the receiver keeps the newest stamp and uses it (held, dropped when not fresh, forgotten
// beyond max_age), extrapolated to its own time, or, for placement "all", with its own
// state of the same instant.
#include "network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "simulation_loop.hpp"

namespace uavform::loop {
namespace {

// Steps from a duration: the first step at or after it (a duration that is a multiple of dt
// up to rounding counts as that multiple).
std::int64_t steps_at_or_after(double seconds, double dt) {
  const double steps = std::ceil(seconds / dt - 1e-9);
  // Beyond any countable run (2^62 steps): never reached. (The cast of a larger double is
  // undefined; x86 made it INT64_MIN, an event at 1e18 s applied at the start.)
  if (!(steps < 0x1p62)) return std::int64_t{1} << 62;
  return std::max<std::int64_t>(0, static_cast<std::int64_t>(steps));
}

int link_of(const SimulationModel& m, int sender, int receiver) {
  for (int l = m.link_begin[receiver]; l < m.link_begin[receiver + 1]; ++l) {
    if (m.link_sender[l] == sender) return l;
  }
  return -1;  // validation guarantees the edge exists
}

// The quintic blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ.
struct Blend {
  double s, ds, dds;
};
Blend quintic(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * tau + t2),
          60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2)};
}

// A link that goes down at step k: the messages it carries that have not arrived (arrival
// at k or later) are lost, and its ring is emptied. Without jitter those are the ones sent at
// the broadcast steps of [k − delay_steps, k − 1], each in its own slot.
void lose_in_flight(const SimulationModel& m, SimulationWorkspace& w, int l) {
  NetworkWork& net = w.net;
  const NetworkModel& nm = m.net;
  const std::size_t links = m.link_sender.size();
  const auto lu = static_cast<std::size_t>(l);
  if (nm.jitter) {
    for (int q = 0; q < nm.capacity; ++q) {
      Message& msg = net.ring[static_cast<std::size_t>(q) * links + lu];
      if (msg.stamp >= 0 && msg.arrival >= w.k) ++net.tally[lu].lost;
      msg.stamp = -1;
    }
    return;
  }
  const std::int64_t p = nm.period_steps;
  const std::int64_t from = std::max<std::int64_t>(0, w.k - nm.link[lu].delay_steps);
  for (std::int64_t ks = (from + p - 1) / p * p; ks < w.k; ks += p) {
    const auto q = static_cast<std::size_t>((ks / p) % nm.capacity);
    net.tally[lu].lost += net.passed[q * links + lu];
  }
  for (int q = 0; q < nm.capacity; ++q) net.passed[static_cast<std::size_t>(q) * links + lu] = 0;
}

}  // namespace

NetworkModel make_network_model(const ScenarioSpec& s, const std::vector<int>& link_begin,
                                const std::vector<int>& link_sender) {
  const CommSpec& c = s.comm;
  NetworkModel net;
  const double dt = s.dt;
  // A period beyond any countable run broadcasts at t = 0 only (llround would overflow).
  const double period = c.period / dt;
  net.period_steps = !(c.period > 0.0)    ? 1
                     : !(period < 0x1p62) ? std::int64_t{1} << 62
                                          : std::max<std::int64_t>(1, std::llround(period));
  net.gilbert_elliott = c.loss_model == LossModel::kGilbertElliott;
  net.radio = non_ideal_radio(c, dt).has_value();
  net.events = !s.events.empty() || s.frame == FormationFrame::kLeader;
  net.on = net.radio || net.events;
  net.jitter = c.jitter > 0.0;
  net.jitter_s = c.jitter;
  net.range2 = std::isfinite(c.range) ? c.range * c.range : std::numeric_limits<double>::infinity();
  // Ages are counted in steps: an age above max_age by rounding only is not above it. An age
  // beyond any countable run (2^62 steps) is never reached.
  const double max_age = std::floor(effective_max_age(c, dt) / dt + 1e-9);
  net.max_age_steps = max_age < 0x1p62 ? static_cast<std::int64_t>(max_age)
                                       : std::numeric_limits<std::int64_t>::max();
  net.p_gb = c.p_good_to_bad;
  net.p_bg = c.p_bad_to_good;
  net.loss_bad = c.loss_bad;
  net.drop = c.on_loss == OnLoss::kDrop;
  net.extrapolate = c.extrapolate;
  net.placement_all = c.placement == Placement::kAll;
  const std::size_t links = link_sender.size();
  net.link.assign(links, NetworkModel::Link{});
  std::vector<double> loss(links, c.loss);
  for (NetworkModel::Link& k : net.link) k.delay = c.delay;
  for (const LinkOverride& o : c.links) {
    for (int l = link_begin[o.receiver]; l < link_begin[o.receiver + 1]; ++l) {
      if (link_sender[l] != o.sender) continue;
      if (o.delay) net.link[l].delay = *o.delay;
      if (o.loss) loss[l] = *o.loss;
    }
  }
  double max_delay = links ? 0.0 : c.delay;
  for (const NetworkModel::Link& k : net.link) max_delay = std::max(max_delay, k.delay);
  const std::int64_t span = steps_at_or_after(max_delay + c.jitter, dt);
  net.capacity = static_cast<int>(span / net.period_steps + 2);
  for (std::size_t l = 0; l < links; ++l) {
    NetworkModel::Link& k = net.link[l];
    k.delay_steps = steps_at_or_after(k.delay, dt);
    k.delay_phase = static_cast<int>(k.delay_steps % net.period_steps);
    k.delay_slots = static_cast<int>(k.delay_steps / net.period_steps);
    k.loss_below = static_cast<std::uint64_t>(std::ceil(loss[l] * 0x1.0p53));
  }
  net.uniform_links = c.links.empty();
  net.range_on = std::isfinite(c.range);
  for (const EventSpec& e : s.events) net.event_step.push_back(steps_at_or_after(e.time, dt));
  return net;
}

double metrics_start(const ScenarioSpec& s) {
  // The end of the transition in force at the run's end: that of the last set_offsets the
  // run reaches (the events are in time order, and a later one restarts the blend from where
  // it is, so an earlier one's end no longer counts; one after the run's end never applies).
  const std::int64_t last = std::llround(s.duration / s.dt);
  double t0 = 0.0;
  for (const EventSpec& e : s.events) {
    if (e.kind != EventKind::kSetOffsets) continue;
    const std::int64_t k = steps_at_or_after(e.time, s.dt);
    if (k > last) break;
    t0 = static_cast<double>(k) * s.dt + e.transition;
  }
  return t0;
}

void allocate_network(const SimulationModel& m, SimulationWorkspace& w) {
  const NetworkModel& nm = m.net;
  NetworkWork& net = w.net;
  SimulationOutput& out = w.out;
  if (!nm.events && out.active.size() != 0) out.active.resize(0, 0);
  if (!nm.on) {
    if (out.message_age.size() != 0) out.message_age.resize(0, 0);
    out.links = SimulationOutput::LinkStats{};
    return;
  }
  const std::size_t links = m.link_sender.size(), n = static_cast<std::size_t>(m.n);
  const std::size_t slots = links * static_cast<std::size_t>(nm.capacity);
  net.ring.resize(nm.jitter ? slots : 0);
  net.passed.resize(nm.jitter ? 0 : slots);
  net.history.resize(n * static_cast<std::size_t>(nm.capacity));
  if (nm.placement_all) net.own_held.resize(links);
  net.held.resize(links);
  net.rng.resize(links);
  net.bad.resize(links);
  net.up.resize(links);
  net.weight.resize(links);
  net.sender.resize(links);
  net.used.resize(n);
  net.age_now.resize(n);
  net.active.resize(n);
  for (auto* x : {&net.offsets, &net.from, &net.to}) x->resize(3, m.n);  // no allocation later
  for (auto* x : {&net.sdot, &net.sddot, &net.sdot_g, &net.sddot_g}) x->setZero(3, m.n);
  for (auto* x : {&net.shape, &net.shape_rate, &net.shape_accel}) {
    x->setZero(3, m.leader_frame ? m.n : 0);
  }
  net.tally.resize(links);
  // The links' identities once per run; link_stats fills in their counts.
  SimulationOutput::LinkStats& st = out.links;
  st.sender.assign(m.link_sender.begin(), m.link_sender.end());
  st.receiver.resize(links);
  for (int i = 0; i < m.n; ++i) {
    for (int l = m.link_begin[i]; l < m.link_begin[i + 1]; ++l) st.receiver[l] = i;
  }
  for (auto* v : {&st.sent, &st.delivered, &st.lost}) v->resize(links);
  for (auto* v : {&st.mean_age, &st.max_age}) v->resize(links);
  out.message_age.resize(w.window, m.n);  // per-UAV series: one chunk when streamed
  if (nm.events) out.active.resize(w.window, m.n);
}

void start_network(const SimulationModel& m, std::uint64_t seed, std::uint64_t run,
                   SimulationWorkspace& w) {
  const NetworkModel& nm = m.net;
  NetworkWork& net = w.net;
  if (!nm.on) return;
  const std::size_t links = m.link_sender.size();
  const double pi_bad = nm.p_gb + nm.p_bg > 0.0 ? nm.p_gb / (nm.p_gb + nm.p_bg) : 0.0;
  for (std::size_t l = 0; l < links; ++l) {
    net.rng[l] = UniformStream(domain_stream_key(StreamDomain::kNetwork, seed, run, l));
    // The chain starts in its stationary distribution: the stream's first draw.
    net.bad[l] = nm.gilbert_elliott && net.rng[l].uniform() < pi_bad;
    net.held[l].stamp = -1;
    net.held[l].fresh = -1;
    net.up[l] = 1;
    net.tally[l] = LinkTally{};
  }
  for (Message& msg : net.ring) msg.stamp = -1;
  std::fill(net.passed.begin(), net.passed.end(), std::uint8_t{0});
  std::fill(net.active.begin(), net.active.end(), std::uint8_t{1});
  net.sends = 0;
  net.offsets = m.spec.offsets;
  net.sdot.setZero();
  net.sddot.setZero();
  if (m.leader_frame) {
    net.shape = m.spec.offsets;
    net.shape_rate.setZero();
    net.shape_accel.setZero();
  }
  net.sdot_g.setZero();
  net.sddot_g.setZero();
  net.moving = false;
  net.gamma = m.spec.gamma;
  net.next_event = 0;
  finish_link_stats(m, w);
}

namespace {

// The slots in G at t_k in the leader's axes (docs/missions.md): s_G = R_L s, and the rates
// of R_L(t) s(t) with the leader's course rate ω (R_L turns about z; J s = (s_y, −s_x, 0) is
// R_L's derivative in its axes, J² s = (−s_x, −s_y, 0)): ṡ_G = R_L (ṡ + ω J s) and, fed
// forward, s̈_G = R_L s̈ (feedforward "none": the shape's own acceleration) or R_L (s̈ + 2ω J ṡ
// + ω² J² s) ("full").
void turn_with_leader(const SimulationModel& m, SimulationWorkspace& w) {
  NetworkWork& net = w.net;
  const double c = std::cos(w.leader.course), s = std::sin(w.leader.course);
  const double om = w.leader.course_rate;
  const auto R = [c, s](const Eigen::Vector3d& x) { return rotate_offset(x, c, s); };
  const auto J = [](const Eigen::Vector3d& x) -> Eigen::Vector3d { return {x.y(), -x.x(), 0.0}; };
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Vector3d sh = net.shape.col(i), sr = net.shape_rate.col(i);
    const Eigen::Vector3d sa = net.shape_accel.col(i);
    net.offsets.col(i) = R(sh);
    net.sdot.col(i) = R(sr + om * J(sh));
    net.sddot.col(i) = m.leader_feedforward ? R(sa + 2.0 * om * J(sr) + om * om * J(J(sh))) : R(sa);
  }
}

// The events due at this step, and the set_offsets blend at it.
void apply_scheduled(const SimulationModel& m, SimulationWorkspace& w) {
  NetworkWork& net = w.net;
  // The blend of set_offsets: of the phases' offsets, or of the leader frame's shape.
  Eigen::Matrix3Xd& offsets = m.leader_frame ? net.shape : net.offsets;
  Eigen::Matrix3Xd& sdot = m.leader_frame ? net.shape_rate : net.sdot;
  Eigen::Matrix3Xd& sddot = m.leader_frame ? net.shape_accel : net.sddot;
  const std::vector<EventSpec>& events = m.spec.events;
  const double t = static_cast<double>(w.k) * m.dt;
  while (net.next_event < events.size() && m.net.event_step[net.next_event] <= w.k) {
    const EventSpec& e = events[net.next_event++];
    switch (e.kind) {
      case EventKind::kLinkDown:
      case EventKind::kLinkUp:
        for (auto [j, i] : e.edges) {
          const int l = link_of(m, j, i);
          if (l < 0) continue;
          net.up[l] = e.kind == EventKind::kLinkUp;
          // A link that goes down loses what it carried and what its receiver held.
          if (e.kind == EventKind::kLinkDown) {
            lose_in_flight(m, w, l);
            net.held[l].stamp = -1;
          }
        }
        break;
      case EventKind::kUavLost:
        net.active[e.uav] = 0;
        break;
      case EventKind::kSetOffsets:
        // From where a transition under way is now, not at the step before (offsets is
        // that step's until the blend below).
        if (net.moving) {
          const double tau = std::min((t - net.t_from) / net.t_len, 1.0);
          offsets = net.from + quintic(tau).s * (net.to - net.from);
        }
        net.from = offsets;
        net.to = e.offsets;
        net.t_from = t;
        net.t_len = e.transition;
        net.moving = e.transition > 0.0;
        if (!net.moving) {
          offsets = e.offsets;
          sdot.setZero();
          sddot.setZero();
        }
        break;
      case EventKind::kSetGamma:
        net.gamma = e.gamma;
        break;
    }
  }
  if (!net.moving) return;
  const double tau = (t - net.t_from) / net.t_len;
  if (tau >= 1.0) {
    offsets = net.to;
    sdot.setZero();
    sddot.setZero();
    net.moving = false;
    return;
  }
  const Blend b = quintic(tau);
  offsets = net.from + b.s * (net.to - net.from);
  sdot = (b.ds / net.t_len) * (net.to - net.from);
  sddot = (b.dds / (net.t_len * net.t_len)) * (net.to - net.from);
}

}  // namespace

void apply_events(const SimulationModel& m, SimulationWorkspace& w) {
  apply_scheduled(m, w);
  if (m.leader_frame) turn_with_leader(m, w);
}

namespace {

// The radio for one choice of the per-model switches that change the work per link: jitter
// (every ring slot can hold an arrival) and placement "all" (the receiver's own states ride
// along). At a broadcast step every UAV's broadcast goes into the history; then per link
// j → i, in link order:
// * at a broadcast step, puts j's message in the link's ring unless the channel loses it,
//   drawing in this order from the link's stream: the chain's transition (Gilbert–Elliott
//   only), the loss, the jitter (jitter > 0 only); all are drawn even when the range loses
//   the message, and the ring entry is written lost or not (stamp −1: lost);
// * delivers what arrives at this step (each message arrives once, at its arrival step)
//   and keeps the newest stamp: without jitter the only candidate is the message sent
//   delay_steps ago, in slot `slot_now` − delay / period; with jitter every slot is looked at;
// * compacts the held message, if used, into the receiver's part of `received`.
// `Plain` is the common radio (the same Bernoulli loss and delay on every link, no events, no
// range, hold, ground frame, no jitter, placement "transmitted"), compiled apart so that the tests
// of the other switches fold away.
template <bool Jitter, bool All, bool Plain>
void radio_links(const SimulationModel& m, SimulationWorkspace& w) {
  static_assert(!Plain || (!Jitter && !All));
  const NetworkModel& nm = m.net;
  NetworkWork& net = w.net;
  // Locals, so that the stores below do not make the compiler reload them.
  const std::int64_t k = w.k;
  const double dt = m.dt;
  const bool drop = !Plain && nm.drop, extrapolate = nm.extrapolate;
  const bool ge = !Plain && nm.gilbert_elliott;
  const bool events = !Plain && nm.events;
  const bool range_on = !Plain && nm.range_on;
  const double range2 = nm.range2, jitter_s = nm.jitter_s;
  const double p_gb = nm.p_gb, p_bg = nm.p_bg, loss_bad = nm.loss_bad;
  const std::int64_t max_age = nm.max_age_steps;
  const int capacity = nm.capacity;
  // The ring's slot of this step's messages, and the step's phase in the period.
  const std::int64_t phase = k % nm.period_steps;
  const bool sending = phase == 0;
  const int slot_now = static_cast<int>((k / nm.period_steps) % capacity);
  const std::size_t links = m.link_sender.size();
  Message* const ring = net.ring.data();
  Message* const ring_now = ring + (Jitter ? static_cast<std::size_t>(slot_now) * links : 0);
  std::uint8_t* const passed = net.passed.data();
  std::uint8_t* const passed_now =
      passed + (Jitter ? 0 : static_cast<std::size_t>(slot_now) * links);
  const std::size_t n = static_cast<std::size_t>(m.n);
  OwnState* const history = net.history.data();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int* sender_of = m.link_sender.data();
  const NetworkModel::Link* par = nm.link.data();
  // The plain radio's links all have the same parameters (no per-link overrides): one copy,
  // which no store in the loop can alias, and the one ring slot due for delivery.
  const NetworkModel::Link pl0 = Plain && !nm.link.empty() ? nm.link[0] : NetworkModel::Link{};
  const bool due0 = Plain && phase == pl0.delay_phase && k >= pl0.delay_steps;
  int slot_due0 = slot_now - pl0.delay_slots;
  if (slot_due0 < 0) slot_due0 += capacity;
  const std::uint8_t* const passed_due0 = passed + static_cast<std::size_t>(slot_due0) * links;
  const std::uint8_t* up = net.up.data();
  const std::uint8_t* active = net.active.data();
  std::uint8_t* bad = net.bad.data();
  UniformStream* rng = net.rng.data();
  Held* held = net.held.data();
  const Broadcast* sent = w.sent.data();
  NeighbourState* received = w.received.data();
  double* weight = net.weight.data();
  int* sender = net.sender.data();
  LinkTally* tally = net.tally.data();
  // In the ground frame the receiver's formation view of a neighbour is its position less
  // its slot (Eq. 1), formed here in the one pass; in the velocity frame the formation
  // phase turns the slots first.
  const bool ground_frame = Plain || !m.velocity_frame;
  const Eigen::Matrix3Xd& offsets = events ? net.offsets : m.spec.offsets;
  if (sending) {
    ++net.sends;
    OwnState* now = history + static_cast<std::size_t>(slot_now) * n;
    for (std::size_t j = 0; j < n; ++j) now[j] = OwnState{sent[j].position, sent[j].ground.v};
  }
  for (int i = 0; i < m.n; ++i) {
    const int begin = m.link_begin[i], end = m.link_begin[i + 1];
    const double* wt = m.spec.topology.weights(i).data();
    const Broadcast& own = sent[i];
    int used = 0;
    double age_total = 0.0;
    // While every link is used, the weights and senders of those used are the topology's
    // own; from the first link left out, the ones used after it move down, and the weights
    // and senders are written beside them (used[i] below the in-degree says so).
    bool compacted = false;
    const auto leave_out = [&] {
      if (compacted) return;
      compacted = true;
      for (int q = 0; q < used; ++q) {
        weight[begin + q] = wt[q];
        sender[begin + q] = sender_of[begin + q];
      }
    };
    for (int l = begin; l < end; ++l) {
      const int j = sender_of[l];
      if (events && !up[l]) {
        if constexpr (!Jitter) {
          if (sending) passed_now[l] = 0;
        }
        leave_out();
        continue;
      }
      const NetworkModel::Link& pl = Plain ? pl0 : par[l];
      if constexpr (!Jitter) {
        if (sending && events && !active[j]) passed_now[l] = 0;
      }
      if (sending && (!events || active[j])) {
        UniformStream& r = rng[l];
        bool lost_channel;
        if (ge) {
          const double u = r.uniform();
          bad[l] = bad[l] ? (u >= p_bg) : (u < p_gb);
          lost_channel = r.uniform() < (bad[l] ? loss_bad : 0.0);
        } else {
          lost_channel = (r.next() >> 11) < pl.loss_below;
        }
        const bool out_of_range = range_on && (w.uav[j].pos - w.uav[i].pos).squaredNorm() > range2;
        const bool lost = lost_channel || out_of_range;
        if constexpr (Jitter) {
          Message& msg = ring_now[l];
          msg.stamp = lost ? -1 : k;
          const double jitter = jitter_s * r.uniform();
          msg.arrival = k + steps_at_or_after(pl.delay + jitter, dt);
        } else {
          passed_now[l] = !lost;
        }
        if (events) ++tally[l].sent;  // else every link sends at every broadcast step
        tally[l].lost += lost;
      }
      Held& h = held[l];
      int best = -1;
      if constexpr (Jitter) {
        std::int64_t newest = h.stamp;
        for (int q = 0; q < capacity; ++q) {
          const Message& msg = ring[static_cast<std::size_t>(q) * links + l];
          if (msg.stamp < 0 || msg.arrival != k) continue;
          ++tally[l].delivered;
          if (msg.stamp > newest) {
            newest = msg.stamp;
            best = q;
          }
        }
      } else if constexpr (Plain) {
        if (due0) {
          if (passed_due0[l]) {
            ++tally[l].delivered;
            best = slot_due0;
          }
        }
      } else if (phase == pl.delay_phase && k >= pl.delay_steps) {
        best = slot_now - pl.delay_slots;
        if (best < 0) best += capacity;
        if (passed[static_cast<std::size_t>(best) * links + l]) {
          ++tally[l].delivered;
        } else {
          best = -1;  // lost
        }
      }
      if (best >= 0) {
        const OwnState* then = history + static_cast<std::size_t>(best) * n;
        if constexpr (Jitter) {
          h.stamp = ring[static_cast<std::size_t>(best) * links + l].stamp;
        } else {
          h.stamp = k - pl.delay_steps;
        }
        h.fresh = k;
        h.p = then[j].p;
        h.v = then[j].v;
        if constexpr (All) net.own_held[l] = then[i];
      }
      if (events && !active[i]) continue;  // a lost UAV uses nothing: no age, no use
      const std::int64_t age_steps = k - h.stamp;
      if (h.stamp < 0 || (drop && h.fresh != k) || age_steps > max_age) {
        leave_out();
        continue;
      }
      const double age = static_cast<double>(age_steps) * dt;
      const int c = begin + used++;
      NeighbourState& r = received[c];
      if constexpr (All) {
        // Own state of the message's instant: p_i − r.p = own_p − p_j, v_i − r.v = own_v − v_j.
        const OwnState& o = net.own_held[l];
        r.p = h.p + (own.position - o.p);
        r.v = h.v + (own.ground.v - o.v);
      } else {
        if (extrapolate && age_steps > 0) {
          r.p = h.p + age * h.v;
        } else {
          r.p = h.p;
        }
        r.v = h.v;
      }
      if (ground_frame) r.p -= offsets.col(j);
      if (compacted) {
        weight[c] = wt[l - begin];
        sender[c] = j;
      }
      age_total += age;
      LinkTally& tl = tally[l];
      tl.age_sum += age;
      ++tl.uses;
      tl.max_age = std::max(tl.max_age, age);
    }
    net.used[i] = used;
    net.age_now[i] = used ? age_total / used : nan;
  }
}

}  // namespace

void radio(const SimulationModel& m, SimulationWorkspace& w) {
  const NetworkModel& nm = m.net;
  if (nm.jitter) {
    nm.placement_all ? radio_links<true, true, false>(m, w) : radio_links<true, false, false>(m, w);
  } else if (nm.placement_all) {
    radio_links<false, true, false>(m, w);
  } else if (nm.uniform_links && !nm.events && !nm.gilbert_elliott && !nm.range_on && !nm.drop &&
             !m.velocity_frame) {
    radio_links<false, false, true>(m, w);
  } else {
    radio_links<false, false, false>(m, w);
  }
}

Eigen::Vector3d active_centre(const SimulationModel& m, const SimulationWorkspace& w) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int count = 0;
  for (int i = 0; i < m.n; ++i) {
    if (!w.net.active[i]) continue;
    c += w.slot.col(i);
    ++count;
  }
  return count ? Eigen::Vector3d(c / count) : c;
}

void record_network(const SimulationModel& m, SimulationWorkspace& w, Eigen::Index q) {
  double* age_r = w.out.message_age.data() + q * m.n;
  for (int i = 0; i < m.n; ++i) age_r[i] = w.net.age_now[i];
  if (m.net.events) {
    double* act_r = w.out.active.data() + q * m.n;
    for (int i = 0; i < m.n; ++i) act_r[i] = w.net.active[i] ? 1.0 : 0.0;
  }
  finish_link_stats(m, w);
}

void link_stats(const SimulationModel& m, const SimulationWorkspace& w,
                SimulationOutput::LinkStats& st) {
  const std::size_t links = m.link_sender.size();
  for (std::size_t l = 0; l < links; ++l) {
    const LinkTally& t = w.net.tally[l];
    st.sent[l] = m.net.events ? t.sent : w.net.sends;
    st.delivered[l] = t.delivered;
    st.lost[l] = t.lost;
    st.max_age[l] = t.uses ? t.max_age : std::numeric_limits<double>::quiet_NaN();
    st.mean_age[l] =
        t.uses ? t.age_sum / static_cast<double>(t.uses) : std::numeric_limits<double>::quiet_NaN();
  }
}

void finish_link_stats(const SimulationModel& m, SimulationWorkspace& w) {
  link_stats(m, w, w.out.links);
}

}  // namespace uavform::loop
