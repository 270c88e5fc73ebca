// The farthest and the closest pair of a set of points, exactly, without comparing every pair
// (docs/metrics.md, "At scale"): the formation error is the largest distance between two slot
// positions and the minimum separation the smallest between two UAVs, both O(n²) by every pair
// — 5·10⁹ pairs at 100,000 UAVs. Both keep the pairwise form's results bit for bit: the same
// squared distances, computed as (p_i − p_j) with i < j, and the same pair on a tie.
//
// * Farthest: a pair found by two farthest-point passes gives a lower bound L on the diameter;
//   |q_i − q_j| ≤ r_i + r_j with r the distances from the centre, so only points with
//   r_i ≥ L − r_max can be in a farther pair, and those are compared pairwise. For a formation
//   (a cloud of slot positions) that is a few points at the rim.
// * Closest: the smallest distance between two points of consecutive index is an upper bound
//   h on the minimum; on a grid of cells of side h (or larger) every pair at most h apart is in
//   the same or in adjacent cells, so only those are compared.
//   Where that leaves many points (slot positions on a circle or a sphere about their centre),
//   a k-d tree over them compares only the pairs of boxes that can be farther apart than the
//   best pair found (a dual-tree branch and bound).
// The workspace is sized once per run; the calls allocate nothing after the first.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

namespace uavform::proximity {

// Points on a uniform grid: their indices sorted by cell, and each cell's key.
struct Grid {
  double cell = 0.0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::int64_t ny = 1, nz = 1, nx = 1;  // cells per axis
  std::vector<std::int64_t> key;        // per sorted entry: its cell's key
  std::vector<int> index;               // per sorted entry: the point
  std::vector<std::pair<std::int64_t, int>> scratch;

  // Grid of `cols` (3 × n) over the points with active[i] (all when null), cells of side at
  // least `cell` (> 0; enlarged when the extent needs more than 2^20 cells per axis).
  void build(const Eigen::Matrix3Xd& points, const std::uint8_t* active, double cell);
  // The range [first, last) of sorted entries in the cells (cx, cy, cz0 … cz1) (clamped to the
  // grid; empty outside it).
  [[nodiscard]] std::pair<int, int> range(std::int64_t cx, std::int64_t cy, std::int64_t cz0,
                                          std::int64_t cz1) const;
  [[nodiscard]] std::int64_t axis(double x, int a) const;
};

// A k-d tree over a set of points: nodes with their bounding boxes, leaves of a few points.
struct Tree {
  struct Node {
    Eigen::Vector3d lo, hi;
    int first = 0, last = 0;    // the node's points: order[first, last)
    int left = -1, right = -1;  // children (−1: a leaf)
  };
  std::vector<Node> nodes;
  std::vector<int> order;
  std::vector<std::pair<int, int>> stack;  // node pairs still to compare
  // The tree over the points `order` holds (indices into `points`).
  void build(const Eigen::Matrix3Xd& points);
};

struct Workspace {
  Grid grid;
  Tree tree;
  std::vector<int> candidates;
  Eigen::Matrix3Xd points;  // gathered positions (the UAVs' are not contiguous)
};

// max over active i < j of |p_i − p_j|² (0 below two), `r` the distances of the points from
// any centre (r_i = |p_i − c|).
double farthest_squared(const Eigen::Matrix3Xd& p, const double* r, const std::uint8_t* active,
                        Workspace& ws);

// min over active i < j of |p_i − p_j|² and the pair (the lowest i, then j, on a tie); +inf and
// (−1, −1) below two.
double closest_squared(const Eigen::Matrix3Xd& p, const std::uint8_t* active, Workspace& ws,
                       int& pair_i, int& pair_j);

}  // namespace uavform::proximity
