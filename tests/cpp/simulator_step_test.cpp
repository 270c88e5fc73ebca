// The step API (docs/architecture.md): stepping k at a time gives the arrays of simulate()
// bit for bit, the state read between steps is what the record phase writes, stepping past
// the end does nothing, a reset workspace runs like a fresh one, and the output budget and
// the step count are refused before anything is allocated.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "formation_test_support.hpp"
#include "uavform/simulation.hpp"

using namespace uavform;

namespace {
ScenarioSpec formation(SimPlant plant, SyncMode sync, FormationFrame frame) {
  ScenarioSpec s = test::four_uav_formation(plant);
  s.frame = frame;
  s.noise.position_std = 1.0;
  s.noise.velocity_std = 0.1;
  s.sync.mode = sync;
  s.sync.K3 = 0.5;
  s.sync.K4 = 0.05;
  s.duration = 12.0;
  s.record_every = 3;
  return s;
}

void expect_same(const SimulationOutput& a, const SimulationOutput& b) {
  ASSERT_EQ(a.records, b.records);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.cross_coupled, b.cross_coupled);
  EXPECT_EQ(a.airspeed, b.airspeed);
  EXPECT_EQ(a.flight_path_angle, b.flight_path_angle);
  EXPECT_EQ(a.course, b.course);
  EXPECT_EQ(a.pitch, b.pitch);
  EXPECT_EQ(a.heading, b.heading);
  EXPECT_EQ(a.bank, b.bank);
  EXPECT_EQ(a.slot_error, b.slot_error);
  EXPECT_EQ(a.formation_error, b.formation_error);
  EXPECT_EQ(a.diverged, b.diverged);
  EXPECT_EQ(a.settling_time, b.settling_time);
  EXPECT_EQ(a.steady_state_error, b.steady_state_error);
}

const std::vector<ScenarioSpec>& cases() {
  static const std::vector<ScenarioSpec> c = {
      formation(SimPlant::kLinear, SyncMode::kEstimator, FormationFrame::kGround),
      formation(SimPlant::kLinear, SyncMode::kAcceleration, FormationFrame::kVelocity),
      formation(SimPlant::kNonlinear, SyncMode::kOff, FormationFrame::kGround),
      formation(SimPlant::kPointMass, SyncMode::kEstimator, FormationFrame::kVelocity),
  };
  return c;
}
}  // namespace

TEST(SimulationStep, SteppingKAtATimeIsSimulateBitForBit) {
  for (const ScenarioSpec& s : cases()) {
    const SimulationOutput whole = simulate(s, 5, 2);
    for (const std::vector<std::int64_t>& ks :
         {std::vector<std::int64_t>{1}, {7}, {1000}, {1, 7, 0, 250, 3, 1000}}) {
      Simulation sim(s, 5, 2);
      std::size_t q = 0;
      while (sim.step(ks[q % ks.size()])) ++q;
      EXPECT_TRUE(sim.finished());
      if (!whole.diverged) {
        EXPECT_EQ(sim.steps_done(), sim.total_steps());
      }
      expect_same(sim.result(), whole);
      expect_same(sim.take_result(), whole);
    }
  }
}

TEST(SimulationStep, StateIsWhatTheRecordPhaseWrites) {
  for (const ScenarioSpec& s : cases()) {
    const SimulationOutput whole = simulate(s, 1);
    Simulation sim(s, 1);
    for (;;) {
      const std::int64_t k = sim.steps_done();
      if (k % s.record_every == 0) {
        const Eigen::Index r = k / s.record_every;
        const FleetState st = sim.state();
        EXPECT_EQ(whole.time[r], sim.time());
        for (int i = 0; i < 4; ++i) {
          for (int a = 0; a < 3; ++a) EXPECT_EQ(st.position(a, i), whole.position(r, 3 * i + a));
          EXPECT_EQ(st.airspeed[i], whole.airspeed(r, i));
          EXPECT_EQ(st.flight_path_angle[i], whole.flight_path_angle(r, i));
          EXPECT_EQ(st.course[i], whole.course(r, i));
          EXPECT_EQ(st.pitch[i], whole.pitch(r, i));
          EXPECT_EQ(st.heading[i], whole.heading(r, i));
          EXPECT_EQ(st.bank[i], whole.bank(r, i));
        }
        // The velocity is the one the airspeed and flight-path angle describe.
        EXPECT_NEAR(st.velocity.col(0).norm(), st.airspeed[0],
                    s.plant == SimPlant::kNonlinear ? 1.0 : 1e-9);
        // The partial result holds exactly the rows recorded so far.
        const SimulationOutput part = sim.result();
        ASSERT_EQ(part.records, r + 1);
        EXPECT_EQ(part.position, whole.position.topRows(r + 1));
      }
      if (sim.finished()) break;
      sim.step();
    }
  }
}

