// Bindings for place.hpp: ControllabilityError, controllability and servo checks, place,
// lqr. Arguments are converted to owned Eigen matrices while the GIL is held; the
// computation then runs with the GIL released.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/place.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_place(py::module_& m) {
  py::register_exception<ControllabilityError>(m, "ControllabilityError", PyExc_ValueError);

  py::class_<ControllabilityReport>(
      m, "ControllabilityReport",
      "Controllability of (A, B) from an orthogonal staircase reduction of the pair "
      "normalized by its Frobenius norms. tolerance is relative to those norms; rank is the "
      "dimension of the controllable subspace; uncontrollable_modes are the eigenvalues of "
      "the unreachable block (the values where the PBH test fails).")
      .def_readonly("rank", &ControllabilityReport::rank)
      .def_readonly("n", &ControllabilityReport::n)
      .def_readonly("tolerance", &ControllabilityReport::tolerance)
      .def_readonly("controllable", &ControllabilityReport::controllable)
      .def_readonly("uncontrollable_modes", &ControllabilityReport::uncontrollable_modes)
      .def("__repr__", [](const ControllabilityReport& r) {
        return "ControllabilityReport(rank=" + std::to_string(r.rank) +
               ", n=" + std::to_string(r.n) +
               ", controllable=" + (r.controllable ? "True" : "False") + ")";
      });

  py::class_<ServoConditionReport>(
      m, "ServoConditionReport",
      "rank [[A, B], [C, 0]] against the required n + p (A, B, C normalized).")
      .def_readonly("rank", &ServoConditionReport::rank)
      .def_readonly("required", &ServoConditionReport::required)
      .def_readonly("tolerance", &ServoConditionReport::tolerance)
      .def_readonly("min_singular_value", &ServoConditionReport::min_singular_value)
      .def_readonly("satisfied", &ServoConditionReport::satisfied);

  m.def(
      "controllability_report",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
        py::gil_scoped_release release;
        return controllability_report(A, B);
      },
      py::arg("A"), py::arg("B"));
  m.def(
      "is_controllable",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
        py::gil_scoped_release release;
        return is_controllable(A, B);
      },
      py::arg("A"), py::arg("B"));
  m.def(
      "servo_condition_report",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C) {
        py::gil_scoped_release release;
        return servo_condition_report(A, B, C);
      },
      py::arg("A"), py::arg("B"), py::arg("C"));
  m.def(
      "servo_condition",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& C) {
        py::gil_scoped_release release;
        return servo_condition(A, B, C);
      },
      py::arg("A"), py::arg("B"), py::arg("C"),
      "rank [[A, B], [C, 0]] == n + p (no transmission zero at the origin).");
  m.def(
      "place",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::VectorXcd& poles) {
        py::gil_scoped_release release;
        return place(A, B, poles);
      },
      py::arg("A"), py::arg("B"), py::arg("poles"),
      "Gain K (m x n) with eig(A - B K) = poles, robust eigenstructure assignment.");
  m.def(
      "lqr",
      [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
         const Eigen::MatrixXd& R) {
        LqrResult r;
        {
          py::gil_scoped_release release;
          r = lqr(A, B, Q, R);
        }
        return py::make_tuple(r.K, r.S, r.E);
      },
      py::arg("A"), py::arg("B"), py::arg("Q"), py::arg("R"),
      "(K, S, E): continuous-time LQR, A^T S + S A - S B R^-1 B^T S + Q = 0, K = R^-1 B^T S.");
}

}  // namespace uavform::bindings
