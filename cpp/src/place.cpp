// Robust pole placement for the inner-loop design of docs/inner_loop.md (the gains of
// paper Eq. (19)). References in place.hpp.
#include "uavform/place.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <vector>

#include "place_internal.hpp"

namespace uavform {

using namespace place_internal;

namespace {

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

}  // namespace uavform
