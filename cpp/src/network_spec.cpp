// Validation of the [comm] and [[events]] sections (docs/network.md). Each failure names
// the key path as a scenario TOML file spells it: "comm.links[2].delay", "events[3].uav".
// Also what makes a radio other than the ideal network (network.hpp), in the same paths.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "network.hpp"
#include "spec_checks.hpp"

namespace uavform::spec_checks {
namespace {

std::string at(const std::string& path, std::size_t k) {
  return path + "[" + std::to_string(k) + "]";
}

void require_probability(double v, const std::string& path) {
  require_finite(v, path);
  if (!(v >= 0.0 && v <= 1.0)) bad(path, num(v) + " must be in [0, 1]");
}

// > 0, +inf allowed (a range or an age without limit).
void require_positive_or_inf(double v, const std::string& path) {
  if (!(v > 0.0)) bad(path, num(v) + " must be > 0 (inf: no limit)");
}

// The link sender -> receiver is an edge of the topology: the receiver hears the sender.
bool is_edge(const Topology& t, int sender, int receiver) {
  const int n = t.n();
  if (sender < 0 || sender >= n || receiver < 0 || receiver >= n) return false;
  const auto nb = t.neighbours(receiver);
  return std::binary_search(nb.begin(), nb.end(), sender);
}

void require_edge(const Topology& t, int sender, int receiver, const std::string& path) {
  if (!is_edge(t, sender, receiver)) {
    bad(path, "[" + std::to_string(sender) + ", " + std::to_string(receiver) +
                  "] is not an edge of the topology (edge [j, i]: UAV i hears UAV j)");
  }
}

// comm.period: 0 (every control step) or a positive multiple of dt, with the tolerance
// the duration has.
void validate_period(double period, double dt) {
  const std::string path = "comm.period";
  require_non_negative(period, path);
  if (period == 0.0 || !(dt > 0.0)) return;
  const double steps = period / dt;
  const double whole = std::round(steps);
  if (whole < 1.0 || std::abs(steps - whole) > 1e-6 * std::max(1.0, steps)) {
    bad(path, num(period) + " must be 0 (every step) or a positive multiple of dt = " + num(dt));
  }
}

// The delay buffers hold every message in flight, ⌈(delay + jitter)/dt⌉ / P + 2 per link
// (docs/network.md, "Memory"): buffers no machine holds (over 2^28 entries, 4 GiB) are
// refused at the delay that asks for them.
void validate_buffers(const ScenarioSpec& s) {
  const CommSpec& c = s.comm;
  double d_max = c.delay;
  std::string path = "comm.delay";
  for (std::size_t k = 0; k < c.links.size(); ++k) {
    if (c.links[k].delay && *c.links[k].delay > d_max) {
      d_max = *c.links[k].delay;
      path = at("comm.links", k) + ".delay";
    }
  }
  const double per_period = c.period > 0.0 ? std::round(c.period / s.dt) : 1.0;
  const double entries = std::ceil((d_max + c.jitter) / s.dt) / per_period + 2.0;
  const double links = std::max(1.0, static_cast<double>(s.topology.edge_count()));
  if (!(entries * links <= 0x1p28)) {
    bad(path, num(d_max) + " s (with jitter " + num(c.jitter) + " s) keeps " + num(entries) +
                  " messages in flight on each of " + num(links) +
                  " links, more than the 2^28 the delay buffers may hold");
  }
}

// The fields that set when messages arrive and how many are lost in a row (also those of
// effective_max_age).
void validate_timing(const CommSpec& c, double dt) {
  validate_period(c.period, dt);
  require_non_negative(c.delay, "comm.delay");
  require_non_negative(c.jitter, "comm.jitter");
  require_probability(c.loss, "comm.loss");
  require_probability(c.p_good_to_bad, "comm.p_good_to_bad");
  require_probability(c.p_bad_to_good, "comm.p_bad_to_good");
  require_probability(c.loss_bad, "comm.loss_bad");
  if (c.loss_model == LossModel::kGilbertElliott && !(c.p_bad_to_good > 0.0)) {
    bad("comm.p_bad_to_good",
        "must be > 0 with loss_model = gilbert_elliott (else the chain "
        "never leaves the bad state)");
  }
  for (std::size_t k = 0; k < c.links.size(); ++k) {
    const LinkOverride& l = c.links[k];
    const std::string w = at("comm.links", k) + ".";
    if (l.delay) require_non_negative(*l.delay, w + "delay");
    if (l.loss) require_probability(*l.loss, w + "loss");
  }
}

void validate_comm(const ScenarioSpec& s) {
  const CommSpec& c = s.comm;
  validate_timing(c, s.dt);
  require_positive_or_inf(c.range, "comm.range");
  if (c.max_age) require_positive_or_inf(*c.max_age, "comm.max_age");
  std::vector<std::pair<int, int>> seen;
  seen.reserve(c.links.size());
  for (std::size_t k = 0; k < c.links.size(); ++k) {
    const LinkOverride& l = c.links[k];
    const std::string w = at("comm.links", k) + ".";
    require_edge(s.topology, l.sender, l.receiver, w + "edge");
    const std::pair<int, int> e{l.sender, l.receiver};
    if (std::find(seen.begin(), seen.end(), e) != seen.end()) {
      bad(w + "edge", "[" + std::to_string(l.sender) + ", " + std::to_string(l.receiver) +
                          "] is overridden twice");
    }
    seen.push_back(e);
  }
  validate_buffers(s);
}

void validate_events(const ScenarioSpec& s, int n) {
  std::vector<char> lost(static_cast<std::size_t>(std::max(n, 0)), 0);
  double previous = 0.0;
  for (std::size_t k = 0; k < s.events.size(); ++k) {
    const EventSpec& e = s.events[k];
    const std::string w = at("events", k) + ".";
    require_non_negative(e.time, w + "time");
    if (k > 0 && e.time < previous) {
      bad(w + "time", num(e.time) + " s is before the previous event's " + num(previous) +
                          " s (events are listed in time order)");
    }
    previous = e.time;
    switch (e.kind) {
      case EventKind::kLinkDown:
      case EventKind::kLinkUp:
        if (e.edges.empty()) bad(w + "edges", "must list at least one edge [j, i]");
        for (std::size_t q = 0; q < e.edges.size(); ++q) {
          require_edge(s.topology, e.edges[q].first, e.edges[q].second, at(w + "edges", q));
        }
        break;
      case EventKind::kUavLost:
        if (e.uav < 0 || e.uav >= n) {
          bad(w + "uav", std::to_string(e.uav) + " must be in [0, " + std::to_string(n) + ")");
        }
        if (lost[e.uav]) bad(w + "uav", "UAV " + std::to_string(e.uav) + " is lost twice");
        lost[e.uav] = 1;
        if (std::find(lost.begin(), lost.end(), 0) == lost.end()) {
          bad(w + "uav", "loses the last UAV of the formation: a formation needs one");
        }
        break;
      case EventKind::kSetOffsets:
        if (e.offsets.cols() != n) {
          bad(w + "offsets", "expected " + std::to_string(n) + " rows (one per UAV), got " +
                                 std::to_string(e.offsets.cols()));
        }
        require_rows(e.offsets, w + "offsets");
        require_non_negative(e.transition, w + "transition");
        if (e.transition > 0.0 && e.transition < s.dt) {
          bad(w + "transition", num(e.transition) + " s is shorter than a step (dt = " + num(s.dt) +
                                    " s): 0 for a jump, or at least dt");
        }
        break;
      case EventKind::kSetGamma:
        require_finite(e.gamma, w + "gamma");
        break;
    }
  }
}

}  // namespace

void validate_network(const ScenarioSpec& s, int n) {
  validate_comm(s);
  validate_events(s, n);
}

}  // namespace uavform::spec_checks

