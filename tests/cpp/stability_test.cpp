// Stability analysis (docs/stability.md): the per-UAV linearization against the simulator's own
// equations, the rigid-motion subspace, the Laplacian spectrum by components, direct versus
// decomposed spectra, the Yu–Chen–Cao condition, critical γ, input validation.
#include "uavform/stability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <random>
#include <unsupported/Eigen/KroneckerProduct>
#include <unsupported/Eigen/MatrixFunctions>

#include "uavform/guidance.hpp"

using namespace uavform;

namespace {

struct Design {
  AirframeParams p = paper_uav();
  TrimPoint t = trim(p, 38.0, 500.0);
  LinearModel lin = linearize(p, t);
  ServoGains g = design_servo_place(lin, default_poles_lon(), default_poles_lat());
};
const Design& design() {
  static const Design d;
  return d;
}

ScenarioSpec make_spec(const Topology& g, SimPlant plant, Conversion conv, SyncMode sync,
                       double gamma) {
  ScenarioSpec s;
  s.plant = plant;
  s.conversion = conv;
  s.gamma = gamma;
  s.topology = g;
  const int n = g.n();
  for (int i = 0; i < n; ++i) s.uavs.push_back(UavInit{{5.0 * i, 0.0, 500.0}, 38.0, 0.0, 0.0});
  s.offsets = Eigen::Matrix3Xd::Zero(3, n);
  if (plant != SimPlant::kPointMass) {
    const Design& d = design();
    s.servo.params = d.p;
    s.servo.trim = d.t;
    s.servo.gains = d.g;
    s.servo.saturation = false;
    s.linear = d.lin;
  }
  if (sync == SyncMode::kEstimator) s.sync = SyncSpec{sync, 0.2, 0.3, 0.25, 0.012};
  return s;
}

// The paper scenario's assumed topology (data/paper.toml): weight 0.02, roots U1–U3.
Topology paper_topology() {
  const double w = 0.02;
  return Topology(5, {{0, 1, w},
                      {0, 2, w},
                      {1, 0, w},
                      {2, 1, w},
                      {1, 2, w},
                      {1, 3, w},
                      {2, 4, w},
                      {4, 3, w},
                      {3, 4, w}});
}

// Random digraph with a directed spanning tree: node order[k] hears a random earlier node,
// plus random extra edges; weights uniform in [0.5, 1.5] times `scale`.
Topology random_tree_graph(int n, double p_extra, double scale, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int k = 1; k < n; ++k) {
    const int parent = order[std::uniform_int_distribution<int>(0, k - 1)(rng)];
    a(order[k], parent) = scale * (0.5 + u(rng));
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i != j && a(i, j) == 0.0 && u(rng) < p_extra) a(i, j) = scale * (0.5 + u(rng));
    }
  }
  return Topology::from_adjacency(a);
}

// Smallest t such that the two multisets can be matched pairwise within t (bottleneck
// matching: bisection over the sorted distances, augmenting-path bipartite matching).
double matched_distance(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b) {
  if (a.size() != b.size()) return std::numeric_limits<double>::infinity();
  const int n = static_cast<int>(a.size());
  Eigen::MatrixXd d(n, n);
  std::vector<double> all;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      d(i, j) = std::abs(a[i] - b[j]);
      all.push_back(d(i, j));
    }
  }
  std::sort(all.begin(), all.end());
  auto perfect = [&](double t) {
    std::vector<int> match(n, -1);
    std::vector<char> seen;
    std::function<bool(int)> augment = [&](int i) {
      for (int j = 0; j < n; ++j) {
        if (d(i, j) > t || seen[j]) continue;
        seen[j] = 1;
        if (match[j] < 0 || augment(match[j])) {
          match[j] = i;
          return true;
        }
      }
      return false;
    };
    for (int i = 0; i < n; ++i) {
      seen.assign(n, 0);
      if (!augment(i)) return false;
    }
    return true;
  };
  std::size_t lo = 0, hi = all.size() - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (perfect(all[mid]))
      hi = mid;
    else
      lo = mid + 1;
  }
  return all[lo];
}

