// Internal helpers shared by the inner-loop design routines of place.hpp
// (controllability.cpp, place.cpp, lqr.cpp; docs/inner_loop.md): the argument checks, the
// formatting of numbers in messages and the orthogonal staircase form. Not installed and
// not part of the public API.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "uavform/place.hpp"

namespace uavform::place_internal {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using CMat = Eigen::MatrixXcd;
using CVec = Eigen::VectorXcd;
using Cplx = std::complex<double>;
using MatRef = Eigen::Ref<const Eigen::MatrixXd>;

inline constexpr double kEps = std::numeric_limits<double>::epsilon();

// ---------------------------------------------------------------------------------------
// Formatting and argument checks
// ---------------------------------------------------------------------------------------

inline std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Python's spelling of a complex number, so messages read the same from both sides.
inline std::string num(Cplx z) {
  if (z.imag() == 0.0) return num(z.real());
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.6g%+.6gj)", z.real(), z.imag());
  return buf;
}

inline std::string list(const CVec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

inline std::string shape(const MatRef& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

inline void check_finite(const char* name, const MatRef& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        throw std::invalid_argument(std::string(name) + ": entry (" + std::to_string(i) + ", " +
                                    std::to_string(j) + ") is not finite (" + num(M(i, j)) + ")");
}

// A square non-empty n x n, B n x m with m >= 1, both finite.
inline void check_pair(const MatRef& A, const MatRef& B) {
  if (A.rows() == 0 || A.rows() != A.cols())
    throw std::invalid_argument("A: expected a non-empty square matrix, got " + shape(A));
  if (B.rows() != A.rows())
    throw std::invalid_argument("B: expected " + std::to_string(A.rows()) + " rows (A is " +
                                shape(A) + "), got " + shape(B));
  if (B.cols() == 0)
    throw std::invalid_argument("B: expected at least one column, got " + shape(B));
  check_finite("A", A);
  check_finite("B", B);
}

inline double norm_or_one(const MatRef& M) {
  const double v = M.norm();
  return v > 0.0 ? v : 1.0;
}

// The orthogonal staircase form of (A, B): see staircase() in controllability.cpp.
struct Staircase {
  int rank = 0;      // dimension of the controllable subspace
  double tol = 0;    // relative tolerance used for every block
  double scale = 1;  // ||A||_F (or 1): the uncontrollable modes are scale * eig(A_uu)
  Mat At;            // Q^T (A / scale) Q
};

Staircase staircase(const MatRef& A, const MatRef& B);

// Eigenvalues of a real matrix (empty for an empty one).
CVec eigenvalues(const Mat& M);

// The controllability report of an n-state pair from its staircase form.
ControllabilityReport report_from(const Staircase& s, Eigen::Index n);

}  // namespace uavform::place_internal
