// Stability of the whole formation (paper §3.3, Eq. (26); docs/stability.md; errata E1, E5): the
// per-UAV linearization, the formation matrix, its direct eigen-analysis and the
// decomposition over the Laplacian eigenvalues (Fax & Murray 2004), the double-integrator
// condition of Yu, Chen & Cao (2010). Derivation: docs/stability.md.
// This file holds the eigen-analyses, the margins and the verdict; the per-UAV
// linearization and the formation matrix are in stability_linearization.cpp, the Laplacian
// spectrum and the Yu–Chen–Cao condition in laplacian_spectrum.cpp.
#include "uavform/stability.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unsupported/Eigen/KroneckerProduct>

#include "stability_internal.hpp"

namespace uavform {

using namespace stability_internal;

namespace {

std::string cnum(Complex z, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << z.real();
  if (z.imag() != 0.0) os << (z.imag() > 0 ? "+" : "-") << std::abs(z.imag()) << "j";
  return os.str();
}

std::string uav_list(const std::vector<int>& v) {
  std::string out;
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + std::to_string(v[k]);
  return out;
}

Eigen::VectorXcd eig_complex(const Eigen::Ref<const Eigen::MatrixXcd>& a) {
  if (a.rows() == 0) return {};
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(a, false);
  if (es.info() != Eigen::Success) throw std::runtime_error("stability: eigensolver failed");
  return es.eigenvalues();
}

// spec(A − λ M).
Eigen::VectorXcd block_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& M,
                                   Complex lambda) {
  if (lambda.imag() == 0.0) return eig_real(A - lambda.real() * M);
  return eig_complex(A.cast<Complex>() - lambda * M.cast<Complex>());
}

double max_real(const Eigen::VectorXcd& v) {
  double m = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < v.size(); ++i) m = std::max(m, v[i].real());
  return m;
}

