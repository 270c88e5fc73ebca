// LQR, the alternative inner-loop design (docs/inner_loop.md).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "place_test_support.hpp"
#include "uavform/place.hpp"

using namespace uavform;
using namespace uavform::place_test;

namespace {

double riccati_relative_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                 const MatrixXd& R, const MatrixXd& S) {
  const MatrixXd G = B * R.llt().solve(B.transpose());
  const MatrixXd res = A.transpose() * S + S * A - S * G * S + Q;
  const double scale = Q.norm() + 2.0 * A.norm() * S.norm() + G.norm() * S.squaredNorm();
  return res.norm() / scale;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// LQR
// ---------------------------------------------------------------------------------------

TEST(LqrTest, ScalarAndDoubleIntegratorClosedForms) {
  // Scalar: 2 a s - s^2 b^2 / r + q = 0  =>  s = r (a + sqrt(a^2 + b^2 q / r)) / b^2.
  for (double a : {-2.0, 0.0, 3.0}) {
    const double b = 1.5, q = 2.0, r = 0.5;
    const LqrResult res = lqr(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b),
                              MatrixXd::Constant(1, 1, q), MatrixXd::Constant(1, 1, r));
    const double s = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
    EXPECT_NEAR(res.S(0, 0), s, 1e-14 * s);
    EXPECT_NEAR(res.K(0, 0), b * s / r, 1e-14 * s);
    EXPECT_NEAR(res.E[0].real(), a - b * b * s / r, 1e-13);
  }
  // x'' = u, Q = I, R = 1: S = [[sqrt3, 1], [1, sqrt3]], K = [1, sqrt3].
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  const LqrResult res = lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  const double r3 = std::sqrt(3.0);
  MatrixXd S(2, 2);
  S << r3, 1, 1, r3;
  EXPECT_LT((res.S - S).norm(), 1e-14);
  EXPECT_NEAR(res.K(0, 0), 1.0, 1e-14);
  EXPECT_NEAR(res.K(0, 1), r3, 1e-14);
}

TEST(LqrTest, TwoHundredRandomSystems) {
  std::mt19937_64 rng(31);
  double worst = 0.0;
  for (int t = 0; t < 220; ++t) {
    const int n = 1 + t % 12;
    const int m = 1 + (t / 12) % std::min(4, n);
    const int p = 1 + (t / 7) % n;
    MatrixXd A = randn(rng, n, n), B = randn(rng, n, m);
    const MatrixXd Cq = randn(rng, p, n), Mr = randn(rng, m, m);
    const MatrixXd Q = Cq.transpose() * Cq;  // PSD, rank p
    const MatrixXd R = Mr * Mr.transpose() + 0.1 * MatrixXd::Identity(m, m);
    if (t % 5 == 0) {  // stabilizable but not controllable: hide a stable mode
      MatrixXd A22 = MatrixXd::Constant(1, 1, -0.5 - t % 3);
      if (n >= 2) {
        const Uncontrollable s = make_uncontrollable(rng, n, m, A22);
        A = s.A;
        B = s.B;
        EXPECT_FALSE(is_controllable(A, B));
      }
    }
    const LqrResult res = lqr(A, B, Q, R);
    const double rel = riccati_relative_residual(A, B, Q, R, res.S);
    worst = std::max(worst, rel);
    EXPECT_LT(rel, 1e-13) << "t=" << t;
    EXPECT_LT((res.S - res.S.transpose()).norm(), 1e-14 * res.S.norm());
    const Eigen::VectorXd se = Eigen::SelfAdjointEigenSolver<MatrixXd>(res.S).eigenvalues();
    EXPECT_GT(se[0], -1e-12 * std::max(1.0, se[n - 1])) << "t=" << t;
    const VectorXcd E = eig(A - B * res.K);
    for (Eigen::Index i = 0; i < n; ++i) EXPECT_LT(E[i].real(), 0.0) << "t=" << t;
    EXPECT_LT(max_pole_error(res.E, E), 1e-10);
  }
  RecordProperty("max_riccati_relative_residual", std::to_string(worst));
}

TEST(LqrTest, StableSystemWithZeroWeightNeedsNoControl) {
  MatrixXd A(2, 2);
  A << -1, 2, 0, -3;
  const LqrResult res =
      lqr(A, MatrixXd::Ones(2, 1), MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1));
  EXPECT_LT(res.S.norm(), 1e-14);
  EXPECT_LT(res.K.norm(), 1e-14);
}

