// The radio and the events (docs/network.md). Neutral settings give the ideal network bit for
// bit; the data a UAV uses is checked through the step API against the consensus law written
// out by hand on the point-mass plant (ρ̈ = a exactly, so a = Δv / dt); loss statistics
// against their closed forms; events in the paper scenario against the noise-free paper run.
#include "../../cpp/src/network.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <vector>

#include "../../cpp/src/simulation_loop.hpp"
#include "formation_test_support.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {
using test::in_ground;

ScenarioSpec noisy_four(SyncMode sync) {
  ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  s.noise.position_std = 1.0;
  s.noise.velocity_std = 0.1;
  s.sync.mode = sync;
  s.sync.K3 = 0.5;
  s.sync.K4 = 0.05;
  s.duration = 20.0;
  return s;
}

void expect_same_flight(const SimulationOutput& a, const SimulationOutput& b) {
  ASSERT_EQ(a.records, b.records);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.cross_coupled, b.cross_coupled);
  EXPECT_EQ(a.airspeed, b.airspeed);
  EXPECT_EQ(a.course, b.course);
  EXPECT_EQ(a.bank, b.bank);
  EXPECT_EQ(a.slot_error, b.slot_error);
  EXPECT_EQ(a.formation_error, b.formation_error);
  EXPECT_EQ(a.settling_time, b.settling_time);
  EXPECT_EQ(a.steady_state_error, b.steady_state_error);
}

// The true states at every step of a noise-free point-mass run (what every UAV broadcasts).
struct Track {
  std::vector<Eigen::Matrix3Xd> p, v;
};
Track fly(const ScenarioSpec& s, int steps) {
  Simulation sim(s, 0);
  Track t;
  for (int q = 0; q <= steps; ++q) {
    const FleetState f = sim.state();
    t.p.push_back(f.position);
    t.v.push_back(f.velocity);
    sim.step(1);
  }
  return t;
}

// Four point-mass UAVs without noise, UAV 1 hearing UAV 0 only (weight 0.02).
ScenarioSpec point_mass_four() {
  ScenarioSpec s = test::four_uav_formation(SimPlant::kPointMass);
  s.duration = 4.0;
  return s;
}

// UAV 1's acceleration over step q against the consensus law with UAV 0's data of step
// src(q) (none when negative): `own_delayed` uses UAV 1's own state of the same step
// (placement "all"), `extrapolate` dead-reckons UAV 0's position to step q.
void expect_uses(const ScenarioSpec& s, const std::function<int(int)>& src, bool own_delayed,
                 bool extrapolate) {
  const int steps = 150;
  const Track t = fly(s, steps);
  const double dt = s.dt, w = 0.02, g = s.gamma;
  const Eigen::Vector3d o0 = s.offsets.col(0), o1 = s.offsets.col(1);
  for (int q = 0; q < steps; ++q) {
    const Eigen::Vector3d a = (t.v[q + 1].col(1) - t.v[q].col(1)) / dt;
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    const int r = src(q);
    if (r >= 0) {
      const int me = own_delayed ? r : q;
      Eigen::Vector3d pj = t.p[r].col(0);
      if (extrapolate) pj += (q - r) * dt * t.v[r].col(0);
      expected = -w * ((t.p[me].col(1) - o1 - (pj - o0)) + g * (t.v[me].col(1) - t.v[r].col(0)));
    }
    ASSERT_LT((a - expected).norm(), 1e-8) << "step " << q << " source " << r;
  }
}

// Where a run's formation error is at time t.
double error_at(const SimulationOutput& o, double t) {
  const auto r = static_cast<Eigen::Index>(std::llround(t / 0.02));
  return o.formation_error[r];
}

}  // namespace

TEST(Network, NeutralRadioIsTheIdealNetworkBitForBit) {
  for (SyncMode sync : {SyncMode::kOff, SyncMode::kEstimator, SyncMode::kAcceleration}) {
    const ScenarioSpec ideal = noisy_four(sync);
    const SimulationOutput base = simulate(ideal, 7);
    EXPECT_EQ(base.message_age.size(), 0);  // the ideal path
    ScenarioSpec radio = ideal;
    radio.comm.period = radio.dt;
    radio.comm.range = 1e9;  // finite: the radio's path, but nothing is lost
    const SimulationOutput r = simulate(radio, 7);
    ASSERT_EQ(r.message_age.rows(), r.records);  // the radio's path was taken
    EXPECT_EQ(r.message_age.maxCoeff(), 0.0);
    expect_same_flight(base, r);
    for (std::size_t l = 0; l < r.links.sent.size(); ++l) {  // one message per observation
      EXPECT_EQ(r.links.sent[l], r.records);
      EXPECT_EQ(r.links.delivered[l], r.records);
      EXPECT_EQ(r.links.lost[l], 0);
    }
    ScenarioSpec events = ideal;  // the events' path, with an event that changes nothing
    EventSpec e;
    e.kind = EventKind::kSetGamma;
    e.gamma = ideal.gamma;
    events.events = {e};
    const SimulationOutput ev = simulate(events, 7);
    ASSERT_EQ(ev.active.rows(), ev.records);
    EXPECT_EQ(ev.active.minCoeff(), 1.0);
    expect_same_flight(base, ev);
  }
}