TEST(SimulationStep, SteppingAfterTheEndIsANoOp) {
  const ScenarioSpec s = cases()[0];
  Simulation sim(s, 0);
  sim.run();
  const double t = sim.time();
  EXPECT_DOUBLE_EQ(t, s.duration);
  EXPECT_FALSE(sim.step());
  EXPECT_FALSE(sim.step(1000));
  EXPECT_EQ(sim.time(), t);
  EXPECT_EQ(sim.steps_done(), sim.total_steps());
  EXPECT_THROW(sim.step(-1), std::invalid_argument);
}

TEST(SimulationStep, ResetWorkspaceRunsLikeAFreshOne) {
  const ScenarioSpec& a = cases()[0];
  ScenarioSpec b = cases()[2];
  b.duration = 30.0;  // larger buffers: the workspace grows
  const auto ma = make_simulation_model(a), mb = make_simulation_model(b);
  Simulation sim(mb, 9, 4);
  sim.run();
  using Case = std::pair<std::shared_ptr<const SimulationModel>, const ScenarioSpec*>;
  for (const Case& c : {Case{ma, &a}, Case{mb, &b}, Case{ma, &a}}) {
    sim.reset(c.first, 3, 7);
    sim.run();
    expect_same(sim.result(), simulate(*c.second, 3, 7));
  }
}

TEST(SimulationStep, DivergenceStopsTheSteps) {
  ScenarioSpec s = cases()[0];
  s.gamma = -6.0;
  s.duration = 200.0;
  const SimulationOutput whole = simulate(s, 0);
  ASSERT_TRUE(whole.diverged);
  Simulation sim(s, 0);
  while (sim.step(13)) {
  }
  EXPECT_TRUE(sim.finished());
  EXPECT_LT(sim.steps_done(), sim.total_steps());
  expect_same(sim.result(), whole);
  EXPECT_EQ(sim.result().diverged_at, whole.diverged_at);
  EXPECT_EQ(sim.result().reason, whole.reason);
}

// The budget counts the series of the features that are on (wind and ground speed: 4 per
// UAV; message ages and, with events, the UAVs in the formation: 1 each), and so does the
// stride it names.
TEST(SimulationStep, TheOutputBudgetCountsTheSeriesOfTheFeaturesOn) {
  ScenarioSpec s = cases()[0];
  s.record_every = 1;
  s.duration = 2e6;
  s.wind.steady = Eigen::Vector3d(3.0, 0.0, 0.0);
  s.comm.delay = 0.1;
  EventSpec e;
  e.time = 1.0;
  e.kind = EventKind::kSetGamma;
  e.gamma = s.gamma;
  s.events = {e};
  const std::uint64_t need = output_bytes(s);
  EXPECT_EQ(need, (100000000ull + 1) * 8 * (5 + 13 * 4 + 4 * 4 + 4 + 4));
  const std::uint64_t limit = 1ull << 30;
  try {
    Simulation sim(s, 0, 0, limit);
    FAIL() << "no exception";
  } catch (const OutputTooLarge& err) {
    EXPECT_EQ(err.bytes_needed(), need);
    s.record_every = static_cast<int>(err.record_every_fit());
    EXPECT_LE(output_bytes(s), limit);
    s.record_every -= 1;
    EXPECT_GT(output_bytes(s), limit);
  }
}

