// The farthest and closest pairs without every pair (cpp/src/proximity.hpp) against every pair,
// bit for bit: the same squared distance and the same pair on a tie, on clouds, lines, rings,
// grids with ties, coincident points and masks.
#include "../../cpp/src/proximity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace {

using uavform::proximity::closest_squared;
using uavform::proximity::farthest_squared;
using uavform::proximity::Workspace;

struct Pairwise {
  double far = 0.0, near = std::numeric_limits<double>::infinity();
  int i = -1, j = -1;
};

Pairwise every_pair(const Eigen::Matrix3Xd& p, const std::uint8_t* active) {
  Pairwise out;
  const int n = static_cast<int>(p.cols());
  for (int i = 0; i < n; ++i) {
    if (active && !active[i]) continue;
    for (int j = i + 1; j < n; ++j) {
      if (active && !active[j]) continue;
      const double d2 = (p.col(i) - p.col(j)).squaredNorm();
      out.far = std::max(out.far, d2);
      if (d2 < out.near) {
        out.near = d2;
        out.i = i;
        out.j = j;
      }
    }
  }
  return out;
}

void check(const Eigen::Matrix3Xd& p, const std::vector<std::uint8_t>* mask, Workspace& ws) {
  const std::uint8_t* active = mask ? mask->data() : nullptr;
  const int n = static_cast<int>(p.cols());
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (active && !active[i]) continue;
    c += p.col(i);
    ++count;
  }
  if (count > 0) c /= count;
  std::vector<double> r(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) r[static_cast<std::size_t>(i)] = (p.col(i) - c).norm();
  const Pairwise ref = every_pair(p, active);
  EXPECT_EQ(farthest_squared(p, r.data(), active, ws), ref.far);
  int i = 0, j = 0;
  EXPECT_EQ(closest_squared(p, active, ws, i, j), ref.near);
  EXPECT_EQ(i, ref.i);
  EXPECT_EQ(j, ref.j);
}

TEST(Proximity, MatchesEveryPairOnManyShapes) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Workspace ws;
  for (const int n : {0, 1, 2, 3, 64, 65, 300, 2000}) {
    Eigen::Matrix3Xd blob(3, n), line(3, n), ring(3, n), box(3, n);
    for (int i = 0; i < n; ++i) {
      blob.col(i) = Eigen::Vector3d(g(rng), g(rng), 0.1 * g(rng));
      line.col(i) = Eigen::Vector3d(0.0, 10.0 * i + 0.01 * g(rng), 500.0);
      const double a = 2.0 * M_PI * i / std::max(n, 1);
      ring.col(i) = Eigen::Vector3d(1000.0 * std::cos(a), 1000.0 * std::sin(a), 500.0 + g(rng));
      box.col(i) = Eigen::Vector3d(1e4 * u(rng), 1e4 * u(rng), 1e4 * u(rng));
    }
    for (const Eigen::Matrix3Xd* p : {&blob, &line, &ring, &box}) {
      check(*p, nullptr, ws);
      std::vector<std::uint8_t> mask(static_cast<std::size_t>(n));
      for (auto& m : mask) m = static_cast<std::uint8_t>(u(rng) > -0.4);
      check(*p, &mask, ws);
    }
  }
}

TEST(Proximity, TiesAndCoincidentPointsKeepThePairwiseRule) {
  Workspace ws;
  // A 12 × 12 grid of spacing 10: every neighbouring pair ties; the lowest (i, j) wins.
  Eigen::Matrix3Xd grid(3, 144);
  for (int i = 0; i < 144; ++i) grid.col(i) = Eigen::Vector3d(10.0 * (i % 12), 10.0 * (i / 12), 0);
  check(grid, nullptr, ws);
  // Two UAVs at one point, and two more pairs at one point further on.
  Eigen::Matrix3Xd same = grid;
  same.col(100) = same.col(40);
  same.col(130) = same.col(7);
  check(same, nullptr, ws);
  std::vector<std::uint8_t> mask(144, 1);
  mask[40] = 0;
  check(same, &mask, ws);
  // Every point at one place.
  Eigen::Matrix3Xd one = Eigen::Matrix3Xd::Constant(3, 100, 3.0);
  check(one, nullptr, ws);
  // Points on a sphere: every one is a candidate for the farthest pair (the worst case).
  Eigen::Matrix3Xd sphere(3, 400);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d v(g(rng), g(rng), g(rng));
    sphere.col(i) = 50.0 * v.normalized();
  }
  check(sphere, nullptr, ws);
  // A circle of slot positions (a ring formation's slots turned against its positions), with
  // and without rounding-level noise: the tree's case.
  for (const double noise : {0.0, 1e-9}) {
    Eigen::Matrix3Xd circle(3, 3000);
    for (int i = 0; i < 3000; ++i) {
      const double a = 2.0 * M_PI * i / 3000.0;
      circle.col(i) =
          Eigen::Vector3d(800.0 * std::cos(a), 800.0 * std::sin(a), 500.0 + noise * g(rng));
    }
    check(circle, nullptr, ws);
    std::vector<std::uint8_t> mask(3000, 1);
    mask[0] = mask[1500] = 0;
    check(circle, &mask, ws);
  }
}

}  // namespace