TEST(Network, DelayOfKStepsUsesTheBroadcastOfKStepsEarlier) {
  for (int k : {1, 5}) {
    ScenarioSpec s = point_mass_four();
    s.comm.delay = k * s.dt;
    s.comm.extrapolate = false;
    expect_uses(
        s, [k](int q) { return q - k; }, false, false);
    s.comm.extrapolate = true;
    expect_uses(
        s, [k](int q) { return q - k; }, false, true);
  }
}

TEST(Network, PeriodOfMStepsChangesTheDataEveryMSteps) {
  const int m = 4;
  ScenarioSpec s = point_mass_four();
  s.comm.period = m * s.dt;
  s.comm.extrapolate = false;
  expect_uses(
      s, [](int q) { return q - q % m; }, false, false);
  // Held between messages: the age grows by dt each step and falls back at each message.
  const SimulationOutput o = simulate(s, 0);
  for (Eigen::Index r = 0; r < o.records; ++r) {
    EXPECT_NEAR(o.message_age(r, 1), static_cast<double>(r % m) * s.dt, 1e-12);
  }
  // Dropped between messages: the term is absent at the steps with no fresh message.
  s.comm.on_loss = OnLoss::kDrop;
  expect_uses(
      s, [](int q) { return q % m == 0 ? q : -1; }, false, false);
}

TEST(Network, PlacementAllDelaysTheOwnStateToo) {
  const int k = 5;
  ScenarioSpec s = point_mass_four();
  s.comm.delay = k * s.dt;
  s.comm.placement = Placement::kAll;  // nothing extrapolated, extrapolate true or not
  expect_uses(
      s, [](int q) { return q - k; }, true, false);
  // And not the transmitted form (own current state): the two runs differ.
  ScenarioSpec tx = s;
  tx.comm.placement = Placement::kTransmitted;
  tx.comm.extrapolate = false;
  const SimulationOutput a = simulate(s, 0), b = simulate(tx, 0);
  EXPECT_GT((a.position - b.position).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Network, BernoulliLossRate) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  s.duration = 200.0;
  s.comm.loss = 0.3;
  const SimulationOutput o = simulate(s, 3);
  std::int64_t sent = 0, lost = 0;
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    const double n = static_cast<double>(o.links.sent[l]);
    EXPECT_EQ(o.links.sent[l], o.links.delivered[l] + o.links.lost[l]);  // nothing in flight
    EXPECT_NEAR(o.links.lost[l] / n, 0.3, 4.5 * std::sqrt(0.3 * 0.7 / n));
    sent += o.links.sent[l];
    lost += o.links.lost[l];
  }
  const double n = static_cast<double>(sent);
  EXPECT_NEAR(lost / n, 0.3, 4.0 * std::sqrt(0.3 * 0.7 / n));
}

// A link's own loss overrides the common one; the other links keep the common one.
TEST(Network, PerLinkLossOverridesTheCommonOne) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  s.duration = 200.0;
  s.comm.loss = 0.1;
  s.comm.links = {LinkOverride{0, 2, std::nullopt, 0.6}};
  const SimulationOutput o = simulate(s, 8);
  int overridden = 0;
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    const double n = static_cast<double>(o.links.sent[l]);
    const bool own = o.links.sender[l] == 0 && o.links.receiver[l] == 2;
    const double p = own ? 0.6 : 0.1;
    overridden += own;
    EXPECT_NEAR(o.links.lost[l] / n, p, 4.5 * std::sqrt(p * (1 - p) / n)) << l;
  }
  EXPECT_EQ(overridden, 1);
}

