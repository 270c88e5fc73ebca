// Controllability and servo-condition checks, Eq. (18) (docs/inner_loop.md).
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

// Smallest singular value of the PBH matrix [A - lambda I, B], relative to ||[A, B]||.
double pbh_margin(const MatrixXd& A, const MatrixXd& B, Cplx lambda) {
  const Eigen::Index n = A.rows();
  Eigen::MatrixXcd M(n, n + B.cols());
  M << A.cast<Cplx>() - lambda * Eigen::MatrixXcd::Identity(n, n), B.cast<Cplx>();
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(M).singularValues();
  MatrixXd AB(n, n + B.cols());
  AB << A, B;
  return s[n - 1] / AB.norm();
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Controllability and the servo condition
// ---------------------------------------------------------------------------------------

TEST(ControllabilityTest, RandomPairsAreControllable) {
  std::mt19937_64 rng(11);
  for (int t = 0; t < 100; ++t) {
    const int n = 1 + t % 12, m = 1 + t % 4;
    const MatrixXd A = randn(rng, n, n), B = randn(rng, n, m);
    const ControllabilityReport rep = controllability_report(A, B);
    EXPECT_EQ(rep.n, n);
    EXPECT_EQ(rep.rank, n);
    EXPECT_TRUE(rep.controllable);
    EXPECT_EQ(rep.uncontrollable_modes.size(), 0);
    EXPECT_TRUE(is_controllable(A, B));
  }
}

TEST(ControllabilityTest, HiddenModesAreFoundAndFailPbh) {
  std::mt19937_64 rng(12);
  MatrixXd A22(3, 3);
  A22 << 0.5, 2.0, 0.0, -2.0, 0.5, 0.0, 0.0, 0.0, -3.0;  // 0.5 +- 2j and -3
  const std::vector<Cplx> hidden = {{0.5, 2.0}, {0.5, -2.0}, {-3.0, 0.0}};
  for (int t = 0; t < 20; ++t) {
    const int n = 4 + t % 6, m = 1 + t % 3;
    const Uncontrollable s = make_uncontrollable(rng, n, m, A22);
    const ControllabilityReport rep = controllability_report(s.A, s.B);
    EXPECT_EQ(rep.rank, n - 3);
    EXPECT_FALSE(rep.controllable);
    EXPECT_FALSE(is_controllable(s.A, s.B));
    ASSERT_EQ(rep.uncontrollable_modes.size(), 3);
    EXPECT_LT(max_pole_error(VectorXcd::Map(hidden.data(), 3), rep.uncontrollable_modes), 1e-9);
    // PBH: rank [A - lambda I, B] < n exactly at the reported modes, full at the others.
    for (Eigen::Index i = 0; i < 3; ++i)
      EXPECT_LT(pbh_margin(s.A, s.B, rep.uncontrollable_modes[i]), 1e-13);
    const VectorXcd all = eig(s.A);
    for (Eigen::Index i = 0; i < all.size(); ++i) {
      bool is_hidden = false;
      for (const Cplx& h : hidden) is_hidden |= std::abs(all[i] - h) < 1e-8;
      if (!is_hidden) {
        EXPECT_GT(pbh_margin(s.A, s.B, all[i]), 1e-8);
      }
    }
  }
}

TEST(ControllabilityTest, RepeatedEigenvalueCountedWithMultiplicity) {
  // A = I: B = e1 reaches one direction; the mode 1 is uncontrollable twice. A PBH test on
  // eig(A) alone sees the value 1 three times and cannot tell which copy is reached.
  const MatrixXd A = MatrixXd::Identity(3, 3);
  const MatrixXd B = Eigen::VectorXd::Unit(3, 0);
  const ControllabilityReport rep = controllability_report(A, B);
  EXPECT_EQ(rep.rank, 1);
  ASSERT_EQ(rep.uncontrollable_modes.size(), 2);
  for (Eigen::Index i = 0; i < 2; ++i)
    EXPECT_NEAR(std::abs(rep.uncontrollable_modes[i] - 1.0), 0.0, 1e-15);
}

TEST(ControllabilityTest, HighOrderChainWithoutPowersOfA) {
  // diag(1..20) with b = ones is controllable (distinct modes, every one excited) but its
  // controllability matrix is a Vandermonde matrix with condition number ~1e30, whose
  // numerical rank is far below 20.
  const int n = 20;
  MatrixXd A = MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) A(i, i) = i + 1.0;
  const MatrixXd B = MatrixXd::Ones(n, 1);
  MatrixXd ctrb(n, n);
  ctrb.col(0) = B;
  for (int k = 1; k < n; ++k) ctrb.col(k) = A * ctrb.col(k - 1);
  const Eigen::VectorXd s = Eigen::JacobiSVD<MatrixXd>(ctrb).singularValues();
  EXPECT_LT(s[n - 1] / s[0], 1e-20);  // hopeless by powers of A
  const ControllabilityReport rep = controllability_report(A, B);
  EXPECT_EQ(rep.rank, n);
  EXPECT_TRUE(rep.controllable);
}

