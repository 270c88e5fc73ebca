// Bindings for noise_covariance.hpp: NotStableError, consensus_state, noise_covariance.
// The computation runs with the GIL released.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/noise_covariance.hpp"

namespace py = pybind11;

namespace uavform::bindings {

void bind_noise_covariance(py::module_& m) {
  py::register_exception<NotStableError>(m, "NotStableError", PyExc_ValueError);

  py::enum_<NoiseCovarianceMethod>(m, "NoiseCovarianceMethod")
      .value("auto", NoiseCovarianceMethod::kAuto)
      .value("dense", NoiseCovarianceMethod::kDense)
      .value("decomposed", NoiseCovarianceMethod::kDecomposed);

  py::class_<NoiseCovariance>(m, "NoiseCovariance",
                              "Steady-state slot-error covariance (noise_covariance.hpp).")
      .def_readonly("uav", &NoiseCovariance::uav)
      .def_readonly("slot", &NoiseCovariance::slot)
      .def_readonly("course", &NoiseCovariance::course)
      .def_readonly("spectral_radius", &NoiseCovariance::spectral_radius)
      .def_readonly("iterations", &NoiseCovariance::iterations)
      .def_readonly("residual", &NoiseCovariance::residual)
      .def_readonly("states", &NoiseCovariance::states)
      .def_readonly("method", &NoiseCovariance::method);

  py::class_<NoiseLoopParts>(m, "NoiseLoopParts",
                             "One UAV's share of the sampled noise loop (noise_covariance.hpp).")
      .def_readonly("F", &NoiseLoopParts::F)
      .def_readonly("M", &NoiseLoopParts::M)
      .def_readonly("M_leader", &NoiseLoopParts::M_leader)
      .def_readonly("local", &NoiseLoopParts::local)
      .def_readonly("coupled", &NoiseLoopParts::coupled)
      .def_readonly("leader", &NoiseLoopParts::leader)
      .def_readonly("C_p", &NoiseLoopParts::C_p)
      .def_readonly("rigid_basis", &NoiseLoopParts::rigid_basis)
      .def_readonly("position_std", &NoiseLoopParts::position_std)
      .def_readonly("velocity_std", &NoiseLoopParts::velocity_std)
      .def_readonly("shaped", &NoiseLoopParts::shaped)
      .def_readonly("common", &NoiseLoopParts::common)
      .def_readonly("phi", &NoiseLoopParts::phi)
      .def_readonly("drive", &NoiseLoopParts::drive)
      .def_readonly("indep_weight", &NoiseLoopParts::indep_weight)
      .def_readonly("common_weight", &NoiseLoopParts::common_weight);

  m.def(
      "noise_loop_parts",
      [](const ScenarioSpec& s, double course) {
        py::gil_scoped_release release;
        return noise_loop_parts(s, course);
      },
      py::arg("spec"), py::arg("course") = 0.0,
      "One UAV's share of the sampled noise loop at `course`.");
  m.def(
      "consensus_state",
      [](const ScenarioSpec& s) {
        py::gil_scoped_release release;
        return consensus_state(s);
      },
      py::arg("spec"), "(V, γ, χ) predicted by the linear analysis (Laplacian left null vector).");
  m.def(
      "noise_covariance",
      [](const ScenarioSpec& s, double course, NoiseCovarianceMethod method, bool joint,
         int max_iterations) {
        NoiseCovarianceOptions opt;
        opt.course = course;
        opt.method = method;
        opt.joint = joint;
        opt.max_iterations = max_iterations;
        py::gil_scoped_release release;
        return noise_covariance(s, opt);
      },
      py::arg("spec"), py::arg("course") = 0.0, py::arg("method") = NoiseCovarianceMethod::kAuto,
      py::arg("joint") = true, py::arg("max_iterations") = 100);
}

}  // namespace uavform::bindings