TEST(Network, GilbertElliottStationaryLossAndBurstLength) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  s.duration = 400.0;
  s.comm.loss_model = LossModel::kGilbertElliott;
  const double pgb = 0.05, pbg = 0.25;
  s.comm.p_good_to_bad = pgb;
  s.comm.p_bad_to_good = pbg;
  s.comm.loss_bad = 1.0;
  const SimulationOutput o = simulate(s, 11);
  const double pi_bad = pgb / (pgb + pbg), lambda = 1.0 - pgb - pbg;
  std::int64_t sent = 0, lost = 0;
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    sent += o.links.sent[l];
    lost += o.links.lost[l];
  }
  // The variance of the mean of a two-state chain's indicator: π(1 − π)(1 + λ)/(1 − λ)/N.
  const double n = static_cast<double>(sent);
  const double sd = std::sqrt(pi_bad * (1 - pi_bad) * (1 + lambda) / (1 - lambda) / n);
  EXPECT_NEAR(lost / n, pi_bad * 1.0, 4.0 * sd);
  // Bursts from the age of the data of the UAVs with one in-link (0, 1, 2): with hold,
  // delay 0 and a message every step, a burst of L losses ends at age L dt.
  double total = 0.0;
  int bursts = 0;
  for (int i : {0, 1, 2}) {
    for (Eigen::Index r = 1; r < o.records; ++r) {
      if (o.message_age(r, i) == 0.0 && o.message_age(r - 1, i) > 0.0) {
        total += std::round(o.message_age(r - 1, i) / s.dt);
        ++bursts;
      }
    }
  }
  ASSERT_GT(bursts, 500);
  const double var = (1 - pbg) / (pbg * pbg);  // geometric burst length
  EXPECT_NEAR(total / bursts, 1.0 / pbg, 4.0 * std::sqrt(var / bursts));
}

TEST(Network, NothingIsDeliveredBeyondTheRange) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  s.comm.range = 1.0;  // closer than any two UAVs ever fly here
  const SimulationOutput o = simulate(s, 0);
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    EXPECT_GT(o.links.sent[l], 0);
    EXPECT_EQ(o.links.delivered[l], 0);
  }
  EXPECT_TRUE(o.message_age.array().isNaN().all());  // no data used at all
  s.comm.range = 1e5;
  const SimulationOutput far = simulate(s, 0);
  for (std::size_t l = 0; l < far.links.sent.size(); ++l) EXPECT_EQ(far.links.lost[l], 0);
}

// The range is that of the send time: with a delay of 15 steps, a link delivers exactly the
// messages sent while its two UAVs were within range (the true positions recorded at every
// step are the ones the radio measures), whatever their distance when they arrive. UAV 1
// has one in-link: its data is 15 steps old exactly at the steps a message arrives.
TEST(Network, RangeIsTheDistanceAtTheSendTime) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  s.duration = 40.0;
  s.comm.delay = 15 * s.dt;
  const auto dist = [](const SimulationOutput& o, Eigen::Index r, int j, int i) {
    return (o.position.block<1, 3>(r, 3 * j) - o.position.block<1, 3>(r, 3 * i)).norm();
  };
  // A range the pair 0 → 1 crosses: the median of its distances over the run.
  const SimulationOutput free = simulate(s, 4);
  std::vector<double> d;
  for (Eigen::Index r = 0; r < free.records; ++r) d.push_back(dist(free, r, 0, 1));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  s.comm.range = d[d.size() / 2];
  const SimulationOutput o = simulate(s, 4);
  ASSERT_EQ(o.records, static_cast<Eigen::Index>(std::llround(s.duration / s.dt)) + 1);
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    const int j = o.links.sender[l], i = o.links.receiver[l];
    std::int64_t at_send = 0;
    for (Eigen::Index r = 0; r + 15 < o.records; ++r) at_send += dist(o, r, j, i) <= s.comm.range;
    EXPECT_EQ(o.links.delivered[l], at_send) << j << " -> " << i;
  }
  int disagree = 0;  // steps where the distance at arrival would decide otherwise
  for (Eigen::Index r = 15; r < o.records; ++r) {
    const bool sent_in_range = dist(o, r - 15, 0, 1) <= s.comm.range;
    const bool arrived = std::abs(o.message_age(r, 1) - 15 * s.dt) < 1e-9;
    EXPECT_EQ(arrived, sent_in_range) << "step " << r;
    disagree += sent_in_range != (dist(o, r, 0, 1) <= s.comm.range);
  }
  EXPECT_GT(disagree, 0);
}

