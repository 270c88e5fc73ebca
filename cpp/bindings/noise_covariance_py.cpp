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