struct Combo {
  SimPlant plant;
  Conversion conv;
  SyncMode sync;
};
const std::vector<Combo> kCombos = {
    {SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff},
    {SimPlant::kLinear, Conversion::kIntegrated, SyncMode::kOff},
    {SimPlant::kLinear, Conversion::kKinematic, SyncMode::kEstimator},
    {SimPlant::kLinear, Conversion::kIntegrated, SyncMode::kEstimator},
    {SimPlant::kPointMass, Conversion::kKinematic, SyncMode::kOff},
    {SimPlant::kPointMass, Conversion::kKinematic, SyncMode::kEstimator},
};

}  // namespace

TEST(StabilityModel, ConversionJacobianMatchesFiniteDifferences) {
  const Topology g(2, {{0, 1, 0.1}});
  for (double course : {0.0, 0.7, -2.5}) {
    const UavLinearization m = linearize_uav(
        make_spec(g, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6.0), course);
    const double V = design().t.airspeed;
    const Eigen::Vector3d v(V * std::cos(course), V * std::sin(course), 0.0);
    // H^a: the rates are linear in a, so a central difference is exact up to rounding.
    Eigen::Matrix3d H_fd, J_fd;
    const double h = 1e-3;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
      const RateCommand p = acceleration_to_rates(e, v), q = acceleration_to_rates(-e, v);
      H_fd.col(k) << (p.airspeed_rate - q.airspeed_rate) / (2 * h),
          (p.flight_path_rate - q.flight_path_rate) / (2 * h),
          (p.course_rate - q.course_rate) / (2 * h);
      // `integrated`: (|v_d|, atan2(v_z, |v_xy|), atan2(v_y, v_x)) differentiated in v_d.
      auto f = [](const Eigen::Vector3d& w) {
        return Eigen::Vector3d(w.norm(), std::atan2(w.z(), std::hypot(w.x(), w.y())),
                               std::atan2(w.y(), w.x()));
      };
      const double hv = 1e-5;
      const Eigen::Vector3d ev = hv * Eigen::Vector3d::Unit(k);
      J_fd.col(k) = (f(v + ev) - f(v - ev)) / (2 * hv);
    }
    EXPECT_LT((m.H - H_fd).norm(), 1e-12) << "course " << course;
    EXPECT_LT((m.H - J_fd).norm(), 1e-8) << "course " << course;
    EXPECT_LT((m.H * m.G - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(StabilityModel, RigidBasisIsInvariantAndNilpotent) {
  const Topology g(3, {{0, 1, 0.1}, {1, 2, 0.1}, {2, 0, 0.1}});
  for (const Combo& c : kCombos) {
    const UavLinearization m = linearize_uav(make_spec(g, c.plant, c.conv, c.sync, 6.0), 0.4);
    const Eigen::MatrixXd& U = m.rigid_basis;
    ASSERT_EQ(U.cols(), kRigidMotionCount);
    const Eigen::MatrixXd N = U.colPivHouseholderQr().solve(m.A * U);
    const double scale = m.A.norm() * U.norm();
    EXPECT_LT((m.A * U - U * N).norm(), 1e-12 * scale);
    EXPECT_LT((N * N).norm(), 1e-10 * N.norm() + 1e-12);  // 2×2 Jordan blocks at 0
    EXPECT_GT(N.norm(), 0.1);  // a velocity change moves the formation: not semisimple
    // The coupling annihilates a uniform motion of all UAVs only through L 1 = 0; M itself
    // sees the velocity part of U.
    EXPECT_GT((m.M(6.0) * U).norm(), 0.0);
  }
}

namespace {

// A tiny perturbation of the straight-flight equilibrium (course 0.7 rad) flown by the
// simulator, with the matching initial state of the linearization.
struct Perturbation {
  ScenarioSpec spec;
  UavLinearization model;
  Eigen::VectorXd x0;
  Eigen::Matrix3d H;  // H^a at the course, for the point mass's (V, γ, χ) outputs
  Eigen::Vector3d vstar;
  double course = 0.7, V = 38.0;
};

Perturbation perturbation(const Combo& c) {
  const Topology g(3, {{0, 1, 0.15}, {1, 0, 0.1}, {0, 2, 0.1}, {1, 2, 0.2}});
  Perturbation P;
  P.spec = make_spec(g, c.plant, c.conv, c.sync, 3.0);
  P.model = linearize_uav(P.spec, P.course);
  P.H = linearize_uav(make_spec(g, SimPlant::kLinear, c.conv, SyncMode::kOff, 3.0), P.course).H;
  const int n = g.n(), nx = P.model.states();
  P.vstar << P.V * std::cos(P.course), P.V * std::sin(P.course), 0.0;
  P.x0 = Eigen::VectorXd::Zero(n * nx);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d dp(1e-2 * (i - 1), -7e-3 * i, 4e-3 * (2 - i));
    const double dV = 2e-3 * (i - 1), dg = 1e-4 * (i % 2 ? 1 : -1), dc = 1.5e-4 * (i - 1);
    UavInit& u = P.spec.uavs[i];
    u.position = P.spec.offsets.col(i) + dp;
    u.airspeed = P.V + dV;
    u.flight_path_angle = dg;
    u.course = P.course + dc;
    const Eigen::Vector3d v0 =
        u.airspeed * Eigen::Vector3d(std::cos(dg) * std::cos(u.course),
                                     std::cos(dg) * std::sin(u.course), std::sin(dg));
    auto x = P.x0.segment(i * nx, nx);
    const UavLinearization& m = P.model;
    if (c.plant == SimPlant::kLinear) {
      x[0] = dV;
      x[2] = dg;
      x[8] = dc;
      if (c.conv == Conversion::kKinematic)
        x.segment(m.reference_offset, 3) << dV, dg, dc;
      else
        x.segment(m.reference_offset, 3) = v0 - P.vstar;
    } else {
      x.segment(m.reference_offset, 3) = v0 - P.vstar;
    }
    x.segment(m.position_offset, 3) = dp;
    if (c.sync == SyncMode::kEstimator) x.segment(m.position_offset == 0 ? 6 : 22, 3) = dp;
  }
  return P;
}

// Per record (after the first) and UAV: position (3), V, γ, χ, bank deviations.
std::vector<Eigen::VectorXd> simulated(const Perturbation& P, double dt, double T,
                                       std::vector<double>& times) {
  ScenarioSpec s = P.spec;
  s.duration = T;
  s.dt = dt;
  s.record_every = static_cast<int>(std::lround(0.5 / dt));
  const SimulationOutput o = simulate(s, 0);
  EXPECT_FALSE(o.diverged);
  const int n = s.topology.n();
  std::vector<Eigen::VectorXd> out;
  times.clear();
  for (Eigen::Index r = 1; r < o.records; ++r) {
    const double t = o.time[r];
    times.push_back(t);
    Eigen::VectorXd y(7 * n);
    for (int i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a)
        y[7 * i + a] = o.position(r, 3 * i + a) - s.offsets(a, i) - P.vstar[a] * t;
      y.segment(7 * i + 3, 4) << o.airspeed(r, i) - P.V, o.flight_path_angle(r, i),
          o.course(r, i) - P.course, o.bank(r, i);
    }
    out.push_back(y);
  }
  return out;
}

// The same outputs from a state of the linearization.
Eigen::VectorXd observed(const Perturbation& P, const Eigen::VectorXd& x) {
  const UavLinearization& m = P.model;
  const int nx = m.states(), n = static_cast<int>(x.size()) / nx;
  Eigen::VectorXd y(7 * n);
  for (int i = 0; i < n; ++i) {
    const auto xi = x.segment(i * nx, nx);
    y.segment(7 * i, 3) = xi.segment(m.position_offset, 3);
    if (m.plant == SimPlant::kLinear)
      y.segment(7 * i + 3, 4) << xi[0], xi[2] - xi[1], xi[8] + xi[6], xi[7];
    else
      y.segment(7 * i + 3, 4) << P.H * xi.segment(m.reference_offset, 3), 0.0;
  }
  return y;
}

// Largest relative error over the output groups (positions, V, γ, χ, bank).
double group_error(const std::vector<Eigen::VectorXd>& got,
                   const std::vector<Eigen::VectorXd>& want) {
  double err = 0;
  for (int group = 0; group < 5; ++group) {
    const int lo = group == 0 ? 0 : group + 2, hi = group == 0 ? 3 : group + 3;
    double worst = 0, size = 0;
    for (std::size_t r = 0; r < want.size(); ++r) {
      for (Eigen::Index k0 = 0; k0 < want[r].size(); k0 += 7) {
        for (Eigen::Index k = k0 + lo; k < k0 + hi; ++k) {
          worst = std::max(worst, std::abs(got[r][k] - want[r][k]));
          size = std::max(size, std::abs(want[r][k]));
        }
      }
    }
    if (size > 0) err = std::max(err, worst / size);  // no bank for the point mass
  }
  return err;
}

const std::vector<Combo> kPerturbationCombos = {kCombos[0], kCombos[3], kCombos[5]};

}  // namespace

// The linearization is checked against the simulator itself: a tiny perturbation is flown
// and compared with exp(A_all t) x0. The simulator samples at dt (zero-order hold, Euler
// integrators), so the difference is O(dt) plus O(perturbation²); the Richardson
// extrapolation 2 y(dt/2) − y(dt) removes the O(dt) part and must land on the prediction.
TEST(StabilityModel, MatchesSimulatorUnderTinyPerturbation) {
  for (const Combo& c : kPerturbationCombos) {
    const Perturbation P = perturbation(c);
    const Eigen::MatrixXd A_all = formation_matrix(P.model, P.spec.topology, P.spec.gamma);
    std::vector<double> t1, t2;
    const auto coarse = simulated(P, 2e-3, 5.0, t1), fine = simulated(P, 1e-3, 5.0, t2);
    ASSERT_EQ(t1, t2);
    std::vector<Eigen::VectorXd> pred, extrapolated;
    for (std::size_t r = 0; r < t1.size(); ++r) {
      pred.push_back(observed(P, (A_all * t1[r]).exp() * P.x0));
      extrapolated.push_back(2.0 * fine[r] - coarse[r]);
    }
    const double err = group_error(fine, pred), err_x = group_error(extrapolated, pred);
    SCOPED_TRACE(testing::Message()
                 << "plant " << static_cast<int>(c.plant) << " conversion "
                 << static_cast<int>(c.conv) << " sync " << static_cast<int>(c.sync) << ": error "
                 << err << ", extrapolated " << err_x);
    EXPECT_LT(err, 3e-2);
    // What is left is O(dt²) + O(perturbation²) (~1e-4 here: (V, γ, χ) are nonlinear in v).
    EXPECT_LT(err_x, std::max(0.1 * err, 3e-4));
  }
}

// The sampled linearization reproduces the simulator step by step at the paper's dt.
TEST(StabilitySampled, MatchesSimulatorStepForStep) {
  for (const Combo& c : kPerturbationCombos) {
    const Perturbation P = perturbation(c);
    ScenarioSpec s = P.spec;
    s.dt = 0.02;
    const SampledLinearization d = sample_uav(P.model, s);
    const Topology& g = s.topology;
    const Eigen::MatrixXd Phi_all =
        Eigen::kroneckerProduct(Eigen::MatrixXd::Identity(g.n(), g.n()), d.F).eval() -
        Eigen::kroneckerProduct(g.laplacian(), d.M(s.gamma)).eval();
    std::vector<double> t;
    const auto sim = simulated(P, 0.02, 5.0, t);
    std::vector<Eigen::VectorXd> pred;
    Eigen::VectorXd x = P.x0;
    int k = 0;
    for (double tr : t) {
      for (; k < std::lround(tr / 0.02); ++k) x = Phi_all * x;
      pred.push_back(observed(P, x));
    }
    // The continuous prediction at the same times, for comparison.
    const Eigen::MatrixXd A_all = formation_matrix(P.model, g, s.gamma);
    std::vector<Eigen::VectorXd> cont;
    for (double tr : t) cont.push_back(observed(P, (A_all * tr).exp() * P.x0));
    const double err = group_error(sim, pred), err_cont = group_error(sim, cont);
    SCOPED_TRACE(testing::Message()
                 << "plant " << static_cast<int>(c.plant) << " conversion "
                 << static_cast<int>(c.conv) << ": error " << err << ", continuous " << err_cont);
    // The perturbation² level (it halves with the amplitude): no O(dt) term left.
    EXPECT_LT(err, 1e-3);
    if (c.plant == SimPlant::kLinear) {
      EXPECT_LT(err, 0.1 * err_cont);
    }
  }
}

TEST(StabilitySampled, TendsToTheContinuousSpectrumAsDtShrinks) {
  std::mt19937 rng(21);
  for (const Combo& c : kCombos) {
    const Topology g = random_tree_graph(5, 0.4, c.plant == SimPlant::kPointMass ? 1.0 : 0.04, rng);
    ScenarioSpec s = make_spec(g, c.plant, c.conv, c.sync, 6.0);
    const StabilityResult cont = analyze_stability(s, StabilityMethod::kDecomposed);
    StabilityOptions o;
    o.sampled = true;
    double prev = 0.0;
    for (double dt : {4e-3, 2e-3, 1e-3}) {
      s.dt = dt;
      const StabilityResult r = analyze_stability(s, StabilityMethod::kDecomposed, o);
      EXPECT_TRUE(r.sampled);
      const double diff = std::abs(r.max_real_part - cont.max_real_part);
      if (prev > 1e-9) {
        EXPECT_LT(diff, 0.6 * prev) << "dt " << dt;  // first order
      }
      prev = diff;
      // Decomposed and direct agree for the sampled loop too.
      const StabilityResult dir = analyze_stability(s, StabilityMethod::kDirect, o);
      EXPECT_LT(matched_distance(r.eigenvalues, dir.eigenvalues), 1e-8 * r.spectral_radius);
    }
  }
}

TEST(StabilityLaplacian, ComponentsMatchDenseEigenvaluesWithStructuralZeros) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + trial % 13;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i != j && u(rng) < 0.25) a(i, j) = 0.2 + u(rng);
      }
    }
    if (trial % 5 == 0) a = (a + a.transpose()).eval();  // undirected: symmetric path
    const Topology g = Topology::from_adjacency(a);
    const LaplacianSpectrum s = laplacian_spectrum(g);
    ASSERT_EQ(s.eigenvalues.size(), n);
    EXPECT_EQ(s.zero_count, static_cast<int>(s.source_components.size()));
    EXPECT_EQ(s.zero_count == 1, g.has_spanning_tree());
    for (int k = 0; k < s.zero_count; ++k) EXPECT_EQ(s.eigenvalues[k], std::complex<double>(0.0));
    for (int k = s.zero_count; k < n; ++k) EXPECT_GT(s.eigenvalues[k].real(), 1e-12);
    const Eigen::VectorXcd dense = g.laplacian().eigenvalues();
    EXPECT_LT(matched_distance(s.eigenvalues, dense), 1e-9 * (1.0 + dense.cwiseAbs().maxCoeff()));
  }
}