TEST(Network, MaxAgeForgetsASilentNeighbour) {
  // UAV 0 is lost at 1 s: UAV 1 (hearing only UAV 0) holds its last message until it is
  // older than max_age, then the term is absent (as without the edge).
  ScenarioSpec s = point_mass_four();
  EventSpec e;
  e.kind = EventKind::kUavLost;
  e.uav = 0;
  e.time = 1.0;
  s.events = {e};
  s.comm.max_age = 0.5;
  s.comm.extrapolate = false;
  const int lost = 50, forget = 25;
  expect_uses(
      s, [](int q) { return q < lost ? q : (q <= lost - 1 + forget ? lost - 1 : -1); }, false,
      false);
}

TEST(Network, MaxAgeIsTheGraphWithoutTheEdge) {
  // A per-link delay longer than max_age: the link 2 → 3 is never fresh enough, so the run
  // is that of the same graph without the edge, array for array.
  ScenarioSpec s = noisy_four(SyncMode::kEstimator);
  s.comm.max_age = 0.5;
  s.comm.links = {LinkOverride{2, 3, 1.0, std::nullopt}};
  ScenarioSpec cut = noisy_four(SyncMode::kEstimator);
  cut.topology = Topology(4, {{0, 1, 0.02}, {1, 0, 0.02}, {0, 2, 0.02}, {1, 3, 0.02}});
  cut.comm.max_age = 0.5;
  expect_same_flight(simulate(s, 5), simulate(cut, 5));
}

// The automatic max_age (docs/network.md, "Forgetting a silent neighbour"), hand-computed:
// max(5 s, (D + (m + 1) P) dt) with D = ⌈(d + J)/dt⌉, P = period/dt, m = ⌈ln 1e-9 / ln q⌉.
TEST(Network, EffectiveMaxAgeFromTheRadiosSettings) {
  const double dt = 0.02;
  CommSpec c;
  EXPECT_DOUBLE_EQ(effective_max_age(c, dt), 5.0);  // the ideal radio: the floor
  c.delay = 4.9;                                    // (245 + 1) steps: below the floor
  EXPECT_DOUBLE_EQ(effective_max_age(c, dt), 5.0);
  c.delay = 6.0;
  EXPECT_NEAR(effective_max_age(c, dt), 301 * dt, 1e-12);
  c.jitter = 0.1;
  c.period = 0.1;
  EXPECT_NEAR(effective_max_age(c, dt), (305 + 5) * dt, 1e-12);
  c.loss = 0.5;  // 0.5^30 < 1e-9 < 0.5^29
  EXPECT_NEAR(effective_max_age(c, dt), (305 + 31 * 5) * dt, 1e-12);
  c.links = {LinkOverride{0, 1, 6.5, 0.9}};  // the largest delay and loss count: 0.9^197 < 1e-9
  EXPECT_NEAR(effective_max_age(c, dt), (330 + 198 * 5) * dt, 1e-9);
  c.links = {LinkOverride{0, 1, std::nullopt, 1.0}};  // a link that never delivers holds nothing
  EXPECT_NEAR(effective_max_age(c, dt), (305 + 31 * 5) * dt, 1e-12);
  CommSpec ge;
  ge.loss_model = LossModel::kGilbertElliott;
  ge.period = 0.1;
  ge.p_good_to_bad = 0.01;
  ge.p_bad_to_good = 0.1;
  ge.loss_bad = 1.0;  // after a loss the next is lost with 0.9: m = 197
  ge.loss = 0.99;     // not used by the chain
  EXPECT_NEAR(effective_max_age(ge, dt), 198 * 5 * dt, 1e-12);
  // A loss in a row as likely as 1 − 1e-17 (1 in double precision): never forgotten.
  ge.p_bad_to_good = 1e-17;
  EXPECT_EQ(effective_max_age(ge, dt), std::numeric_limits<double>::infinity());
  // Set by hand, it is the value set, inf included, below the floor too.
  c.max_age = 2.5;
  EXPECT_EQ(effective_max_age(c, dt), 2.5);
  c.max_age = std::numeric_limits<double>::infinity();
  EXPECT_EQ(effective_max_age(c, dt), c.max_age);
  // Bad inputs name the field.
  const auto path_of = [](const CommSpec& x, double step = 0.02) {
    try {
      effective_max_age(x, step);
    } catch (const SpecError& e) {
      return e.path();
    }
    return std::string("(no error)");
  };
  CommSpec b;
  EXPECT_EQ(path_of(b, 0.0), "dt");
  b.delay = -1.0;
  EXPECT_EQ(path_of(b), "comm.delay");
  b = CommSpec{};
  b.period = 0.03;
  EXPECT_EQ(path_of(b), "comm.period");
  b = CommSpec{};
  b.max_age = 0.0;
  EXPECT_EQ(path_of(b), "comm.max_age");
}

