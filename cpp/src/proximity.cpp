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

}  // namespace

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
  if (count < 2) return 0.0;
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
  for (std::size_t a = 0; a < c; ++a) {
    for (std::size_t b = a + 1; b < c; ++b) {
      best = std::max(best, squared(p, ws.candidates[a], ws.candidates[b]));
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
