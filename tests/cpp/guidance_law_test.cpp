// Guidance laws from outside the loop (docs/own_law.md): the paper's law written on the
// observation (ConsensusLaw) flies the built-in run; what the observation holds on the ideal
// network; a law that throws leaves the run at t_k.
#include "uavform/guidance_law.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "formation_test_support.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {
ScenarioSpec noisy(SimPlant plant) {
  ScenarioSpec s = test::four_uav_formation(plant);
  s.noise.position_std = 1.0;
  s.noise.velocity_std = 0.1;
  s.duration = 10.0;
  s.record_every = 5;
  return s;
}

double largest_difference(const SimulationOutput& a, const SimulationOutput& b) {
  EXPECT_EQ(a.records, b.records);
  return (a.position - b.position).cwiseAbs().maxCoeff();
}

SimulationOutput flown(const ScenarioSpec& s, std::shared_ptr<GuidanceLaw> law) {
  Simulation sim(s, 3);
  sim.set_guidance(std::move(law));
  sim.run();
  return sim.take_result();
}

// Counts its calls and commands nothing.
struct Idle final : GuidanceLaw {
  int calls = 0;
  void command(const GuidanceObservation& o, Eigen::Ref<Eigen::Matrix3Xd> a) override {
    ++calls;
    EXPECT_EQ(a.cols(), o.n);
    a.setZero();
  }
};

struct Failing final : GuidanceLaw {
  void command(const GuidanceObservation& o, Eigen::Ref<Eigen::Matrix3Xd>) override {
    if (o.step == 7) throw std::runtime_error("no command at step 7");
  }
};
}  // namespace

TEST(GuidanceLaw, ConsensusLawFliesTheBuiltInRun) {
  for (SimPlant plant : {SimPlant::kLinear, SimPlant::kNonlinear, SimPlant::kPointMass}) {
    ScenarioSpec s = noisy(plant);
    const SimulationOutput built_in = simulate(s, 3);
    EXPECT_LE(largest_difference(flown(s, std::make_shared<ConsensusLaw>()), built_in), 1e-6);
    // Behind a delayed, periodic, lossy radio that holds the last data.
    s.comm.delay = 4 * s.dt;
    s.comm.period = 2 * s.dt;
    s.comm.loss = 0.3;
    const SimulationOutput radio = simulate(s, 3);
    EXPECT_LE(largest_difference(flown(s, std::make_shared<ConsensusLaw>()), radio), 1e-6);
    EXPECT_GT(largest_difference(radio, built_in), 1e-3);  // the radio changed the run
  }
}

TEST(GuidanceLaw, TheIdealNetworksObservationIsTheSendersBroadcast) {
  const ScenarioSpec s = noisy(SimPlant::kLinear);
  Simulation sim(s, 3);
  sim.step(11);
  const GuidanceObservation& o = sim.observation();
  EXPECT_EQ(o.step, 11);
  EXPECT_DOUBLE_EQ(o.time, 11 * s.dt);
  EXPECT_EQ(o.gamma, s.gamma);
  ASSERT_EQ(o.indptr.size(), 5u);
  ASSERT_EQ(o.indices.size(), 5u);  // the five links of the test graph
  for (int i = 0; i < o.n; ++i) {
    EXPECT_EQ(o.offsets.col(i), s.offsets.col(i));
    EXPECT_TRUE(o.alive[static_cast<std::size_t>(i)]);
    for (int l = o.indptr[i]; l < o.indptr[i + 1]; ++l) {
      const int j = o.indices[static_cast<std::size_t>(l)];
      EXPECT_TRUE(o.active[static_cast<std::size_t>(l)]);
      EXPECT_EQ(o.age[l], 0.0);
      EXPECT_LE((o.received_position.col(l) - o.position.col(j)).norm(), 1e-9);
      EXPECT_EQ(o.received_velocity.col(l), o.velocity.col(j));
      EXPECT_EQ(o.received_offsets.col(l), s.offsets.col(j));
    }
  }
  // The measured state, noise included: not the truth.
  EXPECT_GT((o.position - sim.state().position).norm(), 0.1);
}

TEST(GuidanceLaw, ALawIsAskedOncePerStepAndAThrowLeavesTheRunAtTk) {
  const ScenarioSpec s = noisy(SimPlant::kLinear);
  auto idle = std::make_shared<Idle>();
  Simulation sim(s, 3);
  sim.set_guidance(idle);
  sim.step(20);
  EXPECT_EQ(idle->calls, 20);
  Simulation failing(s, 3);
  failing.set_guidance(std::make_shared<Failing>());
  EXPECT_THROW(failing.step(10), std::runtime_error);
  EXPECT_EQ(failing.steps_done(), 7);
  EXPECT_EQ(failing.output().records, 2);  // records 0 and 5
  failing.set_guidance(nullptr);           // the built-in law flies on
  failing.run();
  EXPECT_TRUE(failing.finished());
}