// A working link is never forgotten by the automatic max_age. Its radio term is tight: without
// loss and jitter the newest message is at most D + P − 1 steps old, one step below
// (D + P) dt, so that value set by hand flies as max_age = inf and one step less cuts the
// link. With jitter and (bursty) loss, heavy enough for the radio term to pass the floor, the
// automatic age flies as inf, bit for bit.
TEST(Network, AutomaticMaxAgeNeverForgetsAWorkingLink) {
  ScenarioSpec s = noisy_four(SyncMode::kEstimator);
  s.comm.delay = 15 * s.dt;
  s.comm.period = 5 * s.dt;
  const SimulationOutput o = simulate(s, 2);
  ScenarioSpec forever = s;
  forever.comm.max_age = std::numeric_limits<double>::infinity();
  expect_same_flight(o, simulate(forever, 2));
  const double radio_term = 20 * s.dt;
  for (std::size_t l = 0; l < o.links.max_age.size(); ++l) {
    EXPECT_NEAR(o.links.max_age[l], radio_term - s.dt, 1e-12) << l;
  }
  ScenarioSpec exact = s;
  exact.comm.max_age = radio_term;
  expect_same_flight(o, simulate(exact, 2));
  ScenarioSpec tight = s;
  tight.comm.max_age = radio_term - 2 * s.dt;
  EXPECT_GT((simulate(tight, 2).position - o.position).cwiseAbs().maxCoeff(), 1e-6);
  for (LossModel model : {LossModel::kBernoulli, LossModel::kGilbertElliott}) {
    ScenarioSpec r = noisy_four(SyncMode::kOff);
    r.duration = 100.0;
    r.comm.delay = 0.3;
    r.comm.jitter = 0.25;
    r.comm.period = 0.1;
    r.comm.loss = 0.7;
    r.comm.loss_model = model;
    r.comm.p_good_to_bad = 0.05;
    r.comm.p_bad_to_good = 0.2;
    const double limit = effective_max_age(r.comm, r.dt);
    EXPECT_GT(limit, 5.0);  // the radio's term, not the floor
    const SimulationOutput a = simulate(r, 9);
    ScenarioSpec inf = r;
    inf.comm.max_age = std::numeric_limits<double>::infinity();
    expect_same_flight(a, simulate(inf, 9));
    for (std::size_t l = 0; l < a.links.max_age.size(); ++l) {
      EXPECT_LT(a.links.max_age[l], limit) << l;
      EXPECT_GT(a.links.lost[l], 0) << l;
    }
  }
}

// Dead reckoning (docs/network.md): a neighbour accelerating at a seen through data τ old
// is placed a·τ²/2 off, and its velocity, τ old, is a·τ off, which the velocity gain makes
// γ·a·τ in the consensus term. UAV 0 hears nobody and flies a slow sideways slot transition
// (its acceleration is the slot's s̈, fed forward); UAV 1 hears it with delay τ. On the point
// mass UAV 1's acceleration over a step is its command, so the error its data puts into the
// law is (a₁ − law with UAV 0's true state of the same step)/w.
TEST(Network, DeadReckoningLeavesTheVelocityTermOffByGammaATau) {
  const double w = 0.5, tau = 0.5, big_t = 200.0, lateral = 200.0;
  ScenarioSpec s = test::four_uav_formation(SimPlant::kPointMass);
  s.uavs.resize(2);
  s.uavs[0] = UavInit{{0, 0, 500}, 38.0, 0.0, 0.0};
  s.uavs[1] = UavInit{{-10, 0, 500}, 38.0, 0.0, 0.0};
  s.offsets = Eigen::Matrix3Xd::Zero(3, 2);
  s.offsets.col(1) << -10, 0, 0;
  s.topology = Topology(2, {{0, 1, w}});
  s.duration = 60.0;
  s.comm.delay = tau;
  EventSpec e;
  e.kind = EventKind::kSetOffsets;
  e.time = 0.0;
  e.offsets = s.offsets;
  e.offsets(1, 0) = lateral;
  e.transition = big_t;
  s.events = {e};
  // UAV 0's slot, east component, along the quintic of docs/network.md: s, ṡ, s̈ at time t.
  const auto slot0 = [&](double t, int d) {
    const double x = t / big_t;
    if (d == 0) return lateral * x * x * x * (10 - 15 * x + 6 * x * x);
    if (d == 1) return lateral / big_t * 30 * x * x * (1 - x) * (1 - x);
    return lateral / (big_t * big_t) * 60 * x * (1 - 3 * x + 2 * x * x);
  };
  for (double gamma : {0.0, 6.0}) {
    s.gamma = gamma;
    const int steps = static_cast<int>(std::llround(s.duration / s.dt));
    const Track t = fly(s, steps);
    double worst = 0.0, seen = 0.0;
    int checked = 0;
    for (int q = 2000; q < steps; ++q) {  // 40–60 s: s̈ near its peak (at 0.211 T = 42 s)
      const double tq = q * s.dt, a = slot0(tq, 2);
      const Eigen::Vector3d a1 = (t.v[q + 1].col(1) - t.v[q].col(1)) / s.dt;
      Eigen::Vector3d rel = t.p[q].col(1) - s.offsets.col(1) - t.p[q].col(0);
      rel.y() += slot0(tq, 0);
      Eigen::Vector3d dv = t.v[q].col(1) - t.v[q].col(0);
      dv.y() += slot0(tq, 1);
      const double data_error = (a1.y() + w * (rel.y() + gamma * dv.y())) / w;
      const double expected = -a * (tau * tau / 2 + gamma * tau);
      worst = std::max(worst, std::abs(data_error - expected) / std::abs(expected));
      seen = std::max(seen, std::abs(data_error));
      ++checked;
    }
    ASSERT_GT(checked, 900);
    EXPECT_LT(worst, 0.02) << "gamma " << gamma;
    const double a_peak = lateral / (big_t * big_t) * 5.7735;  // max σ'' = 10/√3
    if (gamma > 0.0) {  // the velocity term dominates: 1 + 2γ/τ = 25 times the position's
      EXPECT_GT(seen, 20.0 * a_peak * tau * tau / 2);
    }
  }
}