TEST(SimulationStep, OutputBeyondTheLimitIsRefusedWithAFittingStride) {
  ScenarioSpec s = cases()[0];
  s.record_every = 1;
  s.duration = 2e6;  // 1e8 steps: 1e8 records of 57 doubles, 46 GB
  const std::uint64_t need = output_bytes(s);
  EXPECT_EQ(need, (100000000ull + 1) * 8 * (5 + 13 * 4));
  const std::uint64_t limit = 1ull << 30;
  try {
    Simulation sim(s, 0, 0, limit);
    FAIL() << "no exception";
  } catch (const OutputTooLarge& e) {
    EXPECT_EQ(e.path(), "record_every");
    EXPECT_EQ(e.bytes_needed(), need);
    EXPECT_EQ(e.limit(), limit);
    const std::string what = e.what();
    EXPECT_NE(what.find(std::to_string(need)), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(limit)), std::string::npos) << what;
    EXPECT_NE(what.find("record_every = " + std::to_string(e.record_every_fit())),
              std::string::npos);
    // The stride named fits, one less does not.
    s.record_every = static_cast<int>(e.record_every_fit());
    EXPECT_LE(output_bytes(s), limit);
    s.record_every -= 1;
    EXPECT_GT(output_bytes(s), limit);
  }
  EXPECT_THROW(simulate(s, 0, 0, 1000), OutputTooLarge);
  s.duration = 1e308;
  try {
    Simulation sim(s, 0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("duration: ", 0), 0u) << e.what();
  }
}

// Streamed output: the chunks handed to the sink, followed by the rows left at the end, are
// the in-memory run's per-UAV series row for row; the fleet's series and the metrics are the
// whole run's; a reset streamed workspace streams the next run the same way.
TEST(SimulationStep, StreamedChunksAreTheInMemoryRun) {
  for (const ScenarioSpec& s : cases()) {
    const SimulationOutput whole = simulate(s, 5);
    for (const Eigen::Index chunk : {Eigen::Index{1}, Eigen::Index{4}, whole.records}) {
      SimulationOutput::Series position(whole.records, whole.position.cols());
      SimulationOutput::Series slot(whole.records, whole.slot_error.cols());
      int calls = 0;
      Eigen::Index next = 0;  // the first record not yet seen
      auto keep = [&](const SimulationOutput& o) {
        ++calls;
        ASSERT_EQ(o.first, next);
        const Eigen::Index rows = o.records - o.first;
        ASSERT_LE(rows, chunk);
        ASSERT_LE(o.position.rows(), chunk);  // the buffers hold one chunk
        position.middleRows(o.first, rows) = o.position.topRows(rows);
        slot.middleRows(o.first, rows) = o.slot_error.topRows(rows);
        next = o.records;
      };
      auto model = make_simulation_model(s);
      Simulation sim(model, 5, 0, std::nullopt, 1, OutputStream{chunk, keep});
      for (int pass = 0; pass < 2; ++pass) {  // a fresh workspace, then the same one reset
        calls = 0;
        next = 0;
        sim.run();
        SimulationOutput tail = sim.take_result();
        keep(tail);
        EXPECT_EQ(calls, (whole.records + chunk - 1) / chunk);
        EXPECT_EQ(position, whole.position);
        EXPECT_EQ(slot, whole.slot_error);
        EXPECT_EQ(tail.time, whole.time);
        EXPECT_EQ(tail.formation_error, whole.formation_error);
        EXPECT_EQ(tail.settling_time, whole.settling_time);
        EXPECT_EQ(tail.steady_state_error, whole.steady_state_error);
        sim.reset(model, 5);
      }
    }
  }
}

TEST(SimulationStep, AStreamNeedsRecordsAndASink) {
  auto model = make_simulation_model(cases()[0]);
  EXPECT_THROW(Simulation(model, 0, 0, std::nullopt, 1, OutputStream{0, [](auto&) {}}),
               std::invalid_argument);
  EXPECT_THROW(Simulation(model, 0, 0, std::nullopt, 1, OutputStream{3, {}}),
               std::invalid_argument);
}

TEST(SimulationStep, ASinkThatThrowsEndsTheRun) {
  auto model = make_simulation_model(cases()[0]);
  int calls = 0;
  Simulation sim(model, 5, 0, std::nullopt, 1,
                 OutputStream{4, [&](const SimulationOutput&) {
                                if (++calls == 2) throw std::runtime_error("disk full");
                              }});
  EXPECT_THROW(sim.run(), std::runtime_error);
  EXPECT_TRUE(sim.finished());
  const Eigen::Index records = sim.output().records, first = sim.output().first;
  EXPECT_EQ(records - first, 4);  // the chunk the sink refused, still in place
  EXPECT_FALSE(sim.step(10));     // nothing more is flown or recorded
  EXPECT_EQ(sim.output().records, records);
  EXPECT_EQ(calls, 2);
}
