// The radio between the UAVs and the scheduled events of a run (docs/network.md): what the
// network phase does when the network is not ideal or events are scheduled. Private to the
// library. The model half (NetworkModel) lives in SimulationModel, the run half (NetworkWork)
// in SimulationWorkspace; the phases of simulation_phases.cpp call the functions below.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "uavform/guidance.hpp"
#include "uavform/network_spec.hpp"
#include "uavform/noise.hpp"
#include "uavform/simulation.hpp"

namespace uavform {

struct ScenarioSpec;
struct SimulationModel;
struct SimulationWorkspace;

namespace loop {

// What the whole run shares: the per-link parameters and the event schedule in steps.
struct NetworkModel {
  bool on = false;     // radio or events: the ideal network's path is not taken
  bool radio = false;  // a non-ideal radio
  // A schedule of events, or slots that move with the leader (formation.frame = "leader"):
  // the slots and the UAVs in the formation may change during the run.
  bool events = false;
  std::int64_t period_steps = 1;
  bool jitter = false;  // arrivals can overtake each other on a link
  bool gilbert_elliott = false;
  bool drop = false, extrapolate = true, placement_all = false;
  double jitter_s = 0.0, range2 = 0.0;
  std::int64_t max_age_steps = 0;  // older than this many steps: left out
  double p_gb = 0.0, p_bg = 1.0, loss_bad = 1.0;
  // Per link (CSR order), overrides applied, together (32 bytes) so that one read fetches
  // them.
  struct Link {
    // Bernoulli loss as an integer test on the stream's 53 bits m: the uniform m·2⁻⁵³ is
    // below the loss probability exactly when m < ⌈loss·2⁵³⌉, so no conversion per message.
    std::uint64_t loss_below = 0;
    std::int64_t delay_steps = 0;  // without jitter
    int delay_phase = 0;           // delay_steps mod period_steps
    int delay_slots = 0;           // delay_steps / period_steps
    double delay = 0.0;            // [s]
  };
  std::vector<Link> link;
  bool uniform_links = true;  // no per-link overrides: every link has the same parameters
  bool range_on = false;
  int capacity = 1;  // ring slots per link: broadcasts of the last `capacity` periods
  std::vector<std::int64_t> event_step;  // per event: the step it applies at
};

NetworkModel make_network_model(const ScenarioSpec& s, const std::vector<int>& link_begin,
                                const std::vector<int>& link_sender);

// The first setting that makes the radio other than the ideal network (every message at
// once, never lost): its key path and value, as a scenario file writes them, or nullopt.
// The simulator takes the radio's path exactly when there is one.
struct RadioSetting {
  std::string path, value;
};
std::optional<RadioSetting> non_ideal_radio(const CommSpec& c, double dt);

// The time from which the metrics are taken: the end of the last set_offsets transition
// (0 without one).
double metrics_start(const ScenarioSpec& s);

// One message in flight: the send step and the arrival step; what it carries is the sender's
// broadcast of the send step, kept once per sender in NetworkWork::history.
struct Message {
  std::int64_t stamp = -1, arrival = 0;
};
// The newest message a receiver holds on a link and the step it was delivered at, one cache
// line.
struct alignas(64) Held {
  std::int64_t stamp = -1, fresh = -1;
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
};
// The receiver's own broadcast of the same instant (placement "all" only).
struct OwnState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
};

// What one link has done so far, together so that the radio's pass over the links writes one
// stream: messages sent, delivered and lost; steps it was used, and the sum and maximum of
// the ages of the data used [s]. SimulationOutput::links is made from it.
struct LinkTally {
  std::int64_t sent = 0, delivered = 0, lost = 0, uses = 0;
  double age_sum = 0.0, max_age = 0.0;
};

struct NetworkWork {
  // The messages of the last `capacity` broadcast periods, slot-major (entry
  // slot · links + l, the slot of send step k_s being (k_s / period) mod capacity), so that
  // one step writes and reads the links in order; stamp −1 marks a lost message. Beside it
  // the broadcasts of those periods, once per sender (entry slot · n + j). Per link: the
  // newest message received, the link's random stream and Gilbert–Elliott state, whether it
  // is up.
  std::vector<Message> ring;  // with jitter only
  // Without jitter a message's stamp and arrival follow from its slot, and the ring keeps
  // only whether it got through (1) or not (0): entry slot · links + l.
  std::vector<std::uint8_t> passed;
  std::vector<OwnState> history;
  std::vector<OwnState> own_held;  // beside held, placement "all" only
  std::vector<Held> held;
  std::vector<UniformStream> rng;
  std::vector<std::uint8_t> bad, up;
  // Per receiver, the links used this step compacted at [link_begin[i], link_begin[i] + used[i])
  // of SimulationWorkspace::received, with their weights and senders.
  std::vector<double> weight;
  std::vector<int> sender, used;
  std::vector<double> age_now;  // per UAV: mean age of the data used this step (NaN: none)
  // Events: the UAVs still in the formation, the current offsets and their rates.
  std::vector<std::uint8_t> active;
  // The offsets the phases read and their rates, in G (the ground and leader frames) or in
  // the formation axes (the velocity frame); the leader frame's blend of set_offsets, in the
  // leader's axes, is in `shape` and its rates, turned into `offsets` at every step.
  Eigen::Matrix3Xd offsets, sdot, sddot, from, to;
  Eigen::Matrix3Xd shape, shape_rate, shape_accel;
  // Per UAV: its own slot velocity and acceleration in G (its formation axes turned).
  Eigen::Matrix3Xd sdot_g, sddot_g;
  double t_from = 0.0, t_len = 0.0;
  bool moving = false;
  double gamma = 0.0;
  std::size_t next_event = 0;
  SimulationOutput::LinkStats stats;
  std::vector<LinkTally> tally;  // `sent` counted per link with events only, else:
  std::int64_t sends = 0;        // the broadcast steps so far
};

void allocate_network(const SimulationModel& m, SimulationWorkspace& w);
void start_network(const SimulationModel& m, std::uint64_t seed, std::uint64_t run,
                   SimulationWorkspace& w);
// Events due at this step (before the broadcasts: a lost UAV sends nothing from then on).
void apply_events(const SimulationModel& m, SimulationWorkspace& w);
// The radio: sends this step's broadcasts, delivers what has arrived, and compacts what
// each receiver uses into SimulationWorkspace::received.
void radio(const SimulationModel& m, SimulationWorkspace& w);
// The record phase's part: the mean slot position of the UAVs still in the formation, and
// row q (counted from out.first) of message_age and active with the links' statistics so far.
Eigen::Vector3d active_centre(const SimulationModel& m, const SimulationWorkspace& w);
void record_network(const SimulationModel& m, SimulationWorkspace& w, Eigen::Index q);
// The per-link statistics so far (mean ages from the sums), into the counts of `st`, whose
// links (sender, receiver, sizes) are those of the run's output.
void link_stats(const SimulationModel& m, const SimulationWorkspace& w,
                SimulationOutput::LinkStats& st);
// The same into the run's output.
void finish_link_stats(const SimulationModel& m, SimulationWorkspace& w);

}  // namespace loop
}  // namespace uavform