TEST(Network, LostUavLeavesTheFormationAndTheOthersKeepIt) {
  const ScenarioSpec paper = test::paper_formation();
  const SimulationOutput ref = simulate(paper, 0);
  ScenarioSpec s = paper;
  EventSpec e;
  e.kind = EventKind::kUavLost;
  e.uav = 3;
  e.time = 100.0;
  s.events = {e};
  // With the default (automatic) max_age its neighbour UAV 4 forgets it after 5 s (the
  // floor: on the ideal radio every message is of the step itself).
  ASSERT_FALSE(s.comm.max_age.has_value());
  EXPECT_DOUBLE_EQ(effective_max_age(s.comm, s.dt), 5.0);
  // Never forgotten, it is followed as a dead-reckoned ghost (docs/network.md).
  ScenarioSpec ghost = s;
  ghost.comm.max_age = std::numeric_limits<double>::infinity();
  const SimulationOutput g = simulate(ghost, 0);
  ASSERT_FALSE(g.diverged) << g.reason;
  EXPECT_GT(error_at(g, 200.0), 1.0);
  const SimulationOutput o = simulate(s, 0);
  ASSERT_FALSE(o.diverged) << o.reason;
  EXPECT_LE(error_at(o, 200.0), error_at(ref, 200.0) + 0.10);
  const Eigen::Index r100 = 5000;
  EXPECT_EQ(o.active(r100 - 1, 3), 1.0);
  EXPECT_EQ(o.active(r100, 3), 0.0);
  EXPECT_TRUE(std::isnan(o.slot_error(o.records - 1, 3)));
  EXPECT_FALSE(std::isnan(o.slot_error(o.records - 1, 4)));
  // The lost UAV flies on with its last commands: its course stays where it was.
  EXPECT_NEAR(o.course(o.records - 1, 3), o.course(r100, 3), 0.01);
  // It uses nothing from then on: no age of its own; its neighbours still hear each other.
  EXPECT_FALSE(std::isnan(o.message_age(r100 - 1, 3)));
  for (Eigen::Index r = r100; r < o.records; ++r) EXPECT_TRUE(std::isnan(o.message_age(r, 3)));
  EXPECT_FALSE(std::isnan(o.message_age(o.records - 1, 0)));
  EXPECT_TRUE(o.cross_coupled.block(r100, 9, o.records - r100, 3).array().isNaN().all());
  EXPECT_TRUE(o.cross_coupled.block(0, 9, r100, 3).allFinite());
  EXPECT_TRUE(o.cross_coupled.col(12).allFinite());
}