double max_abs(const Eigen::VectorXcd& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

// Eigenvalues of A with the rigid-motion subspace taken out by an exact orthogonal
// similarity: with Q = [Q1 Q2] from a QR of the rigid basis, Qᵀ A Q is block upper
// triangular and its (1, 1) block is nilpotent (sampled: I + nilpotent), so
// spec(A) = {0 ×6} ∪ spec(Q2ᵀ A Q2) (sampled: {1 ×6} ∪ …).
Eigen::VectorXcd reduced_eigenvalues(const Eigen::MatrixXd& A, const Eigen::MatrixXd& basis) {
  const Eigen::Index nx = A.rows();
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(basis);
  Eigen::MatrixXd t = A;
  t.applyOnTheLeft(qr.householderQ().adjoint());
  t.applyOnTheRight(qr.householderQ());
  return eig_real(t.bottomRightCorner(nx - kRigidMotionCount, nx - kRigidMotionCount));
}

// The eigenvalues of scale · L + diag(b) (dense): with a virtual leader the formation's
// blocks are A − λ M over them; none is zero when every UAV hears the leader, directly or
// through others.
LaplacianSpectrum pinned_spectrum(const Topology& g, const Eigen::VectorXd& b, double scale,
                                  const DenseEigenvalues& solver) {
  Eigen::MatrixXd Lb = scale * g.laplacian();
  Lb.diagonal() += b;
  LaplacianSpectrum out;
  out.symmetric = Lb.isApprox(Lb.transpose(), 0.0);
  out.eigenvalues = solver ? solver(Lb, out.symmetric) : dense_eigenvalues(Lb, out.symmetric);
  out.zero_count = 0;
  return out;
}

// Everything an analysis needs: the per-UAV matrices of the continuous or the sampled
// loop (A − λM blocks either way), the Laplacian spectrum, the λ = 0 block's eigenvalues.
struct Prepared {
  UavLinearization model;
  std::optional<SampledLinearization> sampled;
  LaplacianSpectrum lap;
  Eigen::VectorXcd reduced0;  // spec of the λ = 0 block outside the rigid motion (rates)
  std::vector<int> roots;
  // With a virtual leader (docs/stability.md, "A virtual leader"): the pinning gains b_i,
  // and whether the blocks decompose over the eigenvalues of L + diag(b) (they do unless
  // the estimator's sync error, which the leader does not enter, makes M differ from the
  // guidance's part B_a K).
  bool leader = false;
  Eigen::VectorXd pinning;
  bool leader_blocks = false;
  std::vector<int> unreached;  // UAVs that hear neither the leader nor anyone who does
  const Topology* topology = nullptr;
  [[nodiscard]] int rigid() const { return leader ? 0 : kRigidMotionCount; }
  // The guidance's part of M, B_a (C_g + γ C_v): the leader's term enters the guidance only.
  [[nodiscard]] Eigen::MatrixXd M_guidance(double gamma) const {
    const Eigen::MatrixXd& Ba = sampled ? sampled->B_a : model.B_a;
    return Ba * (model.C_g + gamma * model.C_v);
  }
  // With a leader, every eigenvalue of the formation (rates), and for each the index into
  // the eigenvalues of scale · L + diag(b) of its block (−1: computed densely), the pinning
  // gains multiplied by `pin`.
  void leader_spectrum(double gamma, double scale, double pin, const DenseEigenvalues& solver,
                       Eigen::VectorXcd& eig, Eigen::VectorXi& index, Eigen::VectorXcd& lam) const {
    const int n = topology->n(), nx = model.states();
    const Eigen::VectorXd b = pin * pinning;
    lam = pinned_spectrum(*topology, b, scale, solver).eigenvalues;
    eig.resize(static_cast<Eigen::Index>(n) * nx);
    index.resize(eig.size());
    if (leader_blocks) {
      const Eigen::MatrixXd M_ = M(gamma);
      for (int k = 0; k < n; ++k) {
        eig.segment(static_cast<Eigen::Index>(k) * nx, nx) = block(lam[k], M_);
        index.segment(static_cast<Eigen::Index>(k) * nx, nx).setConstant(k);
      }
      return;
    }
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd A_all =
        Eigen::kroneckerProduct(I, A()).eval() -
        Eigen::kroneckerProduct((scale * topology->laplacian()).eval(), M(gamma)).eval() -
        Eigen::kroneckerProduct(Eigen::MatrixXd(b.asDiagonal()), M_guidance(gamma)).eval();
    eig = rates(solver ? solver(A_all, false) : dense_eigenvalues(A_all, false));
    index.setConstant(-1);
  }

  [[nodiscard]] const Eigen::MatrixXd& A() const { return sampled ? sampled->F : model.A; }
  [[nodiscard]] Eigen::MatrixXd M(double gamma) const {
    return sampled ? sampled->M(gamma) : model.M(gamma);
  }
  // Sampled: z → log(z)/dt (rates in 1/s, comparable with the continuous spectrum).
  [[nodiscard]] Eigen::VectorXcd rates(Eigen::VectorXcd e) const {
    if (!sampled) return e;
    const double tiny = std::numeric_limits<double>::min();
    for (Eigen::Index i = 0; i < e.size(); ++i) {
      const double r = std::max(std::abs(e[i]), tiny);
      e[i] = Complex(std::log(r), std::arg(e[i])) / sampled->dt;
    }
    return e;
  }
  [[nodiscard]] Eigen::VectorXcd block(Complex lambda, const Eigen::MatrixXd& M_) const {
    return rates(block_eigenvalues(A(), M_, lambda));
  }
};

Prepared prepare(const ScenarioSpec& s, const StabilityOptions& opt) {
  if (!std::isfinite(opt.course)) bad("course must be finite");
  if (!(opt.tolerance >= 0.0) || !std::isfinite(opt.tolerance)) bad("tolerance must be >= 0");
  Prepared p{linearize_uav(s, opt.course), std::nullopt, {}, {}, {}};
  p.topology = &s.topology;
  if (!s.leader.enabled) p.lap = laplacian_spectrum(s.topology, opt.dense_solver);
  if (opt.sampled) p.sampled = sample_uav(p.model, s);
  if (s.leader.enabled) {
    p.leader = true;
    p.pinning = Eigen::Map<const Eigen::VectorXd>(
        s.leader.weights.data(), static_cast<Eigen::Index>(s.leader.weights.size()));
    p.leader_blocks = s.sync.mode == SyncMode::kOff;
    std::vector<int> pinned;
    for (int i = 0; i < s.topology.n(); ++i) {
      if (p.pinning[i] > 0.0) pinned.push_back(i);
    }
    const std::vector<int> reach = s.topology.reached_from(pinned);
    std::vector<char> in(static_cast<std::size_t>(s.topology.n()), 0);
    for (const int i : reach) in[i] = 1;
    for (int i = 0; i < s.topology.n(); ++i) {
      if (!in[i]) p.unreached.push_back(i);
    }
    if (p.unreached.empty()) p.roots = pinned;
    p.lap = pinned_spectrum(s.topology, p.pinning, 1.0, opt.dense_solver);
    return p;
  }
  p.reduced0 = p.rates(reduced_eigenvalues(p.A(), p.model.rigid_basis));
  p.roots = s.topology.spanning_tree_roots();
  return p;
}

struct Sweep {
  double margin;
  double radius;
};

// Margin and spectral radius at (γ, weight scale), one block per Laplacian eigenvalue with
// Im λ >= 0 (a conjugate block has the conjugate spectrum).
Sweep sweep_point(const Prepared& p, double gamma, double scale, double pin = 1.0) {
  if (p.leader) {
    Eigen::VectorXcd e, lam;
    Eigen::VectorXi idx;
    p.leader_spectrum(gamma, scale, pin, {}, e, idx, lam);
    return {max_real(e), max_abs(e)};
  }
  const Eigen::MatrixXd M = p.M(gamma);
  Sweep out{max_real(p.reduced0), max_abs(p.reduced0)};
  if (p.lap.zero_count > 1) out.margin = std::max(out.margin, 0.0);
  const Eigen::VectorXcd& lam = p.lap.eigenvalues;
  for (Eigen::Index k = p.lap.zero_count; k < lam.size(); ++k) {
    if (lam[k].imag() < 0.0) continue;
    const Eigen::VectorXcd e = p.block(scale * lam[k], M);
    out.margin = std::max(out.margin, max_real(e));
    out.radius = std::max(out.radius, max_abs(e));
  }
  return out;
}

bool verdict(const Prepared& p, const Sweep& w, double tolerance) {
  return !p.roots.empty() && w.margin < -tolerance * std::max(1.0, w.radius);
}

void finish(StabilityResult& r, const Prepared& p, const StabilityOptions& opt) {
  const Eigen::Index N = r.eigenvalues.size();
  r.has_spanning_tree = !p.roots.empty();
  r.spanning_tree_roots = p.roots;
  r.laplacian_eigenvalues = p.lap.eigenvalues;
  r.laplacian_zero_count = p.lap.zero_count;
  r.states_per_uav = p.model.states();
  const int rigid = p.rigid();
  r.rigid_motion_eigenvalues = r.eigenvalues.head(rigid);
  r.spectral_radius = max_abs(r.eigenvalues);
  r.tolerance = opt.tolerance * std::max(1.0, r.spectral_radius);
  r.max_real_part = -std::numeric_limits<double>::infinity();
  Eigen::Index crit = -1;
  for (Eigen::Index i = rigid; i < N; ++i) {
    const double re = r.eigenvalues[i].real();
    // Ties: prefer the eigenvalue with Im >= 0 of a conjugate pair.
    if (re > r.max_real_part || (re == r.max_real_part && crit >= 0 &&
                                 r.eigenvalues[i].imag() > r.eigenvalues[crit].imag())) {
      r.max_real_part = re;
      crit = i;
    }
  }
  if (crit >= 0) {
    r.critical_eigenvalue = r.eigenvalues[crit];
    r.critical_laplacian_index = r.laplacian_index[crit];
  }
  r.marginal = crit >= 0 && std::abs(r.max_real_part) <= r.tolerance;
  r.stable = r.has_spanning_tree && r.max_real_part < -r.tolerance;

  const std::string of = p.leader ? " (block of eigenvalue " : " (block of Laplacian eigenvalue ";
  const std::string where =
      r.critical_laplacian_index >= 0
          ? of + cnum(r.laplacian_eigenvalues[r.critical_laplacian_index], 6) + ")"
          : "";
  std::string reason;
  const std::string outside =
      p.leader ? std::string("eigenvalues (the virtual leader leaves no rigid motion)")
               : "eigenvalues outside the " + std::to_string(rigid) + " rigid-motion ones";
  if (p.leader && !r.has_spanning_tree) {
    reason = "Not stable: UAVs " + uav_list(p.unreached) +
             " hear neither the virtual leader nor anyone who does, directly or through "
             "others, so they cannot follow it.";
  } else if (!r.has_spanning_tree) {
    std::string groups;
    for (std::size_t k = 0; k < p.lap.source_components.size(); ++k) {
      groups += (k ? "; " : "") + std::string("{") + uav_list(p.lap.source_components[k]) + "}";
    }
    reason = "Not stable: the communication graph has no directed spanning tree: " +
             std::to_string(p.lap.zero_count) +
             " groups of UAVs hear nobody outside their group (" + groups +
             "), so the groups cannot agree on one motion and each extra group adds " +
             std::to_string(kRigidMotionCount) + " eigenvalues at 0.";
  } else if (crit < 0) {
    reason = "Stable: a single UAV with an ideal inner loop has only its rigid motion.";
  } else if (r.marginal) {
    reason = "Not asymptotically stable: the largest real part of the " + outside + ", " +
             num(r.max_real_part, 3) + " at " + cnum(r.critical_eigenvalue) + where +
             ", is zero within the numerical tolerance " + num(r.tolerance, 2) + ".";
  } else if (r.stable) {
    reason = "Stable: all " + std::to_string(N - rigid) + " " + outside +
             " have negative real part; the slowest, " + cnum(r.critical_eigenvalue) + where +
             ", decays at " + num(-r.max_real_part, 4) + " 1/s.";
  } else {
    reason = "Not stable: eigenvalue " + cnum(r.critical_eigenvalue) + where +
             " has positive real part " + num(r.max_real_part, 4) +
             " 1/s, so the relative motion of the UAVs grows.";
  }
  if (r.sampled) {
    reason += " (Sampled loop at dt = " + num(r.dt) + " s; eigenvalues as rates log(z)/dt.)";
  }
  r.reason = reason;
}

}  // namespace

