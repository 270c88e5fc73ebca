// Controllability and servo-condition checks, robust pole placement and LQR for the
// inner-loop design of docs/inner_loop.md (paper Eqs. (18)–(19)). References in place.hpp.
#include "uavform/place.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace uavform {
namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using CMat = Eigen::MatrixXcd;
using CVec = Eigen::VectorXcd;
using Cplx = std::complex<double>;
using MatRef = Eigen::Ref<const Eigen::MatrixXd>;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// ---------------------------------------------------------------------------------------
// Formatting and argument checks
// ---------------------------------------------------------------------------------------

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Python's spelling of a complex number, so messages read the same from both sides.
std::string num(Cplx z) {
  if (z.imag() == 0.0) return num(z.real());
  char buf[64];
  std::snprintf(buf, sizeof buf, "(%.6g%+.6gj)", z.real(), z.imag());
  return buf;
}

std::string list(const CVec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string shape(const MatRef& M) {
  return std::to_string(M.rows()) + "x" + std::to_string(M.cols());
}

void check_finite(const char* name, const MatRef& M) {
  for (Eigen::Index j = 0; j < M.cols(); ++j)
    for (Eigen::Index i = 0; i < M.rows(); ++i)
      if (!std::isfinite(M(i, j)))
        throw std::invalid_argument(std::string(name) + ": entry (" + std::to_string(i) + ", " +
                                    std::to_string(j) + ") is not finite (" + num(M(i, j)) + ")");
}

// A square non-empty n x n, B n x m with m >= 1, both finite.
void check_pair(const MatRef& A, const MatRef& B) {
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

double norm_or_one(const MatRef& M) {
  const double v = M.norm();
  return v > 0.0 ? v : 1.0;
}

// ---------------------------------------------------------------------------------------
// Controllability: orthogonal staircase form (Van Dooren 1981)
// ---------------------------------------------------------------------------------------
//
// Q^T A Q has block upper Hessenberg form with full-row-rank subdiagonal blocks over the
// controllable part and a trailing block A_uu that B cannot reach; Q^T B = [B_1; 0]. Each
// step is one SVD of the block that couples the part reached so far to the rest, so the
// rank decisions are taken on orthogonally transformed data (backward stable), unlike the
// rank of [B, AB, ..., A^(n-1) B] whose columns grow like powers of A.
struct Staircase {
  int rank = 0;      // dimension of the controllable subspace
  double tol = 0;    // relative tolerance used for every block
  double scale = 1;  // ||A||_F (or 1): the uncontrollable modes are scale * eig(A_uu)
  Mat At;            // Q^T (A / scale) Q
};

Staircase staircase(const MatRef& A, const MatRef& B) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Staircase s;
  s.scale = norm_or_one(A);
  s.tol = 10.0 * static_cast<double>(n) * static_cast<double>(std::max(n, m)) * kEps;
  s.At = A / s.scale;
  Mat block = B / norm_or_one(B);
  Eigen::Index k = 0;
  while (k < n) {
    Eigen::JacobiSVD<Mat> svd(block, Eigen::ComputeFullU);
    const Vec& sv = svd.singularValues();
    Eigen::Index r = 0;
    while (r < sv.size() && sv[r] > s.tol) ++r;
    if (r == 0) break;
    const Mat& U = svd.matrixU();
    const Eigen::Index rest = n - k;
    s.At.bottomRows(rest) = (U.transpose() * s.At.bottomRows(rest)).eval();
    s.At.rightCols(rest) = (s.At.rightCols(rest) * U).eval();
    k += r;
    if (k == n) break;
    block = s.At.block(k, k - r, n - k, r);
  }
  s.rank = static_cast<int>(k);
  return s;
}

CVec eigenvalues(const Mat& M) {
  if (M.size() == 0) return CVec(0);
  Eigen::EigenSolver<Mat> es(M, false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error("eigenvalue computation did not converge");
  return es.eigenvalues();
}

ControllabilityReport report_from(const Staircase& s, Eigen::Index n) {
  ControllabilityReport rep;
  rep.n = static_cast<int>(n);
  rep.rank = s.rank;
  rep.tolerance = s.tol;
  rep.controllable = s.rank == rep.n;
  const Eigen::Index u = n - s.rank;
  rep.uncontrollable_modes = s.scale * eigenvalues(s.At.bottomRightCorner(u, u));
  return rep;
}

// ---------------------------------------------------------------------------------------
// Pole bookkeeping
// ---------------------------------------------------------------------------------------

// Relative tolerances for reading the requested poles: an imaginary part below
// kRealTol |p| is rounding noise of a real pole; two poles closer than kSameTol (relative)
// are the same pole (placed exactly at the first one's value).
constexpr double kRealTol = 1e-12;
constexpr double kSameTol = 1e-10;

bool close(Cplx a, Cplx b) {
  return std::abs(a - b) <= kSameTol * std::max(std::abs(a), std::abs(b));
}

// A distinct requested pole: a real value, or a complex pair represented by its member
// with positive imaginary part; `count` copies of it (pairs for a complex pole).
struct PoleGroup {
  Cplx value;
  bool complex = false;
  int count = 0;
};

std::vector<PoleGroup> group_poles(const CVec& poles, int rank_b) {
  std::vector<Cplx> real, upper, lower;
  for (Eigen::Index i = 0; i < poles.size(); ++i) {
    const Cplx p = poles[i];
    if (!std::isfinite(p.real()) || !std::isfinite(p.imag()))
      throw std::invalid_argument("poles: entry " + std::to_string(i) + " is not finite (" +
                                  num(p) + ")");
    if (std::abs(p.imag()) <= kRealTol * std::abs(p))
      real.emplace_back(p.real(), 0.0);
    else
      (p.imag() > 0 ? upper : lower).push_back(p);
  }
  // Every pole in the upper half plane consumes one conjugate from the lower half.
  std::vector<bool> used(lower.size(), false);
  for (const Cplx& p : upper) {
    bool found = false;
    for (std::size_t j = 0; j < lower.size() && !found; ++j)
      if (!used[j] && close(lower[j], std::conj(p))) used[j] = found = true;
    if (!found)
      throw std::invalid_argument("poles: " + num(p) + " has no complex conjugate " +
                                  num(std::conj(p)) + " in the set");
  }
  for (std::size_t j = 0; j < lower.size(); ++j)
    if (!used[j])
      throw std::invalid_argument("poles: " + num(lower[j]) + " has no complex conjugate " +
                                  num(std::conj(lower[j])) + " in the set");

  std::vector<PoleGroup> groups;
  auto add = [&groups](Cplx p, bool complex) {
    for (PoleGroup& g : groups)
      if (g.complex == complex && close(g.value, p)) {
        ++g.count;
        return;
      }
    groups.push_back({p, complex, 1});
  };
  for (const Cplx& p : real) add(p, false);
  for (const Cplx& p : upper) add(p, true);
  for (const PoleGroup& g : groups)
    if (g.count > rank_b)
      throw std::invalid_argument("poles: " + num(g.value) + " is repeated " +
                                  std::to_string(g.count) +
                                  " times but rank(B) = " + std::to_string(rank_b));
  return groups;
}

// ---------------------------------------------------------------------------------------
// Robust pole placement (Kautsky, Nichols & Van Dooren 1985; Tits & Yang 1996)
// ---------------------------------------------------------------------------------------
//
// With B = U0 Z (U = [U0 U1] orthogonal, Z of full row rank r), A - B K has eigenpairs
// (lambda_j, x_j) iff U1^T (A X - X Lambda) = 0, i.e. x_j lies in
// S_j = ker U1^T (A - lambda_j I), of dimension r for a controllable pair. Any
// nonsingular X with such columns gives K = Z^+ U0^T (A - X Lambda X^-1). X is improved
// by coordinate ascent on |det X| over unit-norm columns (KNV method 0; Tits & Yang show
// it is exactly this ascent and that it converges): with the other columns fixed, the
// best x_j maximizes |q^T x_j| where q spans the orthogonal complement of the others.
//
// Complex pairs keep X's conjugate structure: the pair (x, conj x) is updated together.
// The complement Q (n x 2) of the other columns is real, since their span is closed under
// conjugation, and |det X| is proportional to |det Q^T [Re x, Im x]| = |Im(a1 conj(a2))|
// with a = Q^T x = Q^T S s. That equals |s^H H s| / 2 with the Hermitian
// H = M^H [[0, -i], [i, 0]] M, M = Q^T S, so the best unit s is the eigenvector of H whose
// eigenvalue has the largest magnitude (our derivation of the pair update).
//
// X is stored in real form: a real pole gives a column x, a pair gives [Re x, Im x]
// (with ||Re x||^2 + ||Im x||^2 = 1), and Lambda the matching block [[a, b], [-b, a]].

constexpr int kMaxSweeps = 100;
constexpr double kSweepRtol = 1e-8;  // stop when a sweep raises |det X| by less than this

// Orthonormal basis of ker U1^T (A - lambda I): the trailing columns of the unitary factor
// of a QR factorization of (A - lambda I)^H U1.
template <typename Scalar>
Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic> kernel_basis(const Mat& A, const Mat& U1,
                                                                   Scalar lambda) {
  using M = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = A.rows(), r = n - U1.cols();
  if (U1.cols() == 0) return M::Identity(n, n);
  M shifted = A.cast<Scalar>();
  shifted.diagonal().array() -= lambda;
  const M W = shifted.adjoint() * U1.cast<Scalar>();
  Eigen::HouseholderQR<M> qr(W);
  M basis = M::Identity(n, n).rightCols(r);
  basis.applyOnTheLeft(qr.householderQ());
  return basis;
}

// Orthonormal basis of the orthogonal complement of all columns of X except the `width`
// columns starting at `col`.
Mat complement(const Mat& X, Eigen::Index col, Eigen::Index width) {
  const Eigen::Index n = X.rows();
  if (n == width) return Mat::Identity(n, n);
  Mat others(n, n - width);
  others << X.leftCols(col), X.rightCols(n - col - width);
  Eigen::HouseholderQR<Mat> qr(others);
  Mat basis = Mat::Identity(n, n).rightCols(width);
  basis.applyOnTheLeft(qr.householderQ());
  return basis;
}

double log_abs_det(const Mat& X) {
  Eigen::PartialPivLU<Mat> lu(X);
  double s = 0.0;
  for (Eigen::Index i = 0; i < X.rows(); ++i) s += std::log(std::abs(lu.matrixLU()(i, i)));
  return s;  // -inf for a singular X
}

struct Unit {
  Eigen::Index col;  // first column in the real X
  int group;         // index into the groups / bases
  bool pair;
};

}  // namespace

// ---------------------------------------------------------------------------------------
// Public API: checks
// ---------------------------------------------------------------------------------------

ControllabilityReport controllability_report(const MatRef& A, const MatRef& B) {
  check_pair(A, B);
  return report_from(staircase(A, B), A.rows());
}

bool is_controllable(const MatRef& A, const MatRef& B) {
  check_pair(A, B);
  return staircase(A, B).rank == A.rows();
}

ServoConditionReport servo_condition_report(const MatRef& A, const MatRef& B, const MatRef& C) {
  check_pair(A, B);
  const Eigen::Index n = A.rows(), m = B.cols(), p = C.rows();
  if (C.cols() != n || p == 0)
    throw std::invalid_argument("C: expected a non-empty matrix with " + std::to_string(n) +
                                " columns (A is " + shape(A) + "), got " + shape(C));
  check_finite("C", C);
  Mat M = Mat::Zero(n + p, n + m);
  M.topLeftCorner(n, n) = A / norm_or_one(A);
  M.topRightCorner(n, m) = B / norm_or_one(B);
  M.bottomLeftCorner(p, n) = C / norm_or_one(C);
  const Vec sv = Eigen::JacobiSVD<Mat>(M).singularValues();
  ServoConditionReport rep;
  rep.required = static_cast<int>(n + p);
  rep.tolerance = 10.0 * static_cast<double>(std::max(n + p, n + m)) * kEps;
  const double cut = rep.tolerance * sv[0];
  for (Eigen::Index i = 0; i < sv.size(); ++i) rep.rank += sv[i] > cut ? 1 : 0;
  rep.min_singular_value = sv[0] > 0 ? sv[sv.size() - 1] / sv[0] : 0.0;
  rep.satisfied = rep.rank == rep.required;
  return rep;
}

bool servo_condition(const MatRef& A, const MatRef& B, const MatRef& C) {
  return servo_condition_report(A, B, C).satisfied;
}

// ---------------------------------------------------------------------------------------
// Public API: pole placement
// ---------------------------------------------------------------------------------------

Mat place(const MatRef& A, const MatRef& B, const Eigen::Ref<const CVec>& poles) {
  check_pair(A, B);
  const Eigen::Index n = A.rows();
  if (poles.size() != n)
    throw std::invalid_argument("poles: expected " + std::to_string(n) + " poles (A is " +
                                shape(A) + "), got " + std::to_string(poles.size()));

  // Column space of B: B = U0 diag(sv) V0^T with rank r; U1 completes U0.
  Eigen::JacobiSVD<Mat> svd(B, Eigen::ComputeFullU | Eigen::ComputeThinV);
  const Vec& sv = svd.singularValues();
  const double cut = 10.0 * static_cast<double>(std::max(n, B.cols())) * kEps * sv[0];
  Eigen::Index r = 0;
  while (r < sv.size() && sv[r] > cut) ++r;
  if (r == 0) throw std::invalid_argument("B: is zero, no input acts on the state");

  const std::vector<PoleGroup> groups = group_poles(poles, static_cast<int>(r));

  const Staircase stair = staircase(A, B);
  if (stair.rank < n) {
    const ControllabilityReport rep = report_from(stair, n);
    throw ControllabilityError("place: (A, B) is not controllable: rank " +
                               std::to_string(rep.rank) + " < n = " + std::to_string(n) +
                               ", uncontrollable modes " + list(rep.uncontrollable_modes));
  }

  const Mat U0 = svd.matrixU().leftCols(r);
  const Mat U1 = svd.matrixU().rightCols(n - r);
  const Mat A0 = A;

  // Kernel bases and the initial X: the k-th copy of a pole takes the k-th basis vector
  // of its kernel, so repeated poles start with independent eigenvectors.
  std::vector<CMat> bases(groups.size());
  std::vector<Unit> units;
  Mat X(n, n);
  Mat Lambda = Mat::Zero(n, n);
  Eigen::Index col = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const PoleGroup& pg = groups[g];
    if (pg.complex) {
      bases[g] = kernel_basis<Cplx>(A0, U1, pg.value);
    } else {
      bases[g] = kernel_basis<double>(A0, U1, pg.value.real()).cast<Cplx>();
    }
    for (int copy = 0; copy < pg.count; ++copy) {
      const Eigen::VectorXcd x = bases[g].col(copy);
      units.push_back({col, static_cast<int>(g), pg.complex});
      if (pg.complex) {
        X.col(col) = x.real();
        X.col(col + 1) = x.imag();
        const double a = pg.value.real(), b = pg.value.imag();
        Lambda.block<2, 2>(col, col) << a, b, -b, a;
        col += 2;
      } else {
        X.col(col) = x.real();
        Lambda(col, col) = pg.value.real();
        col += 1;
      }
    }
  }

  if (r > 1) {
    double prev = log_abs_det(X);
    for (int sweep = 0; sweep < kMaxSweeps; ++sweep) {
      for (const Unit& u : units) {
        const CMat& S = bases[u.group];
        if (!u.pair) {
          const Mat q = complement(X, u.col, 1);
          const Vec v = S.real().transpose() * q.col(0);
          const double nv = v.norm();
          if (nv > 0.0) X.col(u.col) = S.real() * (v / nv);
        } else {
          const Mat Q = complement(X, u.col, 2);
          const CMat M = Q.transpose().cast<Cplx>() * S;
          CMat sigma_y_M(2, M.cols());
          const Cplx i1(0.0, 1.0);
          sigma_y_M.row(0) = -i1 * M.row(1);
          sigma_y_M.row(1) = i1 * M.row(0);
          CMat H = M.adjoint() * sigma_y_M;
          H = (0.5 * (H + H.adjoint())).eval();
          Eigen::SelfAdjointEigenSolver<CMat> es(H);
          const Vec& ev = es.eigenvalues();
          const Eigen::Index best =
              std::abs(ev[0]) >= std::abs(ev[ev.size() - 1]) ? 0 : ev.size() - 1;
          if (std::abs(ev[best]) > 0.0) {
            const Eigen::VectorXcd x = S * es.eigenvectors().col(best);
            X.col(u.col) = x.real();
            X.col(u.col + 1) = x.imag();
          }
        }
      }
      const double cur = log_abs_det(X);
      const bool converged = std::isfinite(prev) && cur - prev < std::log1p(kSweepRtol);
      prev = cur;
      if (converged) break;
    }
  }

  Eigen::JacobiSVD<Mat> xsvd(X);
  const Vec& xs = xsvd.singularValues();
  if (!(xs[n - 1] > static_cast<double>(n) * kEps * xs[0]))
    throw std::runtime_error(
        "place: the closed-loop eigenvector matrix is singular to working precision; "
        "the requested poles cannot be assigned with a non-defective A - B K");

  // A - B K = X Lambda X^-1 =: F; solve X^T F^T = (X Lambda)^T.
  const Mat F = Eigen::PartialPivLU<Mat>(X.transpose()).solve((X * Lambda).transpose()).transpose();
  const Mat Kr = sv.head(r).cwiseInverse().asDiagonal() * (U0.transpose() * (A0 - F));
  return svd.matrixV().leftCols(r) * Kr;
}

