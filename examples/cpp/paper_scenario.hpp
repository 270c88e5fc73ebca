// The paper scenario for the C++ examples (docs/cpp.md, docs/scenarios.md): five UAVs,
// Table 1, the assumed topology, γ = 6 in Eq. 2, position noise σ = 1 m, linear plant, 200 s at
// dt = 0.02 s, the inner loop of the paper UAV at 38 m/s and 500 m (trim, linearization and
// the integral servo with the default poles, Eq. 19, docs/inner_loop.md, in one call). The
// numbers are those of python/uavform/data/paper.toml, so a run draws the same noise streams as
// uavform.simulate(uavform.Scenario.paper(), seed=seed).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "uavform/airframe.hpp"
#include "uavform/scenario_spec.hpp"
#include "uavform/servo.hpp"
#include "uavform/topology.hpp"
#include "uavform/trim.hpp"

namespace example {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;  // as Python's math.radians
inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Table 1: position (north, east, up) [m], airspeed [m/s], flight-path angle and course [deg].
struct Table1Row {
  double north, east, up, airspeed, gamma_deg, course_deg;
};
inline constexpr std::array<Table1Row, 5> kTable1 = {{
    {20.0, 5.0, 502.0, 38.0, -2.3, 48.8},
    {10.0, 10.0, 496.0, 39.0, 0.0, 57.4},
    {30.0, -5.0, 494.0, 40.8, 3.8, 68.5},
    {10.0, 5.0, 492.0, 39.0, 2.0, 62.8},
    {20.0, -10.0, 490.0, 40.0, -1.2, 53.0},
}};

// Slot offsets in formation axes (forward, left, up) [m]: a triangle of side 8 m with U1 at
// the apex; the forward axis points 55.3 deg from north, fixed in G.
inline constexpr double kAxesHeadingDeg = 55.3;
inline constexpr std::array<std::array<double, 3>, 5> kOffsetsFla = {{
    {0.0, 0.0, 0.0},
    {-3.4641016151377544, 2.0, -4.0},
    {-3.4641016151377544, -2.0, -4.0},
    {-6.928203230275509, 4.0, -8.0},
    {-6.928203230275509, -4.0, -8.0},
}};

// The assumed topology: {j, i} means UAV i hears UAV j, every weight 0.02.
inline constexpr double kEdgeWeight = 0.02;
inline constexpr std::array<std::array<int, 2>, 9> kEdges = {
    {{0, 1}, {0, 2}, {1, 0}, {2, 1}, {1, 2}, {1, 3}, {2, 4}, {4, 3}, {3, 4}}};

// Shortest text that reads back as the same double (what Python's repr prints).
inline std::string exact(double v) {
  std::array<char, 32> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return {buf.data(), r.ptr};
}

inline std::uint64_t parse_seed(const char* text) {
  const std::string s = text;
  std::uint64_t seed = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), seed);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    throw std::invalid_argument("seed: expected a non-negative integer, got '" + s + "'");
  }
  return seed;
}

inline uavform::ScenarioSpec paper_scenario() {
  uavform::ScenarioSpec s;
  for (const Table1Row& row : kTable1) {
    uavform::UavInit u;
    u.position = {row.north, row.east, row.up};
    u.airspeed = row.airspeed;
    u.flight_path_angle = row.gamma_deg * kDegToRad;
    u.course = row.course_deg * kDegToRad;
    s.uavs.push_back(u);
  }
  // Formation axes to G (north, east, up): forward = (cos h, sin h), left = (sin h, −cos h).
  const double h = kAxesHeadingDeg * kDegToRad;
  const double c = std::cos(h), sn = std::sin(h);
  s.offsets.resize(3, static_cast<Eigen::Index>(kOffsetsFla.size()));
  for (std::size_t i = 0; i < kOffsetsFla.size(); ++i) {
    const auto& o = kOffsetsFla[i];
    s.offsets.col(static_cast<Eigen::Index>(i)) << o[0] * c + o[1] * sn, o[0] * sn - o[1] * c, o[2];
  }
  s.frame = uavform::FormationFrame::kGround;
  std::vector<uavform::Edge> edges;
  for (const auto& e : kEdges) edges.push_back({e[0], e[1], kEdgeWeight});
  s.topology = uavform::Topology(static_cast<int>(kTable1.size()), edges);
  s.gamma = 6.0;
  s.conversion = uavform::Conversion::kKinematic;
  s.speed_min = 32.0;
  s.speed_max = 46.0;
  s.reference_anti_windup = false;  // the paper's references, Eq. (14)
  s.noise.position_std = 1.0;
  s.noise.velocity_std = 0.0;
  s.sync.mode = uavform::SyncMode::kOff;
  s.plant = uavform::SimPlant::kLinear;
  // The inner loop: the paper UAV trimmed at 38 m/s and 500 m, pole placement at the default
  // poles, saturation and anti-windup on.
  s.inner_loop.airframe = uavform::paper_uav();
  s.inner_loop.trim_airspeed = 38.0;
  s.inner_loop.trim_altitude = 500.0;
  s.inner_loop.design.method = uavform::ServoMethod::kPlace;
  s.inner_loop.saturation = true;
  s.inner_loop.anti_windup = true;
  s.duration = 200.0;
  s.dt = 0.02;
  s.substeps = 1;
  s.record_every = 1;
  s.settle_threshold = 1.0;
  s.max_slot_error = 1000.0;
  uavform::validate(s);           // throws uavform::SpecError naming the field
  uavform::design_inner_loop(s);  // trim, linearization and gains in one call: servo, linear
  return s;
}

}  // namespace example