TEST(ControllabilityTest, VerdictIsScaleInvariant) {
  std::mt19937_64 rng(13);
  const Uncontrollable s = make_uncontrollable(rng, 6, 2, MatrixXd::Constant(1, 1, -1.0));
  const MatrixXd A = randn(rng, 6, 6), B = randn(rng, 6, 2);
  for (double a : {1e-8, 1.0, 1e8})
    for (double b : {1e-8, 1.0, 1e8}) {
      EXPECT_TRUE(is_controllable(a * A, b * B)) << a << " " << b;
      const ControllabilityReport rep = controllability_report(a * s.A, b * s.B);
      EXPECT_EQ(rep.rank, 5) << a << " " << b;
      ASSERT_EQ(rep.uncontrollable_modes.size(), 1);
      EXPECT_NEAR(rep.uncontrollable_modes[0].real() / a, -1.0, 1e-9);
    }
}

TEST(ControllabilityTest, ZeroInputIsUncontrollable) {
  const MatrixXd A = MatrixXd::Identity(2, 2) * 2.0;
  const ControllabilityReport rep = controllability_report(A, MatrixXd::Zero(2, 1));
  EXPECT_EQ(rep.rank, 0);
  EXPECT_EQ(rep.uncontrollable_modes.size(), 2);
}

TEST(ControllabilityTest, BadInputs) {
  const MatrixXd A = MatrixXd::Identity(3, 3);
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              controllability_report(MatrixXd(3, 2), MatrixXd(3, 1));
            }).find("A: expected a non-empty square matrix, got 3x2"),
            std::string::npos);
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              is_controllable(A, MatrixXd::Ones(2, 1));
            }).find("B: expected 3 rows"),
            std::string::npos);
  MatrixXd An = A;
  An(1, 2) = NAN;
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              is_controllable(An, MatrixXd::Ones(3, 1));
            }).find("A: entry (1, 2) is not finite"),
            std::string::npos);
}

TEST(ControllabilityTest, ServoCondition) {
  std::mt19937_64 rng(14);
  for (int t = 0; t < 30; ++t) {
    const int n = 2 + t % 8, m = 1 + t % 3, p = 1 + (t / 3) % std::min(m, n);
    const MatrixXd A = randn(rng, n, n), B = randn(rng, n, m), C = randn(rng, p, n);
    const ServoConditionReport rep = servo_condition_report(A, B, C);
    EXPECT_TRUE(rep.satisfied) << t;
    EXPECT_EQ(rep.rank, n + p);
    EXPECT_EQ(rep.required, n + p);
    EXPECT_TRUE(servo_condition(A, B, C));
    // A zero at the origin: for SISO, det [[A, b], [c, 0]] = -det(A) c A^-1 b, so a c
    // orthogonal to A^-1 b violates the condition.
    const MatrixXd b = B.col(0);
    const Eigen::VectorXd w = A.lu().solve(b);
    MatrixXd c = randn(rng, 1, n);
    c -= (c * w)(0, 0) / w.squaredNorm() * w.transpose();
    EXPECT_FALSE(servo_condition(A, b, c)) << t;
    EXPECT_EQ(servo_condition_report(A, b, c).rank, n);
  }
  // More outputs than inputs can never be tracked independently.
  const MatrixXd A = randn(rng, 4, 4);
  EXPECT_FALSE(servo_condition(A, randn(rng, 4, 1), randn(rng, 2, 4)));
  EXPECT_NE(message_of<std::invalid_argument>([&] {
              servo_condition(A, randn(rng, 4, 1), randn(rng, 1, 3));
            }).find("C: expected a non-empty matrix with 4 columns"),
            std::string::npos);
}

TEST(ControllabilityTest, PaperAugmentationNeedsServoCondition) {
  // An integrator on the output of a plant with a zero at the origin cannot be stabilized:
  // the augmented pair [[A, 0], [C, 0]], [[B], [0]] loses controllability exactly when the
  // servo condition fails.
  std::mt19937_64 rng(15);
  const int n = 5;
  const MatrixXd A = randn(rng, n, n), B = randn(rng, n, 1);
  const Eigen::VectorXd w = A.lu().solve(B);
  MatrixXd C = randn(rng, 1, n);
  auto augmented_controllable = [&](const MatrixXd& Cc) {
    MatrixXd Aa = MatrixXd::Zero(n + 1, n + 1), Ba = MatrixXd::Zero(n + 1, 1);
    Aa.topLeftCorner(n, n) = A;
    Aa.bottomLeftCorner(1, n) = Cc;
    Ba.topRows(n) = B;
    return is_controllable(Aa, Ba);
  };
  EXPECT_TRUE(servo_condition(A, B, C));
  EXPECT_TRUE(augmented_controllable(C));
  C -= (C * w)(0, 0) / w.squaredNorm() * w.transpose();
  EXPECT_FALSE(servo_condition(A, B, C));
  EXPECT_FALSE(augmented_controllable(C));
}
