// Communication topology: a weighted directed graph (paper §2). Edge j -> i means UAV i
// hears UAV j with weight a_ij >= 0; a_ii = 0. The in-degree Laplacian L = D - [a_ij]
// enters the consensus law (Eq. 2) and the stability analysis (Eq. 26).
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

namespace uavform {

struct Edge {
  int from;  // j: the UAV that is heard
  int to;    // i: the UAV that hears
  double weight;
};

class Topology {
 public:
  Topology() = default;
  // Validates: n >= 1, indices in [0, n), no self-loops, finite weights > 0, no duplicates.
  // Throws std::invalid_argument naming the offending edge.
  Topology(int n, const std::vector<Edge>& edges);
  // a(i, j) = weight with which i hears j; zero entries are no edge.
  static Topology from_adjacency(const Eigen::Ref<const Eigen::MatrixXd>& a);

  [[nodiscard]] int n() const { return n_; }
  [[nodiscard]] std::size_t edge_count() const { return col_.size(); }
  // Neighbours that UAV i hears and their weights (CSR row i, sorted by j).
  [[nodiscard]] std::span<const int> neighbours(int i) const {
    return {col_.data() + row_[i], col_.data() + row_[i + 1]};
  }
  [[nodiscard]] std::span<const double> weights(int i) const {
    return {w_.data() + row_[i], w_.data() + row_[i + 1]};
  }
  [[nodiscard]] double in_degree(int i) const { return degree_[i]; }
  [[nodiscard]] std::vector<Edge> edges() const;

  [[nodiscard]] Eigen::MatrixXd adjacency() const;
  [[nodiscard]] Eigen::MatrixXd laplacian() const;
  [[nodiscard]] Topology scaled(double factor) const;

  // Strongly connected components (the same for either edge direction) and which of them
  // are sources: a source component hears nobody outside it.
  struct Components {
    std::vector<int> of;       // component index of each UAV
    std::vector<char> source;  // per component: 1 if it hears nobody outside it
    int count = 0;
  };
  [[nodiscard]] Components strong_components() const;

  // The UAVs from which every UAV can be reached along edges (the roots of directed
  // spanning trees); empty when the graph has no directed spanning tree.
  [[nodiscard]] std::vector<int> spanning_tree_roots() const;
  [[nodiscard]] bool has_spanning_tree() const { return !spanning_tree_roots().empty(); }
  // The source components as lists of UAVs, each sorted, in order of their smallest UAV.
  // The graph has a directed spanning tree iff there is exactly one.
  [[nodiscard]] std::vector<std::vector<int>> source_components() const;
  // The UAVs that hear one of `sources`, directly or through others, and the sources
  // themselves, sorted. Throws std::invalid_argument for a source outside [0, n).
  [[nodiscard]] std::vector<int> reached_from(std::span<const int> sources) const;

 private:
  int n_ = 0;
  std::vector<int> row_{0};
  std::vector<int> col_;
  std::vector<double> w_;
  std::vector<double> degree_;
};

}  // namespace uavform
