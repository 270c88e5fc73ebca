// Bindings for topology.hpp.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/topology.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_topology(py::module_& m) {
  py::class_<Topology>(m, "TopologyData", "Weighted digraph; edge j -> i: i hears j.")
      .def(py::init([](int n, const std::vector<std::tuple<int, int, double>>& edges) {
             std::vector<Edge> e;
             e.reserve(edges.size());
             for (const auto& [j, i, wgt] : edges) e.push_back({j, i, wgt});
             return Topology(n, e);
           }),
           py::arg("n"), py::arg("edges"), "edges: (j, i, weight) meaning i hears j")
      .def_static("from_adjacency", &Topology::from_adjacency, py::arg("a"))
      .def_property_readonly("n", &Topology::n)
      .def("edges",
           [](const Topology& t) {
             std::vector<std::tuple<int, int, double>> out;
             for (const Edge& e : t.edges()) out.emplace_back(e.from, e.to, e.weight);
             return out;
           })
      .def(
          "edge_array",
          [](const Topology& t) {
            const std::vector<Edge>& e = t.edges();
            Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> a(
                static_cast<Eigen::Index>(e.size()), 3);
            for (std::size_t k = 0; k < e.size(); ++k) {
              a.row(static_cast<Eigen::Index>(k)) << e[k].from, e[k].to, e[k].weight;
            }
            return a;
          },
          "The edges as an (m, 3) array of (j, i, weight) rows, in the order of edges().")
      .def("adjacency", &Topology::adjacency)
      .def("laplacian", &Topology::laplacian)
      .def("scaled", &Topology::scaled, py::arg("factor"))
      .def("spanning_tree_roots", &Topology::spanning_tree_roots)
      .def("has_spanning_tree", &Topology::has_spanning_tree)
      .def("source_components", &Topology::source_components)
      .def(
          "reached_from",
          [](const Topology& t, const std::vector<int>& sources) {
            return t.reached_from(sources);
          },
          py::arg("sources"));
}

}  // namespace uavform::bindings
