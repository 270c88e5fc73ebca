// Controllability / servo checks, robust pole placement and LQR, Eqs. (18)–(19)
// (docs/inner_loop.md).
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

using namespace uavform;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Cplx = std::complex<double>;

namespace {

MatrixXd randn(std::mt19937_64& rng, Eigen::Index r, Eigen::Index c) {
  std::normal_distribution<double> nd;
  MatrixXd M(r, c);
  for (Eigen::Index j = 0; j < c; ++j)
    for (Eigen::Index i = 0; i < r; ++i) M(i, j) = nd(rng);
  return M;
}

MatrixXd random_orthogonal(std::mt19937_64& rng, Eigen::Index n) {
  return Eigen::HouseholderQR<MatrixXd>(randn(rng, n, n)).householderQ() * MatrixXd::Identity(n, n);
}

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

// Largest relative distance from a requested pole to its greedily matched eigenvalue.
double max_pole_error(const VectorXcd& want, const VectorXcd& got) {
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

VectorXcd eig(const MatrixXd& M) { return Eigen::EigenSolver<MatrixXd>(M, false).eigenvalues(); }

// Condition number of the eigenvector matrix with unit-norm columns.
double eigvec_cond(const MatrixXd& M) {
  Eigen::EigenSolver<MatrixXd> es(M);
  Eigen::MatrixXcd V = es.eigenvectors();
  V.colwise().normalize();
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXcd>(V).singularValues();
  return s[0] / s[s.size() - 1];
}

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

// A = T [[A11, A12], [0, A22]] T^-1, B = T [B1; 0] with T orthogonal: the modes of A22
// are uncontrollable, everything else (generically) controllable.
struct Uncontrollable {
  MatrixXd A, B;
};
Uncontrollable make_uncontrollable(std::mt19937_64& rng, int n, int m, const MatrixXd& A22) {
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

double riccati_relative_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                                 const MatrixXd& R, const MatrixXd& S) {
  const MatrixXd G = B * R.llt().solve(B.transpose());
  const MatrixXd res = A.transpose() * S + S * A - S * G * S + Q;
  const double scale = Q.norm() + 2.0 * A.norm() * S.norm() + G.norm() * S.squaredNorm();
  return res.norm() / scale;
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
