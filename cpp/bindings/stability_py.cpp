// Bindings for stability.hpp: the per-UAV linearization, the formation matrix, the
// Laplacian spectrum, the direct / decomposed analysis, margins, critical γ, and the
// Yu–Chen–Cao bound. Inputs are converted while holding the GIL; the computations run
// with it released.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "uavform/stability.hpp"

namespace py = pybind11;

namespace uavform::bindings {

namespace {
// LAPACK through numpy and scipy for the large eigenproblems (measured about 6× faster than
// Eigen for a nonsymmetric 1000 × 1000 matrix, bench/bench_stability.py); small ones stay
// in Eigen to avoid taking the GIL. Called with the GIL released.
DenseEigenvalues lapack_solver(bool enabled) {
  if (!enabled) return {};
  return [](const Eigen::MatrixXd& a, bool symmetric) -> Eigen::VectorXcd {
    if (a.rows() < 64) return dense_eigenvalues(a, symmetric);
    py::gil_scoped_acquire gil;
    // uavform/_spectrum.py: a symmetric block with a narrow band (in reverse Cuthill–McKee
    // order) by the band solver, every other by numpy's dense solvers.
    const py::object e = py::module_::import("uavform._spectrum").attr("eigenvalues")(a, symmetric);
    return e.cast<Eigen::VectorXcd>();
  };
}
}  // namespace

void bind_stability(py::module_& m) {
  py::enum_<StabilityMethod>(m, "StabilityMethod")
      .value("decomposed", StabilityMethod::kDecomposed)
      .value("direct", StabilityMethod::kDirect);

  py::class_<UavLinearization>(m, "UavLinearization",
                               "One UAV's linearized closed loop (see docs/stability.md).")
      .def_readonly("A", &UavLinearization::A)
      .def_readonly("B_a", &UavLinearization::B_a)
      .def_readonly("B_e", &UavLinearization::B_e)
      .def_readonly("C_p", &UavLinearization::C_p)
      .def_readonly("C_g", &UavLinearization::C_g)
      .def_readonly("C_v", &UavLinearization::C_v)
      .def_readonly("M0", &UavLinearization::M0)
      .def_readonly("M1", &UavLinearization::M1)
      .def_readonly("H", &UavLinearization::H)
      .def_readonly("G", &UavLinearization::G)
      .def_readonly("rigid_basis", &UavLinearization::rigid_basis)
      .def_readonly("K_u", &UavLinearization::K_u)
      .def_readonly("state_names", &UavLinearization::state_names)
      .def_readonly("position_offset", &UavLinearization::position_offset)
      .def_readonly("reference_offset", &UavLinearization::reference_offset)
      .def_readonly("course", &UavLinearization::course)
      .def_readonly("gamma", &UavLinearization::gamma)
      .def("M", &UavLinearization::M, py::arg("gamma"), "M(γ) = M0 + γ M1");

  py::class_<SampledLinearization>(m, "SampledLinearization",
                                   "The simulator's sampled loop x+ = F x + B_a a + B_e e.")
      .def_readonly("dt", &SampledLinearization::dt)
      .def_readonly("F", &SampledLinearization::F)
      .def_readonly("B_a", &SampledLinearization::B_a)
      .def_readonly("B_e", &SampledLinearization::B_e)
      .def_readonly("M0", &SampledLinearization::M0)
      .def_readonly("M1", &SampledLinearization::M1)
      .def("M", &SampledLinearization::M, py::arg("gamma"));

  py::class_<LaplacianSpectrum>(m, "LaplacianSpectrum")
      .def_readonly("eigenvalues", &LaplacianSpectrum::eigenvalues)
      .def_readonly("zero_count", &LaplacianSpectrum::zero_count)
      .def_readonly("source_components", &LaplacianSpectrum::source_components)
      .def_readonly("symmetric", &LaplacianSpectrum::symmetric);

  py::class_<StabilityResult>(m, "StabilityResult")
      .def_readonly("method", &StabilityResult::method)
      .def_readonly("sampled", &StabilityResult::sampled)
      .def_readonly("dt", &StabilityResult::dt)
      .def_readonly("stable", &StabilityResult::stable)
      .def_readonly("has_spanning_tree", &StabilityResult::has_spanning_tree)
      .def_readonly("marginal", &StabilityResult::marginal)
      .def_readonly("max_real_part", &StabilityResult::max_real_part)
      .def_readonly("spectral_radius", &StabilityResult::spectral_radius)
      .def_readonly("tolerance", &StabilityResult::tolerance)
      .def_readonly("eigenvalues", &StabilityResult::eigenvalues)
      .def_readonly("rigid_motion_eigenvalues", &StabilityResult::rigid_motion_eigenvalues)
      .def_readonly("laplacian_index", &StabilityResult::laplacian_index)
      .def_readonly("laplacian_eigenvalues", &StabilityResult::laplacian_eigenvalues)
      .def_readonly("laplacian_zero_count", &StabilityResult::laplacian_zero_count)
      .def_readonly("spanning_tree_roots", &StabilityResult::spanning_tree_roots)
      .def_readonly("critical_eigenvalue", &StabilityResult::critical_eigenvalue)
      .def_readonly("critical_laplacian_index", &StabilityResult::critical_laplacian_index)
      .def_readonly("deflation_residual", &StabilityResult::deflation_residual)
      .def_readonly("states_per_uav", &StabilityResult::states_per_uav)
      .def_readonly("reason", &StabilityResult::reason);

  m.attr("RIGID_MOTION_COUNT") = kRigidMotionCount;

  m.def(
      "linearize_uav",
      [](const ScenarioSpec& s, double course) {
        py::gil_scoped_release release;
        return linearize_uav(s, course);
      },
      py::arg("spec"), py::arg("course") = 0.0);
  m.def(
      "sample_uav",
      [](const ScenarioSpec& s, double course) {
        py::gil_scoped_release release;
        return sample_uav(linearize_uav(s, course), s);
      },
      py::arg("spec"), py::arg("course") = 0.0);
  m.def(
      "formation_matrix",
      [](const ScenarioSpec& s, double course) {
        py::gil_scoped_release release;
        return formation_matrix(linearize_uav(s, course), s.topology, s.gamma);
      },
      py::arg("spec"), py::arg("course") = 0.0, "A_all = I ⊗ A − L ⊗ M(γ) (dense).");
  m.def(
      "laplacian_spectrum",
      [](const Topology& g, bool lapack) {
        const DenseEigenvalues solver = lapack_solver(lapack);
        py::gil_scoped_release release;
        return laplacian_spectrum(g, solver);
      },
      py::arg("topology"), py::arg("lapack") = true);
  m.def(
      "analyze_stability",
      [](const ScenarioSpec& s, StabilityMethod method, double course, double tolerance,
         bool sampled, bool lapack) {
        StabilityOptions o;
        o.course = course;
        o.tolerance = tolerance;
        o.sampled = sampled;
        o.dense_solver = lapack_solver(lapack);
        py::gil_scoped_release release;
        return analyze_stability(s, method, o);
      },
      py::arg("spec"), py::arg("method") = StabilityMethod::kDecomposed, py::arg("course") = 0.0,
      py::arg("tolerance") = 1e-9, py::arg("sampled") = false, py::arg("lapack") = true,
      "lapack: large dense eigenproblems through numpy's LAPACK (else Eigen).");
  m.def(
      "stability_margins",
      [](const ScenarioSpec& s, const Eigen::VectorXd& gammas, const Eigen::VectorXd& scales,
         double course, double tolerance, bool sampled) {
        StabilityOptions o;
        o.course = course;
        o.tolerance = tolerance;
        o.sampled = sampled;
        o.dense_solver = lapack_solver(true);
        py::gil_scoped_release release;
        return stability_margins(s, gammas, scales, o);
      },
      py::arg("spec"), py::arg("gammas"), py::arg("scales"), py::arg("course") = 0.0,
      py::arg("tolerance") = 1e-9, py::arg("sampled") = false,
      "Margins, rows = gammas, columns = weight scales.");
  m.def(
      "critical_gamma",
      [](const ScenarioSpec& s, double low, double high, int samples, double xtol, double course,
         double tolerance, bool sampled) {
        CriticalGammaOptions o;
        o.samples = samples;
        o.xtol = xtol;
        o.stability.course = course;
        o.stability.tolerance = tolerance;
        o.stability.sampled = sampled;
        o.stability.dense_solver = lapack_solver(true);
        py::gil_scoped_release release;
        return critical_gamma(s, low, high, o);
      },
      py::arg("spec"), py::arg("low"), py::arg("high"), py::arg("samples") = 201,
      py::arg("xtol") = 1e-6, py::arg("course") = 0.0, py::arg("tolerance") = 1e-9,
      py::arg("sampled") = false);
  m.def(
      "critical_leader_gain",
      [](const ScenarioSpec& s, double high, int samples, double xtol, double tolerance,
         bool sampled) {
        CriticalGammaOptions o;
        o.samples = samples;
        o.xtol = xtol;
        o.stability.tolerance = tolerance;
        o.stability.sampled = sampled;
        py::gil_scoped_release release;
        return critical_leader_gain(s, high, o);
      },
      py::arg("spec"), py::arg("high"), py::arg("samples") = 201, py::arg("xtol") = 1e-6,
      py::arg("tolerance") = 1e-9, py::arg("sampled") = false);
  m.def(
      "consensus_condition",
      [](const Topology& g) {
        const DenseEigenvalues solver = lapack_solver(true);
        py::gil_scoped_release release;
        return consensus_condition(g, solver);
      },
      py::arg("topology"));
}

}  // namespace uavform::bindings