// A link down from the start is never used: its ages are NaN, not 0; the others' are 0 (an
// ideal radio's data is of the step itself).
TEST(Network, NeverUsedLinkHasNoAge) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  EventSpec down;
  down.kind = EventKind::kLinkDown;
  down.time = 0.0;
  down.edges = {{0, 1}};
  s.events = {down};
  s.duration = 5.0;
  const SimulationOutput o = simulate(s, 1);
  ASSERT_FALSE(o.diverged) << o.reason;
  int seen = 0;
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    if (o.links.sender[l] == 0 && o.links.receiver[l] == 1) {
      ++seen;
      EXPECT_TRUE(std::isnan(o.links.max_age[l]));
      EXPECT_TRUE(std::isnan(o.links.mean_age[l]));
    } else {
      EXPECT_EQ(o.links.max_age[l], 0.0);
      EXPECT_EQ(o.links.mean_age[l], 0.0);
    }
  }
  EXPECT_EQ(seen, 1);
}

TEST(Network, SetOffsetsTransitionIsFedForward) {
  const ScenarioSpec paper = test::paper_formation();
  Eigen::Matrix3Xd line(3, 5);  // line abreast, 4 m apart, one altitude
  line << 0, 0, 0, 0, 0, 0, 4, -4, 8, -8, 0, 0, 0, 0, 0;
  auto run = [&](double transition) {
    ScenarioSpec s = paper;
    EventSpec e;
    e.kind = EventKind::kSetOffsets;
    e.time = 100.0;
    e.offsets = in_ground(line);
    e.transition = transition;
    s.events = {e};
    return simulate(s, 0);
  };
  const SimulationOutput smooth = run(20.0), jump = run(0.0);
  ASSERT_FALSE(smooth.diverged);
  ASSERT_FALSE(jump.diverged);
  auto peak = [](const SimulationOutput& o) {
    return o.slot_error.middleRows(5000, 2000).maxCoeff();  // 100–140 s
  };
  EXPECT_GT(peak(jump), 3.0);
  EXPECT_LE(peak(smooth), 0.25 * peak(jump));
  EXPECT_LT(error_at(smooth, 200.0), 0.05);  // the new shape is reached
  ASSERT_TRUE(smooth.settling_time.has_value());
  EXPECT_GE(*smooth.settling_time, 120.0);  // the metrics start after the transition
}

