// The formations the simulator tests and benchmarks share: the four-UAV test formation (the
// paper UAV trimmed at 38 m/s and 500 m with the default servo poles, a staggered start near
// course 0.9 rad, a diamond of slots and a directed graph with a spanning tree rooted at UAVs
// 0 and 1), and the paper's five-UAV formation.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <numbers>

#include "uavform/airframe.hpp"
#include "uavform/scenario_spec.hpp"
#include "uavform/servo.hpp"
#include "uavform/trim.hpp"

namespace uavform::test {

inline ScenarioSpec four_uav_formation(SimPlant plant) {
  ScenarioSpec s;
  s.plant = plant;
  const AirframeParams p = paper_uav();
  s.servo.params = p;
  s.servo.trim = trim(p, 38.0, 500.0);
  s.linear = linearize(p, s.servo.trim);
  s.servo.gains = design_servo_place(s.linear, default_poles_lon(), default_poles_lat());
  const double chi = 0.9;
  for (int i = 0; i < 4; ++i) {
    s.uavs.push_back(
        UavInit{{10.0 * i, -5.0 * i, 500.0 + i}, 38.0 + 0.5 * i, 0.01 * i, chi + 0.05 * i});
  }
  s.offsets = Eigen::Matrix3Xd::Zero(3, 4);
  s.offsets.col(1) << -5, 5, 0;
  s.offsets.col(2) << -5, -5, 0;
  s.offsets.col(3) << -10, 0, 0;
  s.topology = Topology(4, {{0, 1, 0.02}, {1, 0, 0.02}, {0, 2, 0.02}, {1, 3, 0.02}, {2, 3, 0.02}});
  return s;
}

inline constexpr double kDeg = std::numbers::pi / 180.0;

// Formation axes (forward, left, up) at the paper's axes heading 55.3° turned into G.
inline Eigen::Matrix3Xd in_ground(const Eigen::Matrix3Xd& f) {
  const double h = 55.3 * kDeg;
  Eigen::Matrix3Xd g(3, f.cols());
  for (Eigen::Index i = 0; i < f.cols(); ++i) {
    g.col(i) << f(0, i) * std::cos(h) + f(1, i) * std::sin(h),
        f(0, i) * std::sin(h) - f(1, i) * std::cos(h), f(2, i);
  }
  return g;
}

// The paper scenario (python/uavform/data/paper.toml restated: its five UAVs' start, the
// slots in G and the graph) on the linear plant, without noise and with sync off.
inline ScenarioSpec paper_formation() {
  ScenarioSpec s = four_uav_formation(SimPlant::kLinear);
  s.uavs.clear();
  const double table[5][6] = {{20, 5, 502, 38.0, -2.3, 48.8},
                              {10, 10, 496, 39.0, 0.0, 57.4},
                              {30, -5, 494, 40.8, 3.8, 68.5},
                              {10, 5, 492, 39.0, 2.0, 62.8},
                              {20, -10, 490, 40.0, -1.2, 53.0}};
  for (const auto& r : table) {
    s.uavs.push_back(UavInit{{r[0], r[1], r[2]}, r[3], r[4] * kDeg, r[5] * kDeg});
  }
  const double c30 = std::cos(30 * kDeg);
  Eigen::Matrix3Xd f(3, 5);
  f << 0, -4 * c30, -4 * c30, -8 * c30, -8 * c30,  //
      0, 2, -2, 4, -4,                             //
      0, -4, -4, -8, -8;
  s.offsets = in_ground(f);
  s.reference_anti_windup = false;  // paper.toml: the paper's references, Eq. (14)
  s.topology = Topology(5, {{0, 1, 0.02},
                            {0, 2, 0.02},
                            {1, 0, 0.02},
                            {2, 1, 0.02},
                            {1, 2, 0.02},
                            {1, 3, 0.02},
                            {2, 4, 0.02},
                            {4, 3, 0.02},
                            {3, 4, 0.02}});
  return s;
}

}  // namespace uavform::test
