// Shared helpers of the stability tests (stability_model_test.cpp, stability_test.cpp;
// docs/stability.md): the paper UAV's servo design, scenario specs for every supported
// combination, the paper topology, random graphs with a spanning tree and the matching
// distance between two spectra.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "uavform/stability.hpp"

namespace uavform::stability_test {

struct Design {
  AirframeParams p = paper_uav();
  TrimPoint t = trim(p, 38.0, 500.0);
  LinearModel lin = linearize(p, t);
  ServoGains g = design_servo_place(lin, default_poles_lon(), default_poles_lat());
};
inline const Design& design() {
  static const Design d;
  return d;
}

inline ScenarioSpec make_spec(const Topology& g, SimPlant plant, Conversion conv, SyncMode sync,
                              double gamma) {
  ScenarioSpec s;
  s.plant = plant;
  s.conversion = conv;
  s.gamma = gamma;
  s.topology = g;
  const int n = g.n();
  for (int i = 0; i < n; ++i) s.uavs.push_back(UavInit{{5.0 * i, 0.0, 500.0}, 38.0, 0.0, 0.0});
  s.offsets = Eigen::Matrix3Xd::Zero(3, n);
  if (plant != SimPlant::kPointMass) {
    const Design& d = design();
    s.servo.params = d.p;
    s.servo.trim = d.t;
    s.servo.gains = d.g;
    s.servo.saturation = false;
    s.linear = d.lin;
  }
  if (sync == SyncMode::kEstimator) s.sync = SyncSpec{sync, 0.2, 0.3, 0.25, 0.012};
  return s;
}

// The paper scenario's assumed topology (data/paper.toml): weight 0.02, roots U1–U3.
inline Topology paper_topology() {
  const double w = 0.02;
  return Topology(5, {{0, 1, w},
                      {0, 2, w},
                      {1, 0, w},
                      {2, 1, w},
                      {1, 2, w},
                      {1, 3, w},
                      {2, 4, w},
                      {4, 3, w},
                      {3, 4, w}});
}

// Random digraph with a directed spanning tree: node order[k] hears a random earlier node,
// plus random extra edges; weights uniform in [0.5, 1.5] times `scale`.
inline Topology random_tree_graph(int n, double p_extra, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    const int parent = order[std::uniform_int_distribution<int>(0, k - 1)(rng)];
    a(order[k], parent) = scale * (0.5 + u(rng));
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i != j && a(i, j) == 0.0 && u(rng) < p_extra) a(i, j) = scale * (0.5 + u(rng));
    }
  }
  return Topology::from_adjacency(a);
}

// Smallest t such that the two multisets can be matched pairwise within t (bottleneck
// matching: bisection over the sorted distances, augmenting-path bipartite matching).
inline double matched_distance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(a.size());
  Eigen::MatrixXd d(n, n);
  std::vector<double> all;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      d(i, j) = std::abs(a[i] - b[j]);
      all.push_back(d(i, j));
    }
  }
  std::sort(all.begin(), all.end());
  auto perfect = [&](double t) {
    std::vector<int> match(n, -1);
    std::vector<char> seen;
    std::function<bool(int)> augment = [&](int i) {
      for (int j = 0; j < n; ++j) {
        if (d(i, j) > t || seen[j]) continue;
        seen[j] = 1;
        if (match[j] < 0 || augment(match[j])) {
          match[j] = i;
          return true;
        }
      }
      return false;
    };
    for (int i = 0; i < n; ++i) {
      seen.assign(n, 0);
      if (!augment(i)) return false;
    }
    return true;
  };
  std::size_t lo = 0, hi = all.size() - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (perfect(all[mid]))
      hi = mid;
    else
      lo = mid + 1;
  }
  return all[lo];
}

struct Combo {
  SimPlant plant;
  Conversion conv;
  SyncMode sync;
};
inline const std::vector<Combo> kCombos = {
    {SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff},
    {SimPlant::kLinear, Conversion::kIntegrated, SyncMode::kOff},
    {SimPlant::kLinear, Conversion::kKinematic, SyncMode::kEstimator},
    {SimPlant::kLinear, Conversion::kIntegrated, SyncMode::kEstimator},
    {SimPlant::kPointMass, Conversion::kKinematic, SyncMode::kOff},
    {SimPlant::kPointMass, Conversion::kKinematic, SyncMode::kEstimator},
};

}  // namespace uavform::stability_test
