// Shared helpers of the inner-loop design tests (controllability_test.cpp, place_test.cpp,
// lqr_test.cpp; docs/inner_loop.md): random systems, systems with hidden modes, pole
// matching and exception messages.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "uavform/place.hpp"

namespace uavform::place_test {

using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Cplx = std::complex<double>;

inline MatrixXd randn(std::mt19937_64& rng, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> nd;
  MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = nd(rng);
  return M;
}

inline MatrixXd random_orthogonal(std::mt19937_64& rng, Eigen::Index n) {
  return Eigen::HouseholderQR<MatrixXd>(randn(rng, n, n)).householderQ() * MatrixXd::Identity(n, n);
}

// Largest relative distance from a requested pole to its greedily matched eigenvalue.
inline double max_pole_error(const VectorXcd& want, const VectorXcd& got) {
  std::vector<bool> used(static_cast<std::size_t>(got.size()), false);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    Eigen::Index best = -1;
    double dist = INFINITY;
    for (Eigen::Index j = 0; j < got.size(); ++j)
      if (!used[static_cast<std::size_t>(j)] && std::abs(got[j] - want[i]) < dist) {
        dist = std::abs(got[j] - want[i]);
        best = j;
      }
    used[static_cast<std::size_t>(best)] = true;
    worst = std::max(worst, dist / std::max(std::abs(want[i]), 1e-300));
  }
  return worst;
}

inline VectorXcd eig(const MatrixXd& M) {
  return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues();
}

// A = T [[A11, A12], [0, A22]] T^-1, B = T [B1; 0] with T orthogonal: the modes of A22
// are uncontrollable, everything else (generically) controllable.
struct Uncontrollable {
  MatrixXd A, B;
};
inline Uncontrollable make_uncontrollable(std::mt19937_64& rng, int n, int m, const MatrixXd& A22) {
  const Eigen::Index u = A22.rows(), c = n - u;
  MatrixXd At = randn(rng, n, n);
  At.bottomLeftCorner(u, c).setZero();
  At.bottomRightCorner(u, u) = A22;
  MatrixXd Bt = randn(rng, n, m);
  Bt.bottomRows(u).setZero();
  const MatrixXd T = random_orthogonal(rng, n);
  return {T * At * T.transpose(), T * Bt};
}

template <typename E>
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "<no exception>";
}

}  // namespace uavform::place_test