// ---------------------------------------------------------------------------- analysis
StabilityResult analyze_stability(const ScenarioSpec& s, StabilityMethod method,
                                  const StabilityOptions& opt) {
  const Prepared p = prepare(s, opt);
  const UavLinearization& m = p.model;
  const int nx = m.states(), n = s.topology.n();
  const Eigen::Index N = static_cast<Eigen::Index>(nx) * n;
  const int R = kRigidMotionCount;
  StabilityResult r;
  r.method = method;
  r.sampled = p.sampled.has_value();
  r.dt = r.sampled ? p.sampled->dt : 0.0;
  if (p.leader) {
    // No rigid motion is left: every block A − λ M, λ over L + diag(b), or the dense matrix
    // with the estimator (docs/stability.md, "A virtual leader").
    Eigen::VectorXcd lam;
    p.leader_spectrum(s.gamma, 1.0, 1.0, opt.dense_solver, r.eigenvalues, r.laplacian_index, lam);
    if (method == StabilityMethod::kDirect) r.laplacian_index.setConstant(-1);
    finish(r, p, opt);
    return r;
  }
  r.eigenvalues.resize(N);
  r.laplacian_index = Eigen::VectorXi::Constant(N, -1);
  r.eigenvalues.head(R).setZero();  // the rigid motion: structural zeros

  if (method == StabilityMethod::kDecomposed) {
    const Eigen::MatrixXd M = p.M(s.gamma);
    Eigen::Index at = R;
    auto put = [&](const Eigen::VectorXcd& e, int k) {
      r.eigenvalues.segment(at, e.size()) = e;
      r.laplacian_index.segment(at, e.size()).setConstant(k);
      at += e.size();
    };
    const Eigen::VectorXcd& lam = p.lap.eigenvalues;
    for (int k = 0; k < p.lap.zero_count; ++k) {
      if (k > 0) put(Eigen::VectorXcd::Zero(R), k);  // an extra group's own rigid motion
      put(p.reduced0, k);
    }
    // Conjugate Laplacian eigenvalues give conjugate blocks: solve one of each pair. The
    // real Schur form returns the pairs exactly conjugate.
    std::map<std::pair<double, double>, std::vector<int>> solved;  // (re, im) with im > 0
    std::vector<Eigen::VectorXcd> cache(static_cast<std::size_t>(n));
    for (int k = p.lap.zero_count; k < n; ++k) {
      if (lam[k].imag() < 0.0) continue;
      cache[k] = p.block(lam[k], M);
      if (lam[k].imag() > 0.0) solved[{lam[k].real(), lam[k].imag()}].push_back(k);
      put(cache[k], k);
    }
    for (int k = p.lap.zero_count; k < n; ++k) {
      if (lam[k].imag() >= 0.0) continue;
      auto it = solved.find({lam[k].real(), -lam[k].imag()});
      if (it != solved.end() && !it->second.empty()) {
        put(cache[it->second.back()].conjugate(), k);
        it->second.pop_back();
      } else {
        put(p.block(lam[k], M), k);
      }
    }
  } else {
    // The paper's method: eigenvalues of the dense A_all. The rigid-motion subspace
    // 1_n ⊗ U is invariant (L 1 = 0) and sits in 2×2 Jordan blocks, which a dense solver
    // returns as a cloud of size ~sqrt(eps) around 0; it is taken out first by an exact
    // orthogonal similarity (QR of 1_n ⊗ U), so nothing is identified by being small.
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd A_all =
        Eigen::kroneckerProduct(I, p.A()).eval() -
        Eigen::kroneckerProduct(s.topology.laplacian(), p.M(s.gamma)).eval();
    const Eigen::MatrixXd U = Eigen::kroneckerProduct(Eigen::VectorXd::Ones(n), m.rigid_basis);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(U);
    Eigen::MatrixXd T = A_all;
    T.applyOnTheLeft(qr.householderQ().adjoint());
    T.applyOnTheRight(qr.householderQ());
    const double scale = std::max(A_all.norm(), std::numeric_limits<double>::min());
    r.deflation_residual = T.bottomLeftCorner(N - R, R).norm() / scale;
    const Eigen::MatrixXd T22 = T.bottomRightCorner(N - R, N - R);
    r.eigenvalues.tail(N - R) =
        p.rates(opt.dense_solver ? opt.dense_solver(T22, false) : dense_eigenvalues(T22, false));
  }
  finish(r, p, opt);
  return r;
}

