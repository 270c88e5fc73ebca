// Stability analysis (docs/stability.md): the Laplacian spectrum by components, direct
// versus decomposed spectra, the Yu–Chen–Cao condition, critical γ, input validation. The
// model's own tests are in stability_model_test.cpp.
#include "uavform/stability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <optional>
#include <random>
#include <string>

#include "stability_test_support.hpp"

using namespace uavform;
using namespace uavform::stability_test;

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
