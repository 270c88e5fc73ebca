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

// What one step of the radio shares over its links: the step, its phase in the broadcast
// period and the ring's slots, and the model's switches read once. `Plain` is the common radio
// (the same Bernoulli loss and delay on every link, no events, no range, hold, ground frame, no
// jitter, placement "transmitted"), compiled apart so that the tests of the other switches fold
// away.
struct RadioStep {
  std::int64_t k = 0;
  double dt = 0.0;
  bool drop = false, ge = false, events = false, range_on = false;
  bool ground_frame = true;  // receivers form the formation view here (Eq. 1)
  std::int64_t max_age = 0, phase = 0;
  bool sending = false;  // a broadcast step
  int capacity = 1, slot_now = 0;
  std::size_t links = 0;
  Message* ring_now = nullptr;         // this step's ring slot (jitter)
  std::uint8_t* passed_now = nullptr;  // this step's slot of whether messages got through
  // The plain radio's one parameter set (no store in the loop can alias it) and its one ring
  // slot due for delivery.
  NetworkModel::Link pl0;
  bool due0 = false;
  int slot_due0 = 0;
  const std::uint8_t* passed_due0 = nullptr;
  const Eigen::Matrix3Xd* offsets = nullptr;  // the slots the ground frame subtracts
};

template <bool Jitter, bool Plain>
RadioStep radio_step(const SimulationModel& m, SimulationWorkspace& w) {
  const NetworkModel& nm = m.net;
  NetworkWork& net = w.net;
  RadioStep s;
  s.k = w.k;
  s.dt = m.dt;
  s.drop = !Plain && nm.drop;
  s.ge = !Plain && nm.gilbert_elliott;
  s.events = !Plain && nm.events;
  s.range_on = !Plain && nm.range_on;
  s.ground_frame = Plain || !m.velocity_frame;
  s.max_age = nm.max_age_steps;
  s.capacity = nm.capacity;
  s.phase = s.k % nm.period_steps;
  s.sending = s.phase == 0;
  s.slot_now = static_cast<int>((s.k / nm.period_steps) % s.capacity);
  s.links = m.link_sender.size();
  const std::size_t slot = static_cast<std::size_t>(s.slot_now) * s.links;
  s.ring_now = net.ring.data() + (Jitter ? slot : 0);
  s.passed_now = net.passed.data() + (Jitter ? 0 : slot);
  s.pl0 = Plain && !nm.link.empty() ? nm.link[0] : NetworkModel::Link{};
  s.due0 = Plain && s.phase == s.pl0.delay_phase && s.k >= s.pl0.delay_steps;
  s.slot_due0 = s.slot_now - s.pl0.delay_slots;
  if (s.slot_due0 < 0) s.slot_due0 += s.capacity;
  s.passed_due0 = net.passed.data() + static_cast<std::size_t>(s.slot_due0) * s.links;
  s.offsets = s.events ? &net.offsets : &m.spec.offsets;
  return s;
}

// At a broadcast step, j's message on link l (to i) into the ring unless the channel or the
// range loses it, drawing in this order from the link's stream: the chain's transition
// (Gilbert–Elliott only), the loss, the jitter (jitter > 0 only); all are drawn even when the
// range loses the message, and the ring entry is written lost or not (stamp −1: lost).
template <bool Jitter>
[[gnu::always_inline]] inline void send(const RadioStep& s, const NetworkModel& nm,
                                        const NetworkModel::Link& pl, SimulationWorkspace& w, int i,
                                        int j, std::size_t l) {
  NetworkWork& net = w.net;
  UniformStream& r = net.rng[l];
  bool lost_channel;
  if (s.ge) {
    const double u = r.uniform();
    net.bad[l] = net.bad[l] ? (u >= nm.p_bg) : (u < nm.p_gb);
    lost_channel = r.uniform() < (net.bad[l] ? nm.loss_bad : 0.0);
  } else {
    lost_channel = (r.next() >> 11) < pl.loss_below;
  }
  const bool out_of_range = s.range_on && (w.uav[static_cast<std::size_t>(j)].pos -
                                           w.uav[static_cast<std::size_t>(i)].pos)
                                                  .squaredNorm() > nm.range2;
  const bool lost = lost_channel || out_of_range;
  if constexpr (Jitter) {
    Message& msg = s.ring_now[l];
    msg.stamp = lost ? -1 : s.k;
    const double jitter = nm.jitter_s * r.uniform();
    msg.arrival = s.k + steps_at_or_after(pl.delay + jitter, s.dt);
  } else {
    s.passed_now[l] = !lost;
  }
  if (s.events) ++net.tally[l].sent;  // else every link sends at every broadcast step
  net.tally[l].lost += lost;
}

// The ring slot of the message link l delivers at this step, or −1: each message arrives
// once, at its arrival step, and the newest stamp is kept. Without jitter the only candidate is
// the message sent delay_steps ago, in slot `slot_now` − delay / period; with jitter every slot
// is looked at.
template <bool Jitter, bool Plain>
[[gnu::always_inline]] inline int arrival(const RadioStep& s, const NetworkModel::Link& pl,
                                          NetworkWork& net, std::size_t l) {
  int best = -1;
  if constexpr (Jitter) {
    std::int64_t newest = net.held[l].stamp;
    for (int q = 0; q < s.capacity; ++q) {
      const Message& msg = net.ring[static_cast<std::size_t>(q) * s.links + l];
      if (msg.stamp < 0 || msg.arrival != s.k) continue;
      ++net.tally[l].delivered;
      if (msg.stamp > newest) {
        newest = msg.stamp;
        best = q;
      }
    }
  } else if constexpr (Plain) {
    if (s.due0 && s.passed_due0[l]) {
      ++net.tally[l].delivered;
      best = s.slot_due0;
    }
  } else if (s.phase == pl.delay_phase && s.k >= pl.delay_steps) {
    best = s.slot_now - pl.delay_slots;
    if (best < 0) best += s.capacity;
    if (net.passed[static_cast<std::size_t>(best) * s.links + l]) {
      ++net.tally[l].delivered;
    } else {
      best = -1;  // lost
    }
  }
  return best;
}