TEST(StabilityAnalysis, DirectMatchesDecomposedOnRandomScenarios) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 18; ++trial) {
    const Combo& c = kCombos[trial % kCombos.size()];
    const int n = 2 + (trial * 5) % 11;
    const double scale = c.plant == SimPlant::kPointMass ? 0.3 + u(rng) : 0.005 + 0.1 * u(rng);
    const Topology g = random_tree_graph(n, 0.3, scale, rng);
    const double gamma = -4.0 + 14.0 * u(rng);
    const ScenarioSpec s = make_spec(g, c.plant, c.conv, c.sync, gamma);
    const StabilityResult dec = analyze_stability(s, StabilityMethod::kDecomposed);
    const StabilityResult dir = analyze_stability(s, StabilityMethod::kDirect);
    SCOPED_TRACE(testing::Message() << "trial " << trial << " n " << n << " gamma " << gamma);
    ASSERT_EQ(dec.eigenvalues.size(), dir.eigenvalues.size());
    EXPECT_LT(matched_distance(dec.eigenvalues, dir.eigenvalues), 1e-8 * dec.spectral_radius);
    EXPECT_LT(dir.deflation_residual, 1e-13);
    EXPECT_EQ(dec.stable, dir.stable);
    EXPECT_NEAR(dec.max_real_part, dir.max_real_part, 1e-8 * dec.spectral_radius);
    EXPECT_EQ(dec.rigid_motion_eigenvalues, Eigen::VectorXcd::Zero(kRigidMotionCount));
  }
}

