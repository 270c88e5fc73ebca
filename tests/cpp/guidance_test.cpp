// Topology convention, consensus guidance on a hand-computed case, the conversion
// against finite differences of point-mass kinematics (docs/guidance.md).
#include "uavform/guidance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "uavform/topology.hpp"

using namespace uavform;

namespace {
Topology three() {
  // 1 hears 0 (w 0.5), 2 hears 0 (w 1), 2 hears 1 (w 2).
  return Topology(3, {{0, 1, 0.5}, {0, 2, 1.0}, {1, 2, 2.0}});
}
}  // namespace

TEST(Topology, DirectionConventionAndLaplacian) {
  const Topology g = three();
  const Eigen::MatrixXd a = g.adjacency();
  EXPECT_EQ(a(1, 0), 0.5);  // a[i][j]: i hears j
  EXPECT_EQ(a(0, 1), 0.0);
  EXPECT_EQ(a(2, 1), 2.0);
  const Eigen::MatrixXd l = g.laplacian();
  EXPECT_EQ(l(2, 2), 3.0);
  EXPECT_EQ(l(2, 1), -2.0);
  EXPECT_NEAR(l.rowwise().sum().norm(), 0.0, 1e-15);
  ASSERT_EQ(g.neighbours(2).size(), 2u);
  EXPECT_EQ(g.neighbours(2)[0], 0);
  EXPECT_EQ(g.neighbours(2)[1], 1);
  EXPECT_EQ(g.spanning_tree_roots(), std::vector<int>{0});
  const Topology same = Topology::from_adjacency(a);
  EXPECT_EQ(same.adjacency(), a);
}

TEST(Topology, SpanningTreeRoots) {
  // Two disjoint pairs: no spanning tree.
  EXPECT_FALSE(Topology(4, {{0, 1, 1}, {2, 3, 1}}).has_spanning_tree());
  // A cycle: everyone is a root.
  EXPECT_EQ(Topology(3, {{0, 1, 1}, {1, 2, 1}, {2, 0, 1}}).spanning_tree_roots().size(), 3u);
  // The paper topology: roots {0, 1, 2}.
  const Topology p(5, {{0, 1, 1},
                       {0, 2, 1},
                       {1, 0, 1},
                       {2, 1, 1},
                       {1, 2, 1},
                       {1, 3, 1},
                       {2, 4, 1},
                       {4, 3, 1},
                       {3, 4, 1}});
  EXPECT_EQ(p.spanning_tree_roots(), (std::vector<int>{0, 1, 2}));
  // Single UAV: trivially a tree.
  EXPECT_TRUE(Topology(1, {}).has_spanning_tree());
  // Two sources feeding one sink: no tree.
  EXPECT_FALSE(Topology(3, {{0, 2, 1}, {1, 2, 1}}).has_spanning_tree());
}

TEST(Topology, RejectsBadEdges) {
  EXPECT_THROW(Topology(3, {{1, 1, 1.0}}), std::invalid_argument);
  EXPECT_THROW(Topology(3, {{0, 3, 1.0}}), std::invalid_argument);
  EXPECT_THROW(Topology(3, {{0, 1, -1.0}}), std::invalid_argument);
  EXPECT_THROW(Topology(3, {{0, 1, std::nan("")}}), std::invalid_argument);
  EXPECT_THROW(Topology(3, {{0, 1, 1.0}, {0, 1, 2.0}}), std::invalid_argument);
  EXPECT_THROW(Topology(0, {}), std::invalid_argument);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2, 2);
  a(0, 0) = 1.0;
  try {
    Topology::from_adjacency(a);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a[0][0]"), std::string::npos);
  }
}

TEST(Guidance, HandComputedThreeUavCase) {
  const Topology g = three();
  // Columns are UAVs: positions p (formation coordinates) and velocities v.
  Eigen::Matrix3Xd P(3, 3), V(3, 3);
  P << 0, 10, 0, 0, 0, 5, 0, 0, 0;
  V << 1, 0, 0, 0, 1, 0, 0, 0, 1;
  const double gamma = 2.0;
  // What UAV i received over its links, in the order of g.neighbours(i).
  auto acceleration = [&](int i) {
    std::vector<NeighbourState> heard;
    for (int j : g.neighbours(i)) heard.push_back({P.col(j), V.col(j)});
    return consensus_acceleration(P.col(i), V.col(i), g.weights(i), heard, gamma);
  };
  EXPECT_EQ(acceleration(0), Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(acceleration(1), Eigen::Vector3d(-4, -1, 0));
  EXPECT_EQ(acceleration(2), Eigen::Vector3d(22, -11, -6));
  // The leader term is the same law against the reference point.
  EXPECT_EQ(leader_acceleration(0.5, {1, 2, 3}, {1, 0, 0}, {0, 0, 0}, {0, 0, 0}, 2.0),
            Eigen::Vector3d(-1.5, -1.0, -1.5));
}

TEST(Guidance, ConversionInvertsPointMassKinematics) {
  auto velocity = [](double V, double g, double c) {
    return Eigen::Vector3d(V * std::cos(g) * std::cos(c), V * std::cos(g) * std::sin(c),
                           V * std::sin(g));
  };
  const double cases[][3] = {{38, 0.0, 0.0}, {40, 0.1, 1.0}, {35, -0.3, -2.5}, {45, 0.6, 3.0}};
  const Eigen::Vector3d accels[] = {{1, 0, 0}, {0.3, -0.2, 0.5}, {-1, 2, -0.7}};
  for (const auto& c : cases) {
    const Eigen::Vector3d v = velocity(c[0], c[1], c[2]);
    for (const auto& a : accels) {
      const RateCommand r = acceleration_to_rates(a, v);
      // d/dt v(V, γ, χ) along the commanded rates, by central differences, equals a.
      const double h = 1e-6;
      const Eigen::Vector3d fd =
          (velocity(c[0] + h * r.airspeed_rate, c[1] + h * r.flight_path_rate,
                    c[2] + h * r.course_rate) -
           velocity(c[0] - h * r.airspeed_rate, c[1] - h * r.flight_path_rate,
                    c[2] - h * r.course_rate)) /
          (2 * h);
      EXPECT_LT((fd - a).norm(), 1e-7 * (1 + a.norm()));
      // Closed forms of docs/guidance.md.
      EXPECT_NEAR(r.airspeed_rate, a.dot(v) / v.norm(), 1e-12);
      EXPECT_NEAR(r.course_rate,
                  (a.y() * std::cos(c[2]) - a.x() * std::sin(c[2])) / (c[0] * std::cos(c[1])),
                  1e-12);
      EXPECT_NEAR(r.flight_path_rate,
                  (a.z() * std::cos(c[1]) -
                   (a.x() * std::cos(c[2]) + a.y() * std::sin(c[2])) * std::sin(c[1])) /
                      c[0],
                  1e-12);
    }
  }
}
