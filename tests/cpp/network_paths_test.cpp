// The radio's compiled-apart paths (docs/network.md, "Cost") against the general one: the
// common radio (one delay and loss on every link, no events) is its own instantiation with
// its parameters and due ring slot read once per step and `sent` counted once; a per-link
// override equal to the common values, or an event that changes nothing, takes the general
// path, which must fly the same run bit for bit. And the one-byte ring without jitter:
// messages in flight when a link goes down are lost, none of them arrives after it comes
// back up.
#include <gtest/gtest.h>

#include <cmath>

#include "formation_test_support.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {

ScenarioSpec radio_four() {
  ScenarioSpec s = test::four_uav_formation(SimPlant::kLinear);
  s.noise.position_std = 1.0;
  s.noise.velocity_std = 0.1;
  s.duration = 20.0;
  s.comm.period = 2 * s.dt;
  s.comm.delay = 0.1;
  s.comm.loss = 0.3;
  return s;
}

void expect_same_run(const SimulationOutput& a, const SimulationOutput& b) {
  ASSERT_EQ(a.records, b.records);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.airspeed, b.airspeed);
  EXPECT_EQ(a.course, b.course);
  EXPECT_EQ(a.slot_error, b.slot_error);
  EXPECT_EQ(a.formation_error, b.formation_error);
  // The same ages, NaN (no data used) where the other is NaN.
  EXPECT_TRUE((a.message_age.array() == b.message_age.array() ||
               (a.message_age.array().isNaN() && b.message_age.array().isNaN()))
                  .all());
  EXPECT_EQ(a.links.sent, b.links.sent);
  EXPECT_EQ(a.links.delivered, b.links.delivered);
  EXPECT_EQ(a.links.lost, b.links.lost);
  EXPECT_EQ(a.links.mean_age, b.links.mean_age);
  EXPECT_EQ(a.links.max_age, b.links.max_age);
}

}  // namespace

TEST(NetworkPaths, TheCommonRadioFliesAsTheGeneralOne) {
  const ScenarioSpec plain = radio_four();
  const SimulationOutput a = simulate(plain, 7);
  ASSERT_FALSE(a.diverged);
  ASSERT_GT(a.links.lost[0], 0);

  // The same values as a per-link override: the general path.
  ScenarioSpec overridden = plain;
  const int receiver = 1, sender = plain.topology.neighbours(receiver)[0];
  LinkOverride o;
  o.sender = sender;
  o.receiver = receiver;
  o.delay = plain.comm.delay;
  o.loss = plain.comm.loss;
  overridden.comm.links = {o};
  expect_same_run(a, simulate(overridden, 7));

  // An event that changes nothing: the general path with events.
  ScenarioSpec evented = plain;
  EventSpec e;
  e.time = 5.0;
  e.kind = EventKind::kSetGamma;
  e.gamma = plain.gamma;
  evented.events = {e};
  expect_same_run(a, simulate(evented, 7));
}

TEST(NetworkPaths, ALinkDownLosesWhatItCarriesAndDeliversNothingOld) {
  ScenarioSpec s = radio_four();
  s.comm.loss = 0.0;
  const double dt = s.dt;
  const int receiver = 1, sender = s.topology.neighbours(receiver)[0];
  EventSpec down, up;
  down.time = 6.0;
  down.kind = EventKind::kLinkDown;
  down.edges = {{sender, receiver}};
  up = down;
  up.time = 9.0;
  up.kind = EventKind::kLinkUp;
  s.events = {down, up};
  const SimulationOutput o = simulate(s, 3);
  ASSERT_FALSE(o.diverged);
  int l = -1;
  for (std::size_t q = 0; q < o.links.sender.size(); ++q) {
    if (o.links.sender[q] == sender && o.links.receiver[q] == receiver) l = static_cast<int>(q);
  }
  ASSERT_GE(l, 0);
  // Broadcasts every 2 steps, 5 steps of delay: at the step the link goes down (300, even)
  // the messages sent at steps 296 and 298 are in flight, and they are all it loses.
  EXPECT_EQ(o.links.lost[l], 2);
  // Down for 150 steps, 75 broadcasts not sent; at the end the last 3 are in flight (sent at
  // 996, 998 and 1000, arriving after the run's last step 1000).
  const std::int64_t broadcasts = 1000 / 2 + 1;
  EXPECT_EQ(o.links.sent[l], broadcasts - 75);
  EXPECT_EQ(o.links.sent[l] - o.links.delivered[l] - o.links.lost[l], 3);
  // After the link comes back (step 450), the receiver uses what was sent from then on only:
  // its data is never older than the delay plus a period, and none from before the gap.
  for (Eigen::Index r = 450; r < o.records; ++r) {
    const double age = o.message_age(r, receiver);
    if (std::isnan(age)) {
      EXPECT_LT(r, 456);  // the first message after the gap arrives 5 steps after it is sent
      continue;
    }
    EXPECT_LE(age, 0.1 + dt + 1e-9) << r;
  }
}
