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

Topology::Components Topology::strong_components() const {
  // Iterative Tarjan over the incoming lists (components do not depend on the direction).
  const int n = n_;
  Components out;
  out.of.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> index(n, -1), low(n, 0), stack;
  std::vector<char> on_stack(n, 0);
  std::vector<std::pair<int, int>> call;  // (vertex, next position in its CSR row)
  int next = 0;
  for (int s = 0; s < n; ++s) {
    if (index[s] >= 0) continue;
    call.push_back({s, row_[s]});
    index[s] = low[s] = next++;
    stack.push_back(s);
    on_stack[s] = 1;
    while (!call.empty()) {
      auto& [v, k] = call.back();
      if (k < row_[v + 1]) {
        const int w = col_[k++];
        if (index[w] < 0) {
          index[w] = low[w] = next++;
          stack.push_back(w);
          on_stack[w] = 1;
          call.push_back({w, row_[w]});
        } else if (on_stack[w]) {
          low[v] = std::min(low[v], index[w]);
        }
        continue;
      }
      const int done = v;
      if (low[done] == index[done]) {
        int w = -1;
        do {
          w = stack.back();
          stack.pop_back();
          on_stack[w] = 0;
          out.of[w] = out.count;
        } while (w != done);
        ++out.count;
      }
      call.pop_back();
      if (!call.empty()) {
        const int u = call.back().first;
        low[u] = std::min(low[u], low[done]);
      }
    }
  }
  out.source.assign(static_cast<std::size_t>(out.count), 1);
  for (int i = 0; i < n; ++i) {
    for (int k = row_[i]; k < row_[i + 1]; ++k) {
      if (out.of[col_[k]] != out.of[i]) out.source[out.of[i]] = 0;  // i hears another component
    }
  }
  return out;
}

std::vector<int> Topology::spanning_tree_roots() const {
  // Information flows j -> i: a spanning tree exists iff exactly one strongly connected
  // component hears nobody outside it, and its members are the roots.
  const Components c = strong_components();
  int source = -1;
  for (int k = 0; k < c.count; ++k) {
    if (c.source[k]) {
      if (source >= 0) return {};  // two source components: no spanning tree
      source = k;
    }
  }
  std::vector<int> roots;
  for (int i = 0; i < n_; ++i) {
    if (c.of[i] == source) roots.push_back(i);
  }
  return roots;
}

std::vector<std::vector<int>> Topology::source_components() const {
  const Components c = strong_components();
  std::vector<std::vector<int>> groups(static_cast<std::size_t>(c.count));
  for (int i = 0; i < n_; ++i) groups[c.of[i]].push_back(i);  // each sorted: i ascends
  std::vector<std::vector<int>> out;
  for (int k = 0; k < c.count; ++k) {
    if (c.source[k]) out.push_back(std::move(groups[k]));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a[0] < b[0]; });
  return out;
}

std::vector<int> Topology::reached_from(std::span<const int> sources) const {
  // Breadth first along j -> i: the CSR rows list who each UAV hears, so walk the
  // transposed rows (who hears each UAV), built once here.
  std::vector<int> start(static_cast<std::size_t>(n_) + 1, 0), hearers(col_.size());
  for (const int j : col_) ++start[j + 1];
  for (int j = 0; j < n_; ++j) start[j + 1] += start[j];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int i = 0; i < n_; ++i) {
    for (int k = row_[i]; k < row_[i + 1]; ++k) hearers[fill[col_[k]]++] = i;
  }
  std::vector<char> seen(static_cast<std::size_t>(n_), 0);
  std::vector<int> todo;
  for (const int s : sources) {
    if (s < 0 || s >= n_) {
      throw std::invalid_argument("topology: source UAV " + std::to_string(s) + " must be in [0, " +
                                  std::to_string(n_) + ")");
    }
    if (!seen[s]) todo.push_back(s);
    seen[s] = 1;
  }
  while (!todo.empty()) {
    const int j = todo.back();
    todo.pop_back();
    for (int k = start[j]; k < start[j + 1]; ++k) {
      if (!seen[hearers[k]]) {
        seen[hearers[k]] = 1;
        todo.push_back(hearers[k]);
      }
    }
  }
  std::vector<int> out;
  for (int i = 0; i < n_; ++i) {
    if (seen[i]) out.push_back(i);
  }
  return out;
}

}  // namespace uavform
