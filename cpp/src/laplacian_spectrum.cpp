// The Laplacian spectrum for the stability analysis (docs/stability.md): the in-degree
// Laplacian's eigenvalues by strongly connected components, with its structural zeros
// exact, and the double-integrator consensus condition of Yu, Chen & Cao (2010).
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <complex>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "stability_internal.hpp"
#include "uavform/simulation.hpp"
#include "uavform/spec_error.hpp"
#include "uavform/stability.hpp"

namespace uavform {

using namespace stability_internal;

// ---------------------------------------------------------------------------- Laplacian
Eigen::VectorXcd dense_eigenvalues(const Eigen::MatrixXd& a, bool symmetric) {
  if (!symmetric) return eig_real(a);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(a, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) throw std::runtime_error("stability: eigensolver failed");
  return es.eigenvalues().cast<Complex>();
}

LaplacianSpectrum laplacian_spectrum(const Topology& g, const DenseEigenvalues& solver) {
  const int n = g.n();
  const Topology::Components cc = g.strong_components();
  const int ncomp = cc.count;
  const std::vector<char>& source = cc.source;
  std::vector<std::vector<int>> members(ncomp);
  for (int i = 0; i < n; ++i) members[cc.of[i]].push_back(i);
  LaplacianSpectrum out;
  // The blocks are solved dense: the n × n Laplacian, the largest block beside it, its
  // deflated copy and the solver's own (measured: about 3 n² doubles for a symmetric block, 5.4
  // n² for a nonsymmetric one). Refused before allocating when that would not fit in the memory
  // available.
  {
    const double bytes = 6.0 * sizeof(double) * static_cast<double>(n) * static_cast<double>(n);
    const auto available = static_cast<double>(available_memory_bytes());
    if (bytes > available) {
      throw SpecError("topology", "the stability analysis of " + std::to_string(n) +
                                      " UAVs solves the Laplacian as dense n x n blocks, about " +
                                      std::to_string(static_cast<std::uint64_t>(bytes)) +
                                      " bytes, more than the " +
                                      std::to_string(static_cast<std::uint64_t>(available)) +
                                      " bytes available");
    }
  }
  const Eigen::MatrixXd Lfull = g.laplacian();
  out.symmetric = Lfull == Lfull.transpose();
  std::vector<Complex> rest;
  for (int c = 0; c < ncomp; ++c) {
    const std::vector<int>& idx = members[c];
    const auto m = static_cast<Eigen::Index>(idx.size());
    if (source[c]) {
      ++out.zero_count;
      out.source_components.push_back(idx);
    }
    if (m == 1) {
      if (!source[c]) rest.emplace_back(g.in_degree(idx[0]), 0.0);
      continue;
    }
    Eigen::MatrixXd Lc(m, m);
    for (Eigen::Index a = 0; a < m; ++a) {
      for (Eigen::Index b = 0; b < m; ++b) Lc(a, b) = Lfull(idx[a], idx[b]);
    }
    const bool sym = Lc == Lc.transpose();
    // A large symmetric block goes to the solver hook as it is, sparse, so that the hook can
    // take its band path (uavform/_spectrum.py); its structural zero (a source component's
    // L 1 = 0, simple in a strongly connected one) is then the eigenvalue of least magnitude,
    // dropped below. Otherwise the zero is deflated exactly first.
    const bool whole = sym && solver && m >= 256;
    Eigen::MatrixXd T;
    if (source[c] && !whole) {
      // L_cc 1 = 0: deflate the ones vector exactly with one Householder reflector.
      Eigen::HouseholderQR<Eigen::MatrixXd> qr(Eigen::MatrixXd::Ones(m, 1));
      Eigen::MatrixXd t = Lc;
      t.applyOnTheLeft(qr.householderQ().adjoint());
      t.applyOnTheRight(qr.householderQ());
      T = t.bottomRightCorner(m - 1, m - 1);
    }
    const Eigen::MatrixXd& B = T.size() != 0 ? T : Lc;  // the block solved
    // The reflector is symmetric, so T stays symmetric up to rounding (a symmetric solver
    // reads one triangle).
    const Eigen::VectorXcd e = solver ? solver(B, sym) : dense_eigenvalues(B, sym);
    if (e.size() != B.rows()) throw std::runtime_error("stability: eigensolver hook failed");
    Eigen::Index zero = -1;  // the structural zero computed with the block, left out
    if (source[c] && whole) e.cwiseAbs().minCoeff(&zero);
    for (Eigen::Index k = 0; k < e.size(); ++k) {
      if (k != zero) rest.push_back(sym ? Complex(e[k].real(), 0.0) : e[k]);
    }
  }
  std::sort(rest.begin(), rest.end(), [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() > b.imag();
  });
  out.eigenvalues.resize(n);
  out.eigenvalues.head(out.zero_count).setZero();
  for (std::size_t k = 0; k < rest.size(); ++k)
    out.eigenvalues[out.zero_count + static_cast<Eigen::Index>(k)] = rest[k];
  return out;
}

// ---------------------------------------------------------------------------- consensus
double consensus_condition(const Topology& g, const DenseEigenvalues& solver) {
  const LaplacianSpectrum lap = laplacian_spectrum(g, solver);
  if (lap.zero_count != 1) return std::numeric_limits<double>::infinity();
  double bound = 0.0;
  for (Eigen::Index k = 1; k < lap.eigenvalues.size(); ++k) {
    const Complex l = lap.eigenvalues[k];
    bound = std::max(bound, l.imag() * l.imag() / (l.real() * std::norm(l)));
  }
  return bound;
}

}  // namespace uavform