TEST(StabilityAnalysis, SpectrumDoesNotDependOnCourseOrConversion) {
  std::mt19937 rng(3);
  const Topology g = random_tree_graph(5, 0.4, 0.03, rng);
  for (SyncMode sync : {SyncMode::kOff, SyncMode::kEstimator}) {
    const ScenarioSpec s = make_spec(g, SimPlant::kLinear, Conversion::kKinematic, sync, 5.0);
    const StabilityResult ref = analyze_stability(s, StabilityMethod::kDecomposed);
    for (double course : {0.9, -2.0, 3.1}) {
      StabilityOptions o;
      o.course = course;
      const StabilityResult r = analyze_stability(s, StabilityMethod::kDecomposed, o);
      EXPECT_LT(matched_distance(r.eigenvalues, ref.eigenvalues), 1e-9 * ref.spectral_radius);
    }
    // `integrated` keeps v_d with r = H^a v_d: a change of coordinates of the same loop.
    ScenarioSpec si = s;
    si.conversion = Conversion::kIntegrated;
    const StabilityResult ri = analyze_stability(si, StabilityMethod::kDecomposed);
    EXPECT_LT(matched_distance(ri.eigenvalues, ref.eigenvalues), 1e-9 * ref.spectral_radius);
  }
}

TEST(StabilityAnalysis, PaperTopologySignOfGammaAndMissingTree) {
  const Topology paper = paper_topology();
  ScenarioSpec s = make_spec(paper, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6);
  const StabilityResult ok = analyze_stability(s, StabilityMethod::kDecomposed);
  EXPECT_TRUE(ok.stable) << ok.reason;
  EXPECT_LT(ok.max_real_part, 0.0);
  EXPECT_EQ(ok.spanning_tree_roots, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(ok.reason.rfind("Stable", 0), 0u) << ok.reason;
  s.gamma = -6.0;  // the paper's printed sign (E1)
  const StabilityResult e1 = analyze_stability(s, StabilityMethod::kDecomposed);
  EXPECT_FALSE(e1.stable);
  EXPECT_GT(e1.max_real_part, 0.0);
  EXPECT_NE(e1.reason.find("positive real part"), std::string::npos) << e1.reason;
  // {0, 1} hear only each other and 2 hears nobody: two source groups, no spanning tree.
  const double w = 0.02;
  const Topology split(5, {{0, 1, w}, {1, 0, w}, {2, 4, w}, {4, 3, w}, {3, 4, w}});
  s.topology = split;
  s.gamma = 6.0;
  for (StabilityMethod method : {StabilityMethod::kDecomposed, StabilityMethod::kDirect}) {
    const StabilityResult r = analyze_stability(s, method);
    EXPECT_FALSE(r.has_spanning_tree);
    EXPECT_FALSE(r.stable);
    EXPECT_NE(r.reason.find("no directed spanning tree"), std::string::npos) << r.reason;
    EXPECT_EQ(r.laplacian_zero_count, 2);
  }
}

TEST(StabilityAnalysis, PointMassAgreesWithYuChenCao) {
  std::mt19937 rng(5);
  int checked = 0;
  for (int trial = 0; trial < 200 && checked < 60; ++trial) {
    const Topology g = random_tree_graph(3 + trial % 8, 0.35, 1.0, rng);
    const double bound = consensus_condition(g);
    if (!(bound > 1e-6)) continue;  // a real spectrum: any γ > 0 works
    ++checked;
    const double gc = std::sqrt(bound);
    ScenarioSpec s =
        make_spec(g, SimPlant::kPointMass, Conversion::kKinematic, SyncMode::kOff, 1.05 * gc);
    EXPECT_TRUE(analyze_stability(s, StabilityMethod::kDecomposed).stable);
    s.gamma = 0.95 * gc;
    EXPECT_FALSE(analyze_stability(s, StabilityMethod::kDecomposed).stable);
    s.gamma = -1.05 * gc;  // negative velocity gain: never
    EXPECT_FALSE(analyze_stability(s, StabilityMethod::kDecomposed).stable);
    // The critical γ of the point mass is the square root of the bound.
    const std::optional<double> crit = critical_gamma(s, 0.0, 3.0 * gc + 1.0);
    ASSERT_TRUE(crit.has_value());
    EXPECT_NEAR(*crit, gc, 1e-5 * (3.0 * gc + 1.0));
  }
  EXPECT_GE(checked, 60);
  // No spanning tree: no γ.
  EXPECT_TRUE(std::isinf(consensus_condition(Topology(3, {{0, 2, 1.0}, {1, 2, 1.0}}))));
}

TEST(StabilityAnalysis, CriticalGammaBracketsTheSignChange) {
  const Topology paper = paper_topology();
  ScenarioSpec s = make_spec(paper, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6);
  const std::optional<double> crit = critical_gamma(s, -10.0, 30.0);
  ASSERT_TRUE(crit.has_value());
  s.gamma = *crit;
  EXPECT_TRUE(analyze_stability(s, StabilityMethod::kDecomposed).stable);
  s.gamma = *crit - 1e-3;
  EXPECT_FALSE(analyze_stability(s, StabilityMethod::kDecomposed).stable);
  EXPECT_GT(*crit, 1.5);  // docs/scenarios.md: γ = 1.5 is unstable with these weights
  EXPECT_LT(*crit, 6.0);
  // The margin grid agrees with the point analyses.
  Eigen::VectorXd gammas(3), scales(2);
  gammas << -6.0, 2.0, 6.0;
  scales << 1.0, 2.0;
  const Eigen::MatrixXd grid = stability_margins(s, gammas, scales);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) {
      ScenarioSpec t = s;
      t.gamma = gammas[i];
      t.topology = paper.scaled(scales[j]);
      EXPECT_NEAR(grid(i, j), analyze_stability(t, StabilityMethod::kDecomposed).max_real_part,
                  1e-12);
    }
  }
}

