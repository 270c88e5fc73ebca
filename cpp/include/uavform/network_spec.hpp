// The radio between the UAVs and the scheduled events of a mission (docs/network.md):
// message period, delay, jitter, loss, range, what a receiver does with old data, and
// events that take links or UAVs away, change the formation's shape or its gain. All off
// by default (an ideal network: every message arrives at once).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "uavform/topology.hpp"

namespace uavform {

enum class LossModel { kBernoulli, kGilbertElliott };
enum class OnLoss { kHold, kDrop };
enum class Placement { kTransmitted, kAll };

// Per-link override of the delay and loss of the link sender → receiver.
struct LinkOverride {
  int sender = -1, receiver = -1;  // TOML: edge = [sender, receiver] as topology.edges
  std::optional<double> delay, loss;
};

struct CommSpec {
  double period = 0.0;  // [s]; 0: every control step (dt)
  double delay = 0.0;   // [s]
  double jitter = 0.0;  // [s], uniform in [0, jitter] added to the delay
  double loss = 0.0;    // Bernoulli loss probability per message
  LossModel loss_model = LossModel::kBernoulli;
  double p_good_to_bad = 0.0, p_bad_to_good = 1.0, loss_bad = 1.0;  // Gilbert–Elliott
  double range = std::numeric_limits<double>::infinity();           // [m], at send time
  OnLoss on_loss = OnLoss::kHold;
  // [s] a link whose newest message is older is left out; +inf: never; nullopt: automatic,
  // effective_max_age below.
  std::optional<double> max_age;
  bool extrapolate = true;
  Placement placement = Placement::kTransmitted;
  std::vector<LinkOverride> links;
};

// The probability per message, for a link that works, that the automatic max_age forgets it:
// the chance of a run of lost messages longer than the one effective_max_age allows for.
inline constexpr double kMaxAgeMissProbability = 1e-9;

// The age [s] beyond which a receiver forgets a link (docs/network.md, "Forgetting a silent
// neighbour"): comm.max_age when it is set; when it is automatic, the largest age the newest
// message of a working link reaches, one step of margin included, and never below 5 s (a
// neighbour briefly out of range is bridged; a lost one followed that long moves the formation
// little),
//   max(5 s, (D + (m + 1) P) dt),   D = ⌈(d_max + jitter)/dt⌉, P = period/dt (1 for every step),
// m the run of consecutive losses a link exceeds with probability below
// kMaxAgeMissProbability per message: m = ⌈ln ε / ln q⌉, q the probability that the message
// after a lost one is lost too (Bernoulli: the largest link loss below 1; Gilbert–Elliott:
// (1 − p_bad_to_good)·loss_bad), 0 without loss. dt the control step (> 0). The comm fields
// used are checked (std::invalid_argument naming the key path, e.g. "comm.delay").
double effective_max_age(const CommSpec& c, double dt);

enum class EventKind { kLinkDown, kLinkUp, kUavLost, kSetOffsets, kSetGamma };

struct EventSpec {
  double time = 0.0;  // [s]; applied at the first control step at or after it
  EventKind kind = EventKind::kLinkDown;
  std::vector<std::pair<int, int>> edges;  // link_down / link_up: (sender, receiver)
  int uav = -1;                            // uav_lost
  Eigen::Matrix3Xd offsets;                // set_offsets: 3 x n
  double transition = 0.0;                 // set_offsets [s]
  double gamma = 0.0;                      // set_gamma
};

// An event after which the UAVs still in the formation have no directed spanning tree
// (docs/network.md, "Events"): its index in the list and the UAVs it cuts off, sorted.
struct EventCut {
  int event = -1;
  std::vector<int> uavs;
};

// Replays the link and UAV events on the topology and reports each change of the UAVs cut
// off. Without a leader (`pinned` empty) the root is the one of the original graph's
// spanning-tree roots still flying that reaches the most UAVs (the lowest such UAV on a
// tie; when all roots are lost, the flying UAV that reaches the most), so that a graph
// without a spanning tree always has UAVs cut off, even when its surviving roots reach
// everyone only together. With a virtual leader pinned into the UAVs `pinned`, cut off are
// the flying UAVs that hear none of the pinned UAVs still flying. Events are those
// validate_spec accepts (edges of the topology, UAVs in range).
std::vector<EventCut> cut_off_after_events(const Topology& topology,
                                           const std::vector<EventSpec>& events,
                                           const std::vector<int>& pinned);

}  // namespace uavform