namespace uavform::loop {

std::optional<RadioSetting> non_ideal_radio(const CommSpec& c, double dt) {
  using spec_checks::num;
  // A period rounds to whole steps: one of 1.5 dt or more sends less often than every step.
  if (c.period > 0.0 && !(c.period / dt < 1.5)) {
    return RadioSetting{"comm.period", num(c.period) + " s"};
  }
  if (c.delay > 0.0) return RadioSetting{"comm.delay", num(c.delay) + " s"};
  if (c.jitter > 0.0) return RadioSetting{"comm.jitter", num(c.jitter) + " s"};
  if (c.loss > 0.0) return RadioSetting{"comm.loss", num(c.loss)};
  if (c.loss_model == LossModel::kGilbertElliott) {
    return RadioSetting{"comm.loss_model", "'gilbert_elliott'"};
  }
  if (std::isfinite(c.range)) return RadioSetting{"comm.range", num(c.range) + " m"};
  // An automatic max_age forgets only what the radio above makes silent: on the ideal network
  // nothing. A finite one set by hand is a radio setting.
  if (c.max_age && std::isfinite(*c.max_age)) {
    return RadioSetting{"comm.max_age", num(*c.max_age) + " s"};
  }
  if (!c.links.empty()) return RadioSetting{"comm.links", "a per-link override"};
  return std::nullopt;
}

}  // namespace uavform::loop

