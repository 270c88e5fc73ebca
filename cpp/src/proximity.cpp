// The farthest and the closest pair without every pair (proximity.hpp, docs/metrics.md).
#include "proximity.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace uavform::proximity {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Below this many points every pair is compared (as cheap as any bookkeeping).
constexpr int kPairwise = 64;
constexpr double kMaxCellsPerAxis = 1048576.0;  // 2^20: a key of three axes fits in 61 bits

bool on(const std::uint8_t* active, int i) { return active == nullptr || active[i] != 0; }

double squared(const Eigen::Matrix3Xd& p, int i, int j) {
  // (p_i − p_j) with i < j, as the pairwise form computes it.
  return i < j ? (p.col(i) - p.col(j)).squaredNorm() : (p.col(j) - p.col(i)).squaredNorm();
}

// Beyond this many candidates for the farthest pair, a tree prunes their pairs.
constexpr std::size_t kTreeFrom = 256;
constexpr int kLeaf = 12;

// The largest squared distance between a point of box a and one of box b.
double box_far(const Tree::Node& a, const Tree::Node& b) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::max(a.hi[k] - b.lo[k], b.hi[k] - a.lo[k]);
    d2 += d * d;
  }
  return d2;
}

}  // namespace

void Tree::build(const Eigen::Matrix3Xd& points) {
  nodes.clear();
  // Depth-first: a node's box, then its split at the median of its widest axis.
  stack.clear();
  nodes.push_back(Node{});
  nodes.back().first = 0;
  nodes.back().last = static_cast<int>(order.size());
  stack.emplace_back(0, 0);
  while (!stack.empty()) {
    const int id = stack.back().first;
    stack.pop_back();
    Node& nd = nodes[static_cast<std::size_t>(id)];
    nd.lo = Eigen::Vector3d::Constant(kInf);
    nd.hi = Eigen::Vector3d::Constant(-kInf);
    for (int s = nd.first; s < nd.last; ++s) {
      nd.lo = nd.lo.cwiseMin(points.col(order[static_cast<std::size_t>(s)]));
      nd.hi = nd.hi.cwiseMax(points.col(order[static_cast<std::size_t>(s)]));
    }
    if (nd.last - nd.first <= kLeaf) continue;
    int axis = 0;
    (nd.hi - nd.lo).maxCoeff(&axis);
    const int first = nd.first, last = nd.last, mid = (first + last) / 2;
    std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + last,
                     [&](int a, int b) { return points(axis, a) < points(axis, b); });
    const int left = static_cast<int>(nodes.size());
    nodes[static_cast<std::size_t>(id)].left = left;
    nodes[static_cast<std::size_t>(id)].right = left + 1;
    Node l, r;
    l.first = first;
    l.last = mid;
    r.first = mid;
    r.last = last;
    nodes.push_back(l);
    nodes.push_back(r);
    stack.emplace_back(left, 0);
    stack.emplace_back(left + 1, 0);
  }
}

std::int64_t Grid::axis(double x, int a) const {
  const std::int64_t n = a == 0 ? nx : (a == 1 ? ny : nz);
  const auto c = static_cast<std::int64_t>(std::floor((x - origin[a]) / cell));
  return std::clamp<std::int64_t>(c, 0, n - 1);
}

void Grid::build(const Eigen::Matrix3Xd& points, const std::uint8_t* active, double min_cell) {
  const int n = static_cast<int>(points.cols());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  for (int i = 0; i < n; ++i) {
    if (!on(active, i)) continue;
    lo = lo.cwiseMin(points.col(i));
    hi = hi.cwiseMax(points.col(i));
  }
  origin = lo;
  const double extent = (hi - lo).maxCoeff();
  cell = std::max({min_cell, extent / kMaxCellsPerAxis, std::numeric_limits<double>::min()});
  nx = static_cast<std::int64_t>(std::floor((hi[0] - lo[0]) / cell)) + 1;
  ny = static_cast<std::int64_t>(std::floor((hi[1] - lo[1]) / cell)) + 1;
  nz = static_cast<std::int64_t>(std::floor((hi[2] - lo[2]) / cell)) + 1;
  scratch.clear();
  for (int i = 0; i < n; ++i) {
    if (!on(active, i)) continue;
    const Eigen::Vector3d& q = points.col(i);
    scratch.emplace_back((axis(q[0], 0) * ny + axis(q[1], 1)) * nz + axis(q[2], 2), i);
  }
  std::sort(scratch.begin(), scratch.end());
  key.resize(scratch.size());
  index.resize(scratch.size());
  for (std::size_t s = 0; s < scratch.size(); ++s) {
    key[s] = scratch[s].first;
    index[s] = scratch[s].second;
  }
}