// ---------------------------------------------------------------------------------------
// LQR
// ---------------------------------------------------------------------------------------

namespace {

// Solves F^T X + X F = C (C symmetric) by Bartels & Stewart (1972) on the complex Schur
// form F = U T U^H: T^H Y + Y T = U^H C U is solved column by column, each column a
// lower-triangular system (T^H + t_jj I) y_j = c_j - sum_{k<j} t_kj y_k. Requires
// conj(t_ii) + t_jj != 0, true for a Hurwitz F.
Mat lyapunov(const Mat& F, const Mat& C) {
  const Eigen::Index n = F.rows();
  Eigen::ComplexSchur<CMat> schur(F.cast<Cplx>());
  if (schur.info() != Eigen::Success)
    throw std::runtime_error("lqr: Schur decomposition did not converge");
  const CMat& T = schur.matrixT();
  const CMat& U = schur.matrixU();
  CMat Y = U.adjoint() * C.cast<Cplx>() * U;
  const CMat Th = T.adjoint();
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = Y.col(j);
    if (j > 0) rhs -= Y.leftCols(j) * T.col(j).head(j);
    CMat L = Th;
    L.diagonal().array() += T(j, j);
    Y.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Mat X = (U * Y * U.adjoint()).real();
  return 0.5 * (X + X.transpose());
}

// Swaps the adjacent diagonal entries j, j+1 of the upper triangular T (T = U^H H U kept)
// by a Givens rotation whose first column is the eigenvector of the trailing entry
// (Golub & Van Loan, Matrix Computations, §7.6.2).
void swap_schur(CMat& T, CMat& U, Eigen::Index j) {
  const Cplx a = T(j, j), b = T(j, j + 1), c = T(j + 1, j + 1);
  Eigen::Vector2cd v(b, c - a);
  v.normalize();
  Eigen::Matrix2cd G;
  G << v[0], -std::conj(v[1]), v[1], std::conj(v[0]);
  T.middleRows(j, 2) = (G.adjoint() * T.middleRows(j, 2)).eval();
  T.middleCols(j, 2) = (T.middleCols(j, 2) * G).eval();
  U.middleCols(j, 2) = (U.middleCols(j, 2) * G).eval();
  T(j + 1, j) = 0.0;
}

// Relative width of the band around the imaginary axis in which an eigenvalue counts as
// on it (see the Hamiltonian test in lqr).
const double kAxisTol = 10.0 * std::sqrt(kEps);

void check_symmetric(const char* name, const MatRef& M) {
  const double asym = (M - M.transpose()).lpNorm<1>();
  if (asym > 100.0 * kEps * M.lpNorm<1>())
    throw std::invalid_argument(std::string(name) + ": expected a symmetric matrix, ||" + name +
                                " - " + name + "^T|| = " + num(asym));
}

}  // namespace