TEST(LqrTest, Errors) {
  std::mt19937_64 rng(32);
  const MatrixXd A = randn(rng, 3, 3), B = randn(rng, 3, 2);
  const MatrixXd Q = MatrixXd::Identity(3, 3), R = MatrixXd::Identity(2, 2);
  auto invalid = [](const std::function<void()>& f) {
    return message_of<std::invalid_argument>(f);
  };
  EXPECT_EQ(invalid([&] { lqr(A, B, MatrixXd::Identity(2, 2), R); }).rfind("Q: expected 3x3", 0),
            0u);
  EXPECT_EQ(invalid([&] { lqr(A, B, Q, MatrixXd::Identity(3, 3)); }).rfind("R: expected 2x2", 0),
            0u);
  EXPECT_EQ(invalid([&] { lqr(A.leftCols(2), B, Q, R); }).rfind("A: ", 0), 0u);
  EXPECT_EQ(invalid([&] { lqr(A, B.topRows(2), Q, R); }).rfind("B: ", 0), 0u);
  MatrixXd Qn = Q;
  Qn(2, 2) = NAN;
  EXPECT_EQ(invalid([&] { lqr(A, B, Qn, R); }).rfind("Q: entry (2, 2) is not finite", 0), 0u);
  MatrixXd Qa = Q;
  Qa(0, 1) = 0.5;
  EXPECT_EQ(invalid([&] { lqr(A, B, Qa, R); }).rfind("Q: expected a symmetric matrix", 0), 0u);
  MatrixXd Qneg = Q;
  Qneg(1, 1) = -0.1;
  EXPECT_EQ(invalid([&] { lqr(A, B, Qneg, R); }).rfind("Q: expected a positive semidefinite", 0),
            0u);
  MatrixXd Rsing(2, 2);
  Rsing << 1, 1, 1, 1;
  EXPECT_EQ(invalid([&] { lqr(A, B, Q, Rsing); }).rfind("R: expected a positive definite", 0), 0u);
  EXPECT_EQ(invalid([&] { lqr(A, B, Q, -R); }).rfind("R: expected a positive definite", 0), 0u);

  // An unstable mode that B cannot reach.
  MatrixXd A22(1, 1);
  A22 << 0.7;
  const Uncontrollable s = make_uncontrollable(rng, 4, 1, A22);
  const std::string msg = message_of<ControllabilityError>(
      [&] { lqr(s.A, s.B, MatrixXd::Identity(4, 4), MatrixXd::Identity(1, 1)); });
  EXPECT_NE(msg.find("not stabilizable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.7"), std::string::npos) << msg;

  // An undamped oscillator that Q does not see: no stabilizing solution.
  MatrixXd Ao(2, 2), Bo(2, 1);
  Ao << 0, 1, -1, 0;
  Bo << 0, 1;
  const std::string msg2 = message_of<ControllabilityError>(
      [&] { lqr(Ao, Bo, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1)); });
  EXPECT_NE(msg2.find("imaginary axis"), std::string::npos) << msg2;

  // The same oscillator hidden from Q inside a larger system: the Hamiltonian's double
  // eigenvalue at +-2j is split by rounding (~1e-9 here), which must not pass for a
  // stabilizing solution.
  for (int t = 0; t < 10; ++t) {
    MatrixXd A0(4, 4);
    A0 << 0, 2, 0, 0, -2, 0, 0, 0, 0, 0, -1, 1, 0, 0, 0, -3;
    A0.topRightCorner(2, 2) = randn(rng, 2, 2);  // observed states drive the oscillator
    const MatrixXd T = random_orthogonal(rng, 4);
    const MatrixXd Ah = T * A0 * T.transpose();
    const MatrixXd c = Eigen::RowVector4d(0, 0, 1, 0) * T.transpose();
    const std::string m3 = message_of<ControllabilityError>(
        [&] { lqr(Ah, randn(rng, 4, 1), c.transpose() * c, MatrixXd::Identity(1, 1)); });
    EXPECT_NE(m3.find("imaginary axis"), std::string::npos) << m3;
  }
}

TEST(LqrTest, BadlyScaledWeights) {
  // ||Q|| / ||B R^-1 B^T|| = 1e16: the Hamiltonian is balanced before the Schur step.
  std::mt19937_64 rng(33);
  for (int t = 0; t < 10; ++t) {
    const int n = 3 + t % 5, m = 1 + t % 2;
    const MatrixXd A = randn(rng, n, n), B = randn(rng, n, m);
    const MatrixXd Q = 1e8 * MatrixXd::Identity(n, n), R = 1e8 * MatrixXd::Identity(m, m);
    const LqrResult res = lqr(A, B, Q, R);
    EXPECT_LT(riccati_relative_residual(A, B, Q, R, res.S), 1e-14) << t;
    const VectorXcd E = eig(A - B * res.K);
    for (Eigen::Index i = 0; i < n; ++i) EXPECT_LT(E[i].real(), 0.0) << t;
  }
}