TEST(StabilityInput, UnsupportedCombinationsNameTheField) {
  const Topology g(2, {{0, 1, 0.1}});
  auto message = [](const ScenarioSpec& s) -> std::string {
    try {
      analyze_stability(s, StabilityMethod::kDecomposed);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  ScenarioSpec s = make_spec(g, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6.0);
  s.plant = SimPlant::kNonlinear;
  EXPECT_NE(message(s).find("plant = 'nonlinear'"), std::string::npos);
  s = make_spec(g, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6.0);
  s.sync = SyncSpec{SyncMode::kAcceleration, 0.2, 0.3, 0.01, 0.001};
  EXPECT_NE(message(s).find("sync.mode = 'acceleration'"), std::string::npos);
  s = make_spec(g, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6.0);
  s.frame = FormationFrame::kVelocity;
  EXPECT_NE(message(s).find("formation.frame"), std::string::npos);
  s = make_spec(g, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6.0);
  s.speed_max = 38.0;
  EXPECT_NE(message(s).find("speed_min/max"), std::string::npos);
  s = make_spec(g, SimPlant::kLinear, Conversion::kKinematic, SyncMode::kOff, 6.0);
  s.gamma = std::nan("");
  EXPECT_NE(message(s).find("gamma"), std::string::npos);
  EXPECT_THROW(critical_gamma(s, 1.0, 1.0), std::invalid_argument);
}