Eigen::MatrixXd stability_margins(const ScenarioSpec& s,
                                  const Eigen::Ref<const Eigen::VectorXd>& gammas,
                                  const Eigen::Ref<const Eigen::VectorXd>& scales,
                                  const StabilityOptions& opt) {
  if (!gammas.allFinite()) bad("gammas must be finite");
  if (!scales.allFinite() || (scales.size() && !(scales.minCoeff() > 0.0))) {
    bad("weight scales must be finite and > 0");
  }
  const Prepared p = prepare(s, opt);
  Eigen::MatrixXd out(gammas.size(), scales.size());
  for (Eigen::Index i = 0; i < gammas.size(); ++i) {
    for (Eigen::Index j = 0; j < scales.size(); ++j)
      out(i, j) = sweep_point(p, gammas[i], scales[j]).margin;
  }
  return out;
}

std::optional<double> critical_gamma(const ScenarioSpec& s, double low, double high,
                                     const CriticalGammaOptions& opt) {
  if (!std::isfinite(low) || !std::isfinite(high) || !(low < high)) {
    bad("critical_gamma: need finite low < high, got low = " + num(low) + ", high = " + num(high));
  }
  if (opt.samples < 2) bad("critical_gamma: samples must be >= 2");
  if (!(opt.xtol > 0.0)) bad("critical_gamma: xtol must be > 0");
  const Prepared p = prepare(s, opt.stability);
  if (p.roots.empty()) return std::nullopt;
  auto stable_at = [&](double g) {
    return verdict(p, sweep_point(p, g, 1.0), opt.stability.tolerance);
  };
  double prev = low;
  for (int k = 0; k < opt.samples; ++k) {
    const double g = k + 1 == opt.samples ? high : low + (high - low) * k / (opt.samples - 1);
    if (stable_at(g)) {
      if (k == 0) return g;
      double lo = prev, hi = g;  // unstable at lo, stable at hi
      const double tol = opt.xtol * std::max(1.0, high - low);
      while (hi - lo > tol) {
        const double mid = 0.5 * (lo + hi);
        (stable_at(mid) ? hi : lo) = mid;
      }
      return hi;
    }
    prev = g;
  }
  return std::nullopt;
}

