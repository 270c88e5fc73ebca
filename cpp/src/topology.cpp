// Weighted digraph in CSR form, Laplacian, directed-spanning-tree test.
#include "uavform/topology.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace uavform {
namespace {
std::string edge_name(const Edge& e) {
  std::ostringstream os;
  os.precision(17);
  os << "edge (" << e.from << " -> " << e.to << ", weight " << e.weight << ")";
  return os.str();
}
}  // namespace

Topology::Topology(int n, const std::vector<Edge>& edges) : n_(n) {
  if (n < 1) throw std::invalid_argument("topology: n = " + std::to_string(n) + " must be >= 1");
  std::vector<Edge> sorted = edges;
  for (const Edge& e : sorted) {
    if (e.from < 0 || e.from >= n || e.to < 0 || e.to >= n) {
      throw std::invalid_argument("topology: " + edge_name(e) + " has an index outside [0, " +
                                  std::to_string(n - 1) + "]");
    }
    if (e.from == e.to) {
      throw std::invalid_argument("topology: " + edge_name(e) + " is a self-loop (a_ii must be 0)");
    }
    if (!std::isfinite(e.weight) || !(e.weight > 0.0)) {
      throw std::invalid_argument("topology: " + edge_name(e) + ": weight a[" +
                                  std::to_string(e.to) + "][" + std::to_string(e.from) +
                                  "] must be finite and > 0");
    }
  }
  std::sort(sorted.begin(), sorted.end(), [](const Edge& a, const Edge& b) {
    return a.to != b.to ? a.to < b.to : a.from < b.from;
  });
  for (std::size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k].to == sorted[k - 1].to && sorted[k].from == sorted[k - 1].from) {
      throw std::invalid_argument("topology: " + edge_name(sorted[k]) + " is given twice");
    }
  }
  row_.assign(static_cast<std::size_t>(n) + 1, 0);
  degree_.assign(static_cast<std::size_t>(n), 0.0);
  col_.reserve(sorted.size());
  w_.reserve(sorted.size());
  for (const Edge& e : sorted) {
    ++row_[static_cast<std::size_t>(e.to) + 1];
    col_.push_back(e.from);
    w_.push_back(e.weight);
    degree_[static_cast<std::size_t>(e.to)] += e.weight;
  }
  for (int i = 0; i < n; ++i) row_[i + 1] += row_[i];
}

Topology Topology::from_adjacency(const Eigen::Ref<const Eigen::MatrixXd>& a) {
  if (a.rows() != a.cols() || a.rows() < 1) {
    throw std::invalid_argument("topology: adjacency must be square and non-empty, got " +
                                std::to_string(a.rows()) + "x" + std::to_string(a.cols()));
  }
  std::vector<Edge> edges;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double w = a(i, j);
      const std::string where =
          "topology: weight a[" + std::to_string(i) + "][" + std::to_string(j) + "] = ";
      if (!std::isfinite(w))
        throw std::invalid_argument(where + std::to_string(w) + " must be finite");
      if (w < 0.0) throw std::invalid_argument(where + std::to_string(w) + " must be >= 0");
      if (w == 0.0) continue;
      if (i == j) throw std::invalid_argument(where + std::to_string(w) + " (self-loop) must be 0");
      edges.push_back({static_cast<int>(j), static_cast<int>(i), w});
    }
  }
  return {static_cast<int>(a.rows()), edges};
}

std::vector<Edge> Topology::edges() const {
  std::vector<Edge> out;
  for (int i = 0; i < n_; ++i) {
    for (int k = row_[i]; k < row_[i + 1]; ++k) out.push_back({col_[k], i, w_[k]});
  }
  return out;
}

Eigen::MatrixXd Topology::adjacency() const {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n_, n_);
  for (int i = 0; i < n_; ++i) {
    for (int k = row_[i]; k < row_[i + 1]; ++k) a(i, col_[k]) = w_[k];
  }
  return a;
}

Eigen::MatrixXd Topology::laplacian() const {
  Eigen::MatrixXd l = -adjacency();
  for (int i = 0; i < n_; ++i) l(i, i) = degree_[i];
  return l;
}

Topology Topology::scaled(double factor) const {
  if (!std::isfinite(factor) || !(factor > 0.0)) {
    throw std::invalid_argument("topology: scale factor = " + std::to_string(factor) +
                                " must be finite and > 0");
  }
  std::vector<Edge> e = edges();
  for (Edge& x : e) x.weight *= factor;
  return {n_, e};
}

std::vector<int> Topology::spanning_tree_roots() const {
  // Information flows j -> i. Kosaraju: strongly connected components, then the
  // condensation; a spanning tree exists iff exactly one component has no incoming edge
  // from another component, and its members are the roots.
  const int n = n_;
  // Outgoing lists (j -> i) from the CSR of incoming lists.
  std::vector<int> out_row(static_cast<std::size_t>(n) + 1, 0), out_col(col_.size());
  for (int j : col_) ++out_row[static_cast<std::size_t>(j) + 1];
  for (int i = 0; i < n; ++i) out_row[i + 1] += out_row[i];
  {
    std::vector<int> fill(out_row.begin(), out_row.end() - 1);
    for (int i = 0; i < n; ++i) {
      for (int k = row_[i]; k < row_[i + 1]; ++k) out_col[fill[col_[k]]++] = i;
    }
  }
  // Pass 1: finishing order on the forward graph (iterative DFS).
  std::vector<int> order;
  order.reserve(n);
  std::vector<char> seen(n, 0);
  std::vector<std::pair<int, int>> stack;
  for (int s = 0; s < n; ++s) {
    if (seen[s]) continue;
    seen[s] = 1;
    stack.push_back({s, out_row[s]});
    while (!stack.empty()) {
      auto& [v, k] = stack.back();
      if (k < out_row[v + 1]) {
        const int w = out_col[k++];
        if (!seen[w]) {
          seen[w] = 1;
          stack.push_back({w, out_row[w]});
        }
      } else {
        order.push_back(v);
        stack.pop_back();
      }
    }
  }
  // Pass 2: components on the reversed graph (incoming lists) in reverse finishing order.
  std::vector<int> comp(n, -1);
  int ncomp = 0;
  std::vector<int> todo;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    if (comp[*it] >= 0) continue;
    todo.push_back(*it);
    comp[*it] = ncomp;
    while (!todo.empty()) {
      const int v = todo.back();
      todo.pop_back();
      for (int k = row_[v]; k < row_[v + 1]; ++k) {
        const int w = col_[k];
        if (comp[w] < 0) {
          comp[w] = ncomp;
          todo.push_back(w);
        }
      }
    }
    ++ncomp;
  }
  std::vector<char> has_incoming(ncomp, 0);
  for (int i = 0; i < n; ++i) {
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      if (comp[col_[k]] != comp[i]) has_incoming[comp[i]] = 1;
    }
  }
  int source = -1;
  for (int c = 0; c < ncomp; ++c) {
    if (!has_incoming[c]) {
      if (source >= 0) return {};  // two source components: no spanning tree
      source = c;
    }
  }
  std::vector<int> roots;
  for (int i = 0; i < n; ++i) {
    if (comp[i] == source) roots.push_back(i);
  }
  return roots;
}

}  // namespace uavform