LqrResult lqr(const MatRef& A, const MatRef& B, const MatRef& Q, const MatRef& R) {
  check_pair(A, B);
  const Eigen::Index n = A.rows(), m = B.cols();
  if (Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument("Q: expected " + std::to_string(n) + "x" + std::to_string(n) +
                                " (A is " + shape(A) + "), got " + shape(Q));
  if (R.rows() != m || R.cols() != m)
    throw std::invalid_argument("R: expected " + std::to_string(m) + "x" + std::to_string(m) +
                                " (B has " + std::to_string(m) + " columns), got " + shape(R));
  check_finite("Q", Q);
  check_finite("R", R);
  check_symmetric("Q", Q);
  check_symmetric("R", R);
  const Mat Qs = 0.5 * (Q + Q.transpose());
  const Mat Rs = 0.5 * (R + R.transpose());
  {
    const Vec eq = Eigen::SelfAdjointEigenSolver<Mat>(Qs, Eigen::EigenvaluesOnly).eigenvalues();
    const double big = std::max(std::abs(eq[0]), std::abs(eq[n - 1]));
    if (eq[0] < -100.0 * static_cast<double>(n) * kEps * big)
      throw std::invalid_argument(
          "Q: expected a positive semidefinite matrix, smallest eigenvalue " + num(eq[0]));
    const Vec er = Eigen::SelfAdjointEigenSolver<Mat>(Rs, Eigen::EigenvaluesOnly).eigenvalues();
    if (!(er[0] > 100.0 * static_cast<double>(m) * kEps * std::abs(er[m - 1])))
      throw std::invalid_argument("R: expected a positive definite matrix, smallest eigenvalue " +
                                  num(er[0]) + " (largest " + num(er[m - 1]) + ")");
  }

  // Stabilizability: every mode B cannot reach must be strictly stable.
  {
    const ControllabilityReport rep = report_from(staircase(A, B), n);
    const double margin = kAxisTol * norm_or_one(A);
    CVec bad(rep.uncontrollable_modes.size());
    Eigen::Index nb = 0;
    for (Eigen::Index i = 0; i < rep.uncontrollable_modes.size(); ++i)
      if (rep.uncontrollable_modes[i].real() >= -margin) bad[nb++] = rep.uncontrollable_modes[i];
    if (nb > 0)
      throw ControllabilityError("lqr: (A, B) is not stabilizable: uncontrollable modes " +
                                 list(bad.head(nb)) + " are not in the open left half plane");
  }

  // G = B R^-1 B^T through the Cholesky factor R = L L^T, so G is symmetric PSD exactly.
  const Eigen::LLT<Mat> chol(Rs);
  const Mat W = chol.matrixL().solve(B.transpose()).transpose();  // B L^-T
  const Mat G = W * W.transpose();

  // Laub's method: the stable invariant subspace [U1; U2] of the Hamiltonian
  // H = [[A, -c G], [-Q / c, -A^T]] from an ordered complex Schur form, S = c U2 U1^-1.
  // The scaling S = c S~ with c = sqrt(||Q|| / ||G||) balances the off-diagonal blocks so
  // that ||H|| is of the size of its eigenvalues and the axis test below is meaningful.
  const double gq = G.norm(), qq = Qs.norm();
  const double c = gq > 0 && qq > 0 ? std::sqrt(qq / gq) : 1.0;
  Mat H(2 * n, 2 * n);
  H << A, -c * G, -Qs / c, -A.transpose();
  Eigen::ComplexSchur<CMat> schur(H.cast<Cplx>());
  if (schur.info() != Eigen::Success)
    throw std::runtime_error("lqr: Schur decomposition of the Hamiltonian did not converge");
  CMat T = schur.matrixT();
  CMat U = schur.matrixU();
  // An eigenvalue on the imaginary axis is a double (usually defective) eigenvalue of H,
  // which rounding splits by up to ~sqrt(eps) ||H||; within that band the sign of its real
  // part carries no information.
  const double axis_tol = kAxisTol * H.norm();
  Eigen::Index stable = 0;
  for (Eigen::Index k = 0; k < 2 * n; ++k) {
    const double re = T(k, k).real();
    if (std::abs(re) <= axis_tol)
      throw ControllabilityError(
          "lqr: the Hamiltonian has the eigenvalue " + num(T(k, k)) +
          " on the imaginary axis (to working precision): a mode of A on the imaginary axis "
          "is not seen by Q, so no stabilizing solution exists");
    if (re < 0) {
      for (Eigen::Index j = k - 1; j >= stable; --j) swap_schur(T, U, j);
      ++stable;
    }
  }
  if (stable != n)
    throw ControllabilityError("lqr: the Hamiltonian has " + std::to_string(stable) +
                               " stable eigenvalues instead of " + std::to_string(n));
  const CMat U1 = U.topLeftCorner(n, n), U2 = U.bottomLeftCorner(n, n);
  Eigen::PartialPivLU<CMat> lu1(U1.transpose());
  Mat S = c * lu1.solve(U2.transpose()).transpose().real();
  S = (0.5 * (S + S.transpose())).eval();
  if (!S.allFinite())
    throw ControllabilityError(
        "lqr: the stable invariant subspace of the Hamiltonian is not "
        "a graph subspace; no stabilizing solution exists");

  // Newton-Kleinman refinement in defect-correction form: with F = A - G S solve
  // F^T D + D F = -Res(S) and set S += D, while the residual keeps decreasing.
  const double scale_a = A.norm(), scale_g = G.norm(), scale_q = Qs.norm();
  auto residual = [&](const Mat& X) {
    const Mat AtX = A.transpose() * X;
    const Mat Res = AtX + AtX.transpose() - X * G * X + Qs;
    return Mat(0.5 * (Res + Res.transpose()));
  };
  auto relative = [&](const Mat& Res, const Mat& X) {
    const double sn = X.norm();
    const double denom = scale_q + 2.0 * scale_a * sn + scale_g * sn * sn;
    return denom > 0 ? Res.norm() / denom : 0.0;
  };
  Mat Res = residual(S);
  double rel = relative(Res, S);
  for (int it = 0; it < 20 && rel > 4.0 * kEps; ++it) {
    const Mat D = lyapunov(A - G * S, -Res);
    const Mat Snew = S + D;
    const Mat ResNew = residual(Snew);
    const double relNew = relative(ResNew, Snew);
    if (!(relNew < rel)) break;
    const bool slow = relNew > 0.5 * rel;
    S = Snew;
    Res = ResNew;
    rel = relNew;
    if (slow) break;
  }
  if (!(rel < 1e-8))
    throw std::runtime_error(
        "lqr: the Riccati solution did not reach a small residual "
        "(relative residual " +
        num(rel) + "); the problem is too ill-conditioned");

  LqrResult out;
  out.S = S;
  out.K = chol.solve(B.transpose() * S);
  out.E = eigenvalues(A - B * out.K);
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(out.E[i].real() < 0))
      throw ControllabilityError(
          "lqr: the Riccati solution is not stabilizing (closed-loop "
          "eigenvalue " +
          num(out.E[i]) + ")");
  return out;
}

}  // namespace uavform
