// Stability analysis, the model (docs/stability.md): the per-UAV linearization against the
// simulator's own equations, the rigid-motion subspace, the sampled loop.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>
#include <unsupported/Eigen/KroneckerProduct>
#include <unsupported/Eigen/MatrixFunctions>

#include "stability_test_support.hpp"
#include "uavform/guidance.hpp"
#include "uavform/stability.hpp"

using namespace uavform;
using namespace uavform::stability_test;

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