// A second set_offsets during a transition starts from where the first is at that step, by
// the quintic of docs/network.md written here, and blends from there to its own offsets.
TEST(Network, SecondSetOffsetsStartsFromTheFirstsBlendAtItsStep) {
  ScenarioSpec s = test::paper_formation();
  const Eigen::Matrix3Xd s0 = s.offsets;
  Eigen::Matrix3Xd s1 = s0, s2 = s0;
  s1.row(1) *= 2.0;  // wider
  s2.row(0) *= 3.0;  // then longer
  EventSpec a, b;
  a.kind = b.kind = EventKind::kSetOffsets;
  a.time = 10.0, a.transition = 20.0, a.offsets = s1;
  b.time = 20.0, b.transition = 8.0, b.offsets = s2;
  s.events = {a, b};
  const auto model = make_simulation_model(s);
  SimulationWorkspace w;
  loop::allocate(*model, w);
  loop::start_run(*model, 1, 0, w);
  const auto sigma = [](double tau) {
    return tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
  };
  const double dt = s.dt;
  const auto kb = static_cast<Eigen::Index>(std::llround(b.time / dt));
  const Eigen::Matrix3Xd at_b = s0 + sigma((b.time - a.time) / a.transition) * (s1 - s0);
  double worst = 0.0;
  for (Eigen::Index k = 1; k <= kb + 500; ++k) {
    w.k = k;
    loop::apply_events(*model, w);
    const double t = static_cast<double>(k) * dt;
    const Eigen::Matrix3Xd expect =
        t < a.time   ? s0
        : t < b.time ? Eigen::Matrix3Xd(s0 + sigma((t - a.time) / a.transition) * (s1 - s0))
                     : Eigen::Matrix3Xd(at_b + sigma(std::min((t - b.time) / b.transition, 1.0)) *
                                                   (s2 - at_b));
    worst = std::max(worst, (w.net.offsets - expect).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ((w.net.offsets - s2).cwiseAbs().maxCoeff(), 0.0);  // the second's end
}

TEST(Network, DelayedFormationSettlesWithExtrapolation) {
  ScenarioSpec s = test::paper_formation();
  s.comm.delay = 0.3;
  const SimulationOutput o = simulate(s, 0);
  ASSERT_FALSE(o.diverged) << o.reason;
  ASSERT_TRUE(o.settling_time.has_value());
  EXPECT_LT(error_at(o, 200.0), 0.5);
  EXPECT_NEAR(o.message_age.bottomRows(1).maxCoeff(), 0.3, 1e-9);
  // Without it every neighbour looks v τ behind: the formation brakes (docs/network.md).
  s.comm.extrapolate = false;
  const SimulationOutput lag = simulate(s, 0);
  EXPECT_LT(lag.airspeed.bottomRows(1).maxCoeff(), o.airspeed.bottomRows(1).minCoeff() - 1.0);
}

TEST(Network, LinkDownAndUp) {
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  EventSpec down, up;
  down.kind = EventKind::kLinkDown;
  down.time = 5.0;
  down.edges = {{0, 1}};
  up.kind = EventKind::kLinkUp;
  up.time = 15.0;
  up.edges = {{0, 1}};
  s.events = {down, up};
  const SimulationOutput o = simulate(s, 0);
  // Link 0 → 1 is UAV 1's only link: no data 5–15 s, fresh data again after.
  EXPECT_EQ(o.links.sent[1], 1001 - 500);
  EXPECT_TRUE(std::isnan(o.message_age(600, 1)));
  EXPECT_EQ(o.message_age(800, 1), 0.0);
}

TEST(Network, JitterKeepsTheNewestStamp) {
  // A message every step, delay 0.1 s plus up to 0.1 s of jitter: arrivals overtake each
  // other, yet the data used never goes back in time and is at most 0.2 s old; every message
  // sent is delivered or still in flight. A message is used at the first step at or after
  // its arrival, never before: with a jitter drawn (above 1e-9 steps but for a chance of
  // order 1e-9 per message), at least 6 steps of 0.02 s after it was sent, not the delay's 5.
  ScenarioSpec s = noisy_four(SyncMode::kOff);
  s.comm.delay = 0.1;
  s.comm.jitter = 0.1;
  const SimulationOutput o = simulate(s, 2);
  const double dt = s.dt;
  for (int i : {0, 1, 2}) {  // one in-link each
    double last_stamp = -1.0;
    bool aged = false;
    for (Eigen::Index r = 0; r < o.records; ++r) {
      const double age = o.message_age(r, i);
      if (std::isnan(age)) {
        EXPECT_LT(r, 11);  // nothing yet: the first message arrives after 6 to 10 steps
        continue;
      }
      EXPECT_GE(r, 6);
      EXPECT_GE(age, 0.12 - 1e-9);
      EXPECT_LE(age, 0.2 + 1e-9);
      aged = aged || age > 0.1 + 1e-9;
      const double stamp = static_cast<double>(r) - std::round(age / dt);
      EXPECT_GE(stamp, last_stamp);
      last_stamp = stamp;
    }
    EXPECT_TRUE(aged);  // the jitter did delay some messages beyond the delay
  }
  for (std::size_t l = 0; l < o.links.sent.size(); ++l) {
    const std::int64_t in_flight = o.links.sent[l] - o.links.delivered[l] - o.links.lost[l];
    EXPECT_EQ(o.links.lost[l], 0);
    EXPECT_GE(in_flight, 0);
    EXPECT_LE(in_flight, 10);
  }
}

TEST(Network, EventReplayReportsEachChangeOfTheUavsCutOff) {
  // A chain 0 -> 1 -> 2 -> 3 with a shortcut 1 -> 3: losing UAV 2 keeps 3 (through the
  // shortcut); taking the shortcut down then cuts 3 off; a later set_gamma changes nothing.
  const Topology t(4, {{0, 1, 1.0}, {1, 2, 1.0}, {2, 3, 1.0}, {1, 3, 1.0}});
  std::vector<EventSpec> ev(3);
  ev[0].kind = EventKind::kUavLost;
  ev[0].uav = 2;
  ev[1].kind = EventKind::kLinkDown;
  ev[1].edges = {{1, 3}};
  ev[2].kind = EventKind::kSetGamma;
  ev[2].gamma = 1.0;
  const std::vector<EventCut> cut = cut_off_after_events(t, ev, {});
  ASSERT_EQ(cut.size(), 1u);
  EXPECT_EQ(cut[0].event, 1);
  EXPECT_EQ(cut[0].uavs, std::vector<int>{3});
  // With a leader pinned into UAV 1, losing UAV 1 cuts off everyone it fed.
  ev[0].uav = 1;
  const std::vector<EventCut> led = cut_off_after_events(t, {ev[0]}, {1});
  ASSERT_EQ(led.size(), 1u);
  EXPECT_EQ(led[0].uavs, (std::vector<int>{0, 2, 3}));
  EXPECT_EQ(t.reached_from(std::vector<int>{2}), (std::vector<int>{2, 3}));
  EXPECT_EQ(t.source_components(), (std::vector<std::vector<int>>{{0}}));
}
