// Robust pole placement for the gains of Eq. (19) (docs/inner_loop.md).
#include "uavform/place.hpp"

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

using namespace uavform;
using namespace uavform::place_test;

namespace {

// n poles in the left half plane, pairwise (and from every conjugate) at least `sep`
// apart, with a random number of complex pairs. Sequential sampling can jam, so a draw
// that keeps failing starts over.
VectorXcd random_poles(std::mt19937_64& rng, int n, double sep = 0.3) {
  std::uniform_real_distribution<double> re(-6.0, -0.5), im(0.5, 3.0);
  const int pairs = std::uniform_int_distribution<int>(0, n / 2)(rng);
  std::vector<Cplx> p;
  auto far = [&p, sep](Cplx z) {
    for (const Cplx& q : p)
      if (std::abs(q - z) < sep) return false;
    return true;
  };
  for (int misses = 0; static_cast<int>(p.size()) < n;) {
    if (misses > 200) {
      p.clear();
      misses = 0;
    }
    const bool pair = static_cast<int>(p.size()) < 2 * pairs;
    const Cplx z(re(rng), pair ? im(rng) : 0.0);
    if (far(z) && far(std::conj(z))) {
      p.push_back(z);
      if (pair) p.push_back(std::conj(z));
    } else {
      ++misses;
    }
  }
  std::shuffle(p.begin(), p.end(), rng);
  VectorXcd v(n);
  for (int i = 0; i < n; ++i) v[i] = p[static_cast<std::size_t>(i)];
  return v;
}

// Condition number of the eigenvector matrix with unit-norm columns.
double eigvec_cond(const MatrixXd& M) {
  Eigen::EigenSolver<MatrixXd> es(M);
  Eigen::MatrixXcd V = es.eigenvectors();
  V.colwise().normalize();
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues();
  return s[0] / s[s.size() - 1];
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Pole placement
// ---------------------------------------------------------------------------------------

// The (n, m) schedule of the random placement tests: m = 1..4 in turn; n up to 12 for
// m >= 2 but up to 4 for a single input. Single-input placement of many poles is
// intrinsically ill-conditioned (for random 12-state systems the closed-loop eigenvector
// matrix has cond ~1e9-1e11 and scipy.signal.place_poles misses the poles by the same
// ~1e-4): there a 1e-6 check would measure the problem, not the solver, so
// SingleInputErrorsAreAtTheConditioningLevel checks those sizes against the bound
// a backward-stable gain allows.
std::pair<int, int> schedule(int t) {
  const int m = 1 + t % 4;
  const int n = m == 1 ? 1 + (t / 4) % 4 : m + (t / 4) % (13 - m);
  return {n, m};
}

TEST(PlaceTest, FiveHundredRandomSystems) {
  std::mt19937_64 rng(2024);
  double worst = 0.0;
  int with_pairs = 0;
  for (int t = 0; t < 520; ++t) {
    const auto [n, m] = schedule(t);
    const MatrixXd A = randn(rng, n, n), B = randn(rng, n, m);
    const VectorXcd poles = random_poles(rng, n);
    with_pairs += poles.imag().cwiseAbs().maxCoeff() > 0 ? 1 : 0;
    const MatrixXd K = place(A, B, poles);
    ASSERT_EQ(K.rows(), m);
    ASSERT_EQ(K.cols(), n);
    const double err = max_pole_error(poles, eig(A - B * K));
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "t=" << t << " n=" << n << " m=" << m;
  }
  EXPECT_GT(with_pairs, 250);
  RecordProperty("max_relative_pole_error", std::to_string(worst));
}

TEST(PlaceTest, SingleInputErrorsAreAtTheConditioningLevel) {
  // With one input the gain is unique. A backward-stable computation yields the exact
  // gain of a system perturbed by O(eps (||A|| + ||B|| ||K||)), so each pole may move by
  // that much times its eigenvalue condition number kappa_i = ||y_i|| ||x_i|| (right
  // eigenvector x_i, left y_i with Y X = I).
  std::mt19937_64 rng(2025);
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  for (int t = 0; t < 80; ++t) {
    const int n = 5 + t % 8;
    const MatrixXd A = randn(rng, n, n), B = randn(rng, n, 1);
    const VectorXcd poles = random_poles(rng, n);
    const MatrixXd K = place(A, B, poles);
    const MatrixXd F = A - B * K;
    Eigen::EigenSolver<MatrixXd> es(F);
    const Eigen::MatrixXcd X = es.eigenvectors();
    const Eigen::MatrixXcd Y = X.inverse();
    const double scale = A.norm() + B.norm() * K.norm();
    std::vector<bool> used(static_cast<std::size_t>(n), false);
    for (int i = 0; i < n; ++i) {
      int best = -1;
      for (int j = 0; j < n; ++j)
        if (!used[static_cast<std::size_t>(j)] &&
            (best < 0 || std::abs(es.eigenvalues()[j] - poles[i]) <
                             std::abs(es.eigenvalues()[best] - poles[i])))
          best = j;
      used[static_cast<std::size_t>(best)] = true;
      const double kappa = Y.row(best).norm() * X.col(best).norm();
      EXPECT_LT(std::abs(es.eigenvalues()[best] - poles[i]), 10.0 * n * kEps * kappa * scale)
          << "t=" << t << " n=" << n;
    }
  }
}

TEST(PlaceTest, DoubleIntegratorHasTheTextbookGain) {
  // s^2 + 3 s + 2 = (s + 1)(s + 2): K = [2, 3] for x'' = u.
  MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  VectorXcd poles(2);
  poles << -1.0, -2.0;
  const MatrixXd K = place(A, B, poles);
  EXPECT_NEAR(K(0, 0), 2.0, 1e-13);
  EXPECT_NEAR(K(0, 1), 3.0, 1e-13);
  // A complex pair -1 +- 2j: s^2 + 2 s + 5.
  poles << Cplx(-1, 2), Cplx(-1, -2);
  const MatrixXd K2 = place(A, B, poles);
  EXPECT_NEAR(K2(0, 0), 5.0, 1e-13);
  EXPECT_NEAR(K2(0, 1), 2.0, 1e-13);
}

TEST(PlaceTest, FullActuationGivesOrthogonalEigenvectors) {
  // With B invertible every X is feasible; the |det X| ascent must reach a unitary X.
  std::mt19937_64 rng(21);
  for (int t = 0; t < 10; ++t) {
    const int n = 2 + t % 5;
    const MatrixXd A = randn(rng, n, n), B = randn(rng, n, n);
    const VectorXcd poles = random_poles(rng, n);
    const MatrixXd K = place(A, B, poles);
    EXPECT_LT(max_pole_error(poles, eig(A - B * K)), 1e-10);
    EXPECT_LT(eigvec_cond(A - B * K), 1.0 + 1e-6) << t;
  }
}

TEST(PlaceTest, RepeatedPolesUpToRankB) {
  std::mt19937_64 rng(22);
  VectorXcd poles(8);
  poles << -1.0, -1.0, -1.0, Cplx(-2, 1), Cplx(-2, -1), Cplx(-2, 1), Cplx(-2, -1), -4.0;
  for (int t = 0; t < 10; ++t) {
    const MatrixXd A = randn(rng, 8, 8), B = randn(rng, 8, 3);
    const MatrixXd K = place(A, B, poles);
    const MatrixXd F = A - B * K;
    // A non-defective closed loop: a moderate eigenvector condition number and accurate
    // repeated eigenvalues (a Jordan block would scatter them by ~sqrt(eps)).
    EXPECT_LT(eigvec_cond(F), 1e4) << t;
    EXPECT_LT(max_pole_error(poles, eig(F)), 1e-9) << t;
  }
}

TEST(PlaceTest, RankDeficientBIsReducedToItsColumnSpace) {
  std::mt19937_64 rng(23);
  const MatrixXd A = randn(rng, 6, 6), b = randn(rng, 6, 2);
  MatrixXd B(6, 4);
  B << b, b.col(0) * 2.0, b.col(0) - b.col(1);  // rank 2
  VectorXcd poles(6);
  poles << -1.0, -1.0, -2.0, Cplx(-1, 1), Cplx(-1, -1), -3.0;
  const MatrixXd K = place(A, B, poles);
  ASSERT_EQ(K.rows(), 4);
  EXPECT_LT(max_pole_error(poles, eig(A - B * K)), 1e-9);
  // K has no component in ker(B): the same as placing with the two independent columns.
  const MatrixXd N = Eigen::FullPivLU<MatrixXd>(B).kernel();
  EXPECT_LT((N.transpose() * K).norm(), 1e-10 * K.norm());
  poles << -1.0, -1.0, -1.0, -2.0, -3.0, -4.0;
  EXPECT_EQ(message_of<std::invalid_argument>([&] { place(A, B, poles); }),
            "poles: -1 is repeated 3 times but rank(B) = 2");
}

TEST(PlaceTest, RealPolesWithRoundingNoiseInTheImaginaryPart) {
  std::mt19937_64 rng(24);
  const MatrixXd A = randn(rng, 3, 3), B = randn(rng, 3, 1);
  VectorXcd poles(3);
  poles << Cplx(-1, 1e-15), -2.0, Cplx(-3, -2e-15);
  const MatrixXd K = place(A, B, poles);
  EXPECT_LT(max_pole_error(poles, eig(A - B * K)), 1e-9);
}

TEST(PlaceTest, Errors) {
  std::mt19937_64 rng(25);
  const MatrixXd A = randn(rng, 3, 3), B = randn(rng, 3, 2);
  VectorXcd poles(3);
  poles << -1.0, -2.0, -3.0;
  auto invalid = [](const std::function<void()>& f) {
    return message_of<std::invalid_argument>(f);
  };
  EXPECT_NE(
      invalid([&] { place(randn(rng, 3, 2), B, poles); }).find("A: expected a non-empty square"),
      std::string::npos);
  EXPECT_NE(invalid([&] { place(A, randn(rng, 2, 2), poles); }).find("B: expected 3 rows"),
            std::string::npos);
  EXPECT_NE(invalid([&] { place(A, B, poles.head(2)); }).find("poles: expected 3 poles"),
            std::string::npos);
  MatrixXd Bn = B;
  Bn(0, 1) = INFINITY;
  EXPECT_NE(invalid([&] { place(A, Bn, poles); }).find("B: entry (0, 1) is not finite"),
            std::string::npos);
  VectorXcd pn = poles;
  pn[1] = Cplx(NAN, 0.0);
  EXPECT_NE(invalid([&] { place(A, B, pn); }).find("poles: entry 1 is not finite"),
            std::string::npos);
  VectorXcd pc(3);
  pc << Cplx(-1, 2), Cplx(-1, -2.5), -3.0;
  EXPECT_EQ(invalid([&] { place(A, B, pc); }),
            "poles: (-1+2j) has no complex conjugate (-1-2j) in the set");
  pc << Cplx(-1, 2), -2.0, -3.0;
  EXPECT_NE(invalid([&] { place(A, B, pc); }).find("poles: (-1+2j) has no complex conjugate"),
            std::string::npos);
  VectorXcd pr(3);
  pr << 2.0, 2.0, 2.0;
  EXPECT_EQ(invalid([&] { place(A, B, pr); }), "poles: 2 is repeated 3 times but rank(B) = 2");
  EXPECT_EQ(invalid([&] { place(A, MatrixXd::Zero(3, 2), poles); }).rfind("B: ", 0), 0u);

  MatrixXd A22(2, 2);
  A22 << 1.0, 0.0, 0.0, -7.0;
  const Uncontrollable s = make_uncontrollable(rng, 5, 2, A22);
  VectorXcd p5(5);
  p5 << -1.0, -2.0, -3.0, -4.0, -5.0;
  const std::string msg = message_of<ControllabilityError>([&] { place(s.A, s.B, p5); });
  EXPECT_NE(msg.find("not controllable"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rank 3 < n = 5"), std::string::npos) << msg;
}
