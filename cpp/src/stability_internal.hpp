// Internal helpers shared by the stability analysis of stability.hpp
// (stability_linearization.cpp, laplacian_spectrum.cpp, stability.cpp; docs/stability.md):
// the error and number formatting of its messages and the eigenvalues of a real matrix.
// Not installed and not part of the public API.
#pragma once

#include <Eigen/Eigenvalues>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace uavform::stability_internal {

using Complex = std::complex<double>;

[[noreturn]] inline void bad(const std::string& msg) {
  throw std::invalid_argument("stability: " + msg);
}

inline std::string num(double v, int precision = 6) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

// Real or complex eigenvalues of a real matrix.
inline Eigen::VectorXcd eig_real(const Eigen::Ref<const Eigen::MatrixXd>& a) {
  if (a.rows() == 0) return {};
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("stability: eigensolver failed");
  return es.eigenvalues();
}

}  // namespace uavform::stability_internal
