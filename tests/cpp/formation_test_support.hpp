// The four-UAV test formation the simulator tests share: the paper UAV trimmed at 38 m/s and
// 500 m with the default servo poles, a staggered start near course 0.9 rad, a diamond of
// slots and a directed graph with a spanning tree rooted at UAVs 0 and 1.
#pragma once

#include <Eigen/Core>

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

}  // namespace uavform::test