std::pair<int, int> Grid::range(std::int64_t cx, std::int64_t cy, std::int64_t cz0,
                                std::int64_t cz1) const {
  cz0 = std::max<std::int64_t>(cz0, 0);
  cz1 = std::min<std::int64_t>(cz1, nz - 1);
  if (cx < 0 || cx >= nx || cy < 0 || cy >= ny || cz0 > cz1) return {0, 0};
  // The cells (cx, cy, cz0 … cz1) have consecutive keys.
  const std::int64_t row = (cx * ny + cy) * nz;
  const auto first = std::lower_bound(key.begin(), key.end(), row + cz0);
  const auto last = std::upper_bound(first, key.end(), row + cz1);
  return {static_cast<int>(first - key.begin()), static_cast<int>(last - key.begin())};
}

double farthest_squared(const Eigen::Matrix3Xd& p, const double* r, const std::uint8_t* active,
                        Workspace& ws) {
  const int n = static_cast<int>(p.cols());
  int count = 0, far = -1;
  for (int i = 0; i < n; ++i) {
    if (!on(active, i)) continue;
    ++count;
    if (far < 0 || r[i] > r[far]) far = i;
  }
  if (count < 2 || r[far] == 0.0) return 0.0;  // every point at the centre: no distance
  if (count <= kPairwise) {
    double best = 0.0;
    for (int i = 0; i < n; ++i) {
      if (!on(active, i)) continue;
      for (int j = i + 1; j < n; ++j) {
        if (on(active, j)) best = std::max(best, squared(p, i, j));
      }
    }
    return best;
  }
  // A lower bound from two farthest-point passes: from the point farthest from the centre to
  // the point farthest from it, and on from there.
  double bound = 0.0;
  int from = far;
  for (int pass = 0; pass < 2; ++pass) {
    int next = from;
    double reach = -1.0;
    for (int j = 0; j < n; ++j) {
      if (!on(active, j) || j == from) continue;
      const double d2 = squared(p, from, j);
      if (d2 > reach) {
        reach = d2;
        next = j;
      }
    }
    bound = std::max(bound, reach);
    from = next;
  }
  // A pair farther than the bound has r_i + r_j > √bound, so r_i > √bound − r_max (less a
  // margin far above rounding, so that no such pair is left out by it).
  const double rmax = r[far], root = std::sqrt(bound);
  const double threshold = root - rmax - 1e-9 * (root + rmax);
  ws.candidates.clear();
  for (int i = 0; i < n; ++i) {
    if (on(active, i) && r[i] >= threshold) ws.candidates.push_back(i);
  }
  double best = bound;
  const std::size_t c = ws.candidates.size();
  if (c < kTreeFrom) {
    for (std::size_t a = 0; a < c; ++a) {
      for (std::size_t b = a + 1; b < c; ++b) {
        best = std::max(best, squared(p, ws.candidates[a], ws.candidates[b]));
      }
    }
    return best;
  }
  // Many candidates: pairs of tree nodes whose boxes cannot be farther apart than the best
  // pair so far are left out (their every pair is at most that far).
  Tree& t = ws.tree;
  t.order.assign(ws.candidates.begin(), ws.candidates.end());
  t.build(p);
  t.stack.clear();
  t.stack.emplace_back(0, 0);
  while (!t.stack.empty()) {
    const auto [ia, ib] = t.stack.back();
    t.stack.pop_back();
    const Tree::Node& a = t.nodes[static_cast<std::size_t>(ia)];
    const Tree::Node& b = t.nodes[static_cast<std::size_t>(ib)];
    if (!(box_far(a, b) > best)) continue;
    const bool leaf_a = a.left < 0, leaf_b = b.left < 0;
    if (leaf_a && leaf_b) {
      for (int s = a.first; s < a.last; ++s) {
        const int i = t.order[static_cast<std::size_t>(s)];
        for (int u = (ia == ib ? s + 1 : b.first); u < b.last; ++u) {
          best = std::max(best, squared(p, i, t.order[static_cast<std::size_t>(u)]));
        }
      }
      continue;
    }
    if (ia == ib) {  // a node with itself: its children with themselves and each other
      t.stack.emplace_back(a.left, a.left);
      t.stack.emplace_back(a.right, a.right);
      t.stack.emplace_back(a.left, a.right);
      continue;
    }
    // Split the larger node (a leaf is never split); the farther child pair last, so first.
    const bool split_a = !leaf_a && (leaf_b || a.last - a.first >= b.last - b.first);
    const int keep = split_a ? ib : ia;
    const int c0 = split_a ? a.left : b.left, c1 = split_a ? a.right : b.right;
    const Tree::Node& k = t.nodes[static_cast<std::size_t>(keep)];
    const double f0 = box_far(t.nodes[static_cast<std::size_t>(c0)], k);
    const double f1 = box_far(t.nodes[static_cast<std::size_t>(c1)], k);
    if (f0 < f1) {
      t.stack.emplace_back(c0, keep);
      t.stack.emplace_back(c1, keep);
    } else {
      t.stack.emplace_back(c1, keep);
      t.stack.emplace_back(c0, keep);
    }
  }
  return best;
}