// The receiver i now holds the message of ring slot `best` on link l from j: j's broadcast of
// its send step (and, placement "all", i's own of that step).
template <bool Jitter, bool All>
[[gnu::always_inline]] inline void hold(const RadioStep& s, const NetworkModel::Link& pl,
                                        NetworkWork& net, std::size_t n, int i, int j,
                                        std::size_t l, int best) {
  const OwnState* then = net.history.data() + static_cast<std::size_t>(best) * n;
  Held& h = net.held[l];
  if constexpr (Jitter) {
    h.stamp = net.ring[static_cast<std::size_t>(best) * s.links + l].stamp;
  } else {
    h.stamp = s.k - pl.delay_steps;
  }
  h.fresh = s.k;
  h.p = then[j].p;
  h.v = then[j].v;
  if constexpr (All) net.own_held[l] = then[i];
}

// What the receiver uses of the message it holds (age = its age [s]), into entry c of its
// part of `received`: the neighbour's position and velocity (extrapolated by the age, or, with
// placement "all", the receiver's own state of the message's instant), less its slot in the
// ground frame.
template <bool All>
[[gnu::always_inline]] inline void use(const RadioStep& s, const NetworkModel& nm,
                                       const NetworkWork& net, const Broadcast& own, const Held& h,
                                       std::size_t l, int j, std::int64_t age_steps, double age,
                                       NeighbourState& r) {
  if constexpr (All) {
    // Own state of the message's instant: p_i − r.p = own_p − p_j, v_i − r.v = own_v − v_j.
    const OwnState& o = net.own_held[l];
    r.p = h.p + (own.position - o.p);
    r.v = h.v + (own.ground.v - o.v);
  } else {
    if (nm.extrapolate && age_steps > 0) {
      r.p = h.p + age * h.v;
    } else {
      r.p = h.p;
    }
    r.v = h.v;
  }
  if (s.ground_frame) r.p -= s.offsets->col(j);
}

// The radio for one choice of the per-model switches that change the work per link: jitter
// (every ring slot can hold an arrival) and placement "all" (the receiver's own states ride
// along). At a broadcast step every UAV's broadcast goes into the history; then per link
// j → i, in link order: send, deliver and hold (above), and, if the data held is fresh enough,
// use it, compacted into the receiver's part of `received` with the link's statistics.
template <bool Jitter, bool All, bool Plain>
void radio_links(const SimulationModel& m, SimulationWorkspace& w) {
  static_assert(!Plain || (!Jitter && !All));
  const NetworkModel& nm = m.net;
  NetworkWork& net = w.net;
  const RadioStep s = radio_step<Jitter, Plain>(m, w);
  const std::size_t n = static_cast<std::size_t>(m.n);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int* sender_of = m.link_sender.data();
  if (s.sending) {
    ++net.sends;
    OwnState* now = net.history.data() + static_cast<std::size_t>(s.slot_now) * n;
    for (std::size_t j = 0; j < n; ++j) now[j] = OwnState{w.sent[j].position, w.sent[j].ground.v};
  }
  for (int i = 0; i < m.n; ++i) {
    const int begin = m.link_begin[i], end = m.link_begin[i + 1];
    const double* wt = m.spec.topology.weights(i).data();
    const Broadcast& own = w.sent[static_cast<std::size_t>(i)];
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
        net.weight[begin + q] = wt[q];
        net.sender[begin + q] = sender_of[begin + q];
      }
    };
    for (int l = begin; l < end; ++l) {
      const int j = sender_of[l];
      const auto ul = static_cast<std::size_t>(l);
      if (s.events && !net.up[ul]) {
        if constexpr (!Jitter) {
          if (s.sending) s.passed_now[l] = 0;
        }
        leave_out();
        continue;
      }
      const NetworkModel::Link& pl = Plain ? s.pl0 : nm.link[ul];
      const bool sender_in = !s.events || net.active[static_cast<std::size_t>(j)];
      if constexpr (!Jitter) {
        if (s.sending && !sender_in) s.passed_now[l] = 0;
      }
      if (s.sending && sender_in) send<Jitter>(s, nm, pl, w, i, j, ul);
      const int best = arrival<Jitter, Plain>(s, pl, net, ul);
      if (best >= 0) hold<Jitter, All>(s, pl, net, n, i, j, ul, best);
      if (s.events && !net.active[static_cast<std::size_t>(i)])
        continue;  // a lost UAV uses nothing
      const Held& h = net.held[ul];
      const std::int64_t age_steps = s.k - h.stamp;
      if (h.stamp < 0 || (s.drop && h.fresh != s.k) || age_steps > s.max_age) {
        leave_out();
        continue;
      }
      const double age = static_cast<double>(age_steps) * s.dt;
      const int c = begin + used++;
      use<All>(s, nm, net, own, h, ul, j, age_steps, age, w.received[static_cast<std::size_t>(c)]);
      if (compacted) {
        net.weight[c] = wt[l - begin];
        net.sender[c] = j;
      }
      age_total += age;
      LinkTally& tl = net.tally[ul];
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