namespace uavform {
namespace {

// [s] The automatic max_age is never shorter: a neighbour out of range for a few seconds (a
// formation converging through its range) is bridged, while a lost one followed that long
// moves the formation little against its own time scale (docs/network.md, "Forgetting a
// silent neighbour").
constexpr double kMaxAgeFloor = 5.0;

}  // namespace

double effective_max_age(const CommSpec& c, double dt) {
  using spec_checks::bad;
  using spec_checks::num;
  if (!(std::isfinite(dt) && dt > 0.0)) bad("dt", num(dt) + " must be finite and > 0");
  if (c.max_age) {
    if (!(*c.max_age > 0.0)) bad("comm.max_age", num(*c.max_age) + " must be > 0 (inf: no limit)");
    return *c.max_age;
  }
  spec_checks::validate_timing(c, dt);
  // D: the steps from a broadcast to its delivery at the largest delay and jitter, the first
  // step at or after the arrival (network.cpp's rule).
  double d_max = c.delay;
  for (const LinkOverride& l : c.links) {
    if (l.delay) d_max = std::max(d_max, *l.delay);
  }
  const double arrival = std::max(0.0, std::ceil((d_max + c.jitter) / dt - 1e-9));
  const double period = c.period > 0.0 ? std::max(1.0, std::round(c.period / dt)) : 1.0;
  // q: the chance that the message after a lost one is lost too. Given a loss the
  // Gilbert–Elliott chain is bad; the next message is lost if it stays bad and loses it.
  // A link that loses every message never holds one: its age never matters.
  double q = 0.0;
  if (c.loss_model == LossModel::kGilbertElliott) {
    q = (1.0 - c.p_bad_to_good) * c.loss_bad;
  } else {
    if (c.loss < 1.0) q = c.loss;
    for (const LinkOverride& l : c.links) {
      if (l.loss && *l.loss < 1.0) q = std::max(q, *l.loss);
    }
  }
  double run = 0.0;  // m: losses in a row allowed for
  if (q > 0.0) {
    const double lq = std::log(q);
    if (!(lq < 0.0)) return std::numeric_limits<double>::infinity();
    run = std::ceil(std::log(kMaxAgeMissProbability) / lq);
  }
  // The newest message of a working link is at most D + (m + 1) P − 1 steps old: the one of
  // the last broadcast at least D steps ago got through unless it and the m before it were
  // lost (with jitter a later one only makes it younger). One step of margin on top.
  return std::max(kMaxAgeFloor, (arrival + (run + 1.0) * period) * dt);
}

namespace {

// The flying UAVs that hear none of `sources` (all flying), sorted.
std::vector<int> not_reached(const Topology& g, const std::vector<char>& flying,
                             const std::vector<int>& sources) {
  const std::vector<int> reach = g.reached_from(sources);
  std::vector<char> in(flying.size(), 0);
  for (const int i : reach) in[i] = 1;
  std::vector<int> cut;
  for (std::size_t i = 0; i < flying.size(); ++i) {
    if (flying[i] && !in[i]) cut.push_back(static_cast<int>(i));
  }
  return cut;
}

}  // namespace

std::vector<EventCut> cut_off_after_events(const Topology& topology,
                                           const std::vector<EventSpec>& events,
                                           const std::vector<int>& pinned) {
  const int n = topology.n();
  std::vector<Edge> edges = topology.edges();
  std::vector<std::pair<int, int>> pairs;  // (sender, receiver), sorted, to find an edge
  for (const Edge& e : edges) pairs.emplace_back(e.from, e.to);
  std::vector<std::size_t> order(edges.size());
  for (std::size_t q = 0; q < order.size(); ++q) order[q] = q;
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return pairs[a] < pairs[b]; });
  auto find = [&](const std::pair<int, int>& p) -> std::ptrdiff_t {
    auto it = std::lower_bound(order.begin(), order.end(), p,
                               [&](std::size_t q, const auto& x) { return pairs[q] < x; });
    return (it != order.end() && pairs[*it] == p) ? static_cast<std::ptrdiff_t>(*it) : -1;
  };
  const std::vector<int> roots = topology.spanning_tree_roots();
  std::vector<char> up(edges.size(), 1), flying(static_cast<std::size_t>(n), 1);
  std::vector<EventCut> out;
  std::vector<int> previous;
  for (std::size_t k = 0; k < events.size(); ++k) {
    const EventSpec& e = events[k];
    if (e.kind == EventKind::kLinkDown || e.kind == EventKind::kLinkUp) {
      for (const auto& p : e.edges) {
        const std::ptrdiff_t q = find(p);
        if (q >= 0) up[q] = e.kind == EventKind::kLinkUp;
      }
    } else if (e.kind == EventKind::kUavLost && e.uav >= 0 && e.uav < n) {
      flying[e.uav] = 0;
    } else {
      continue;
    }
    // The graph left: lost UAVs stay as isolated vertices, so indices need no mapping.
    std::vector<Edge> left;
    for (std::size_t q = 0; q < edges.size(); ++q) {
      if (up[q] && flying[edges[q].from] && flying[edges[q].to]) {
        left.push_back({edges[q].from, edges[q].to, 1.0});
      }
    }
    const Topology g(n, left);
    std::vector<int> cut;
    if (!pinned.empty()) {
      std::vector<int> sources;
      for (const int p : pinned) {
        if (p >= 0 && p < n && flying[p]) sources.push_back(p);
      }
      cut = not_reached(g, flying, sources);
    } else {
      // A spanning tree of the flying UAVs: exactly one source component holds flying UAVs
      // (each lost UAV is a source component of its own).
      int sources = 0;
      for (const std::vector<int>& c : g.source_components()) sources += flying[c[0]] ? 1 : 0;
      if (sources > 1) {
        std::vector<int> from;
        for (const int r : roots) {
          if (flying[r]) from.push_back(r);
        }
        if (from.empty()) {
          for (int i = 0; i < n; ++i) {
            if (flying[i]) from.push_back(i);
          }
        }
        // One walk per strongly connected component among the candidates: its members
        // reach the same UAVs.
        const Topology::Components comp = g.strong_components();
        std::vector<char> walked(static_cast<std::size_t>(comp.count), 0);
        bool first = true;
        for (const int u : from) {
          if (walked[comp.of[u]]) continue;
          walked[comp.of[u]] = 1;
          std::vector<int> c = not_reached(g, flying, {u});
          if (first || c.size() < cut.size()) cut = std::move(c);
          first = false;
        }
      }
    }
    if (!cut.empty() && cut != previous) out.push_back({static_cast<int>(k), cut});
    previous = std::move(cut);
  }
  return out;
}

}  // namespace uavform