double closest_squared(const Eigen::Matrix3Xd& p, const std::uint8_t* active, Workspace& ws,
                       int& pair_i, int& pair_j) {
  const int n = static_cast<int>(p.cols());
  double best = kInf;
  pair_i = pair_j = -1;
  // (d², i, j) ordered by distance, then the lower pair: the pairwise form's tie rule.
  auto consider = [&](int i, int j) {
    const double d2 = squared(p, i, j);
    if (d2 < best || (d2 == best && (i < pair_i || (i == pair_i && j < pair_j)))) {
      best = d2;
      pair_i = i;
      pair_j = j;
    }
  };
  int count = 0, prev = -1;
  for (int i = 0; i < n; ++i) {
    if (!on(active, i)) continue;
    ++count;
    if (prev >= 0) consider(prev, i);  // consecutive pairs: an upper bound of the minimum
    prev = i;
  }
  if (count < 2) return kInf;
  if (count <= kPairwise) {
    for (int i = 0; i < n; ++i) {
      if (!on(active, i)) continue;
      for (int j = i + 1; j < n; ++j) {
        if (on(active, j)) consider(i, j);
      }
    }
    return best;
  }
  // Cells of side h ≥ √best: the closest pair, at most √best apart, is in the same or in
  // adjacent cells. A cell of zero side (two UAVs at one point) is taken as the smallest.
  Grid& g = ws.grid;
  g.build(p, active, std::sqrt(best));
  const int entries = static_cast<int>(g.key.size());
  for (int s = 0; s < entries;) {
    const std::int64_t k = g.key[s];
    int e = s;
    while (e < entries && g.key[e] == k) ++e;
    const std::int64_t cz = k % g.nz, cy = (k / g.nz) % g.ny, cx = k / (g.nz * g.ny);
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto [f, l] = g.range(cx + dx, cy + dy, cz - 1, cz + 1);
        for (int a = s; a < e; ++a) {
          const int i = g.index[a];
          for (int b = f; b < l; ++b) {
            const int j = g.index[b];
            if (i < j) consider(i, j);
          }
        }
      }
    }
    s = e;
  }
  return best;
}

}  // namespace uavform::proximity