std::optional<double> critical_leader_gain(const ScenarioSpec& s, double high,
                                           const CriticalGammaOptions& opt) {
  if (!s.leader.enabled) bad("critical_leader_gain: the scenario has no virtual leader");
  if (!std::isfinite(high) || !(high > 0.0)) {
    bad("critical_leader_gain: need a finite high > 0, got " + num(high));
  }
  if (opt.samples < 2) bad("critical_leader_gain: samples must be >= 2");
  if (!(opt.xtol > 0.0)) bad("critical_leader_gain: xtol must be > 0");
  const Prepared p = prepare(s, opt.stability);
  const double largest = p.pinning.maxCoeff();
  if (!(largest > 0.0)) bad("critical_leader_gain: guidance.leader.weights are all zero");
  if (!p.unreached.empty()) return 0.0;  // not stable at any gain
  // The gain b of the largest weight: the weights scaled by b / largest.
  auto stable_at = [&](double b) {
    return verdict(p, sweep_point(p, s.gamma, 1.0, b / largest), opt.stability.tolerance);
  };
  double prev = 0.0;
  for (int k = 1; k <= opt.samples; ++k) {
    const double b = high * k / opt.samples;
    if (!stable_at(b)) {
      if (k == 1) return 0.0;    // unstable already at the smallest gain scanned
      double lo = prev, hi = b;  // stable at lo, unstable at hi
      const double tol = opt.xtol * std::max(1.0, high);
      while (hi - lo > tol) {
        const double mid = 0.5 * (lo + hi);
        (stable_at(mid) ? lo : hi) = mid;
      }
      return lo;
    }
    prev = b;
  }
  return std::nullopt;
}

}  // namespace uavform
