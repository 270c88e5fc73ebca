// The random streams (docs/montecarlo.md, docs/synchronization.md): the polar method's normals,
// which every stream draws, against the closed forms of the standard normal (the CDF by
// Kolmogorov–Smirnov, the moments, the tails), and the streams' determinism.
#include "uavform/noise.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

namespace {
using uavform::NormalStream;
using uavform::stream_key;

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// The sample's mean, E x² and E x⁴.
struct Moments {
  double m1 = 0.0, m2 = 0.0, m4 = 0.0;
};

Moments moments(const std::vector<double>& x) {
  Moments m;
  for (const double v : x) {
    m.m1 += v;
    m.m2 += v * v;
    m.m4 += v * v * v * v;
  }
  const auto n = static_cast<double>(x.size());
  return {m.m1 / n, m.m2 / n, m.m4 / n};
}

template <class Stream>
std::vector<double> draws(Stream& s, int n) {
  std::vector<double> x(static_cast<std::size_t>(n));
  for (double& v : x) v = s.normal();
  return x;
}

TEST(Noise, StreamsAreDeterministicAndDistinct) {
  NormalStream a(stream_key(7, 0, 1)), b(stream_key(7, 0, 1)), c(stream_key(7, 0, 2)),
      d(stream_key(8, 0, 1)), e(stream_key(7, 1, 1));
  std::set<double> firsts;
  for (int k = 0; k < 1000; ++k) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    if (k == 0) {
      firsts.insert(x);
      firsts.insert(c.normal());
      firsts.insert(d.normal());
      firsts.insert(e.normal());
    }
  }
  EXPECT_EQ(firsts.size(), 4u);
}

TEST(Noise, NormalMomentsAreStandard) {
  NormalStream s(stream_key(42, 0, 0));
  const Moments m = moments(draws(s, 200000));
  // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032 for the variance.
  EXPECT_NEAR(m.m1, 0.0, 0.011);
  EXPECT_NEAR(m.m2, 1.0, 0.016);
  EXPECT_NEAR(m.m4, 3.0, 0.08);
}

// A million draws against the standard normal: moments, Kolmogorov–Smirnov, and the tails.
TEST(Noise, DrawsAreStandardNormal) {
  NormalStream s(0x5eed);
  const int n = 1 << 20;
  std::vector<double> x = draws(s, n);
  const Moments m = moments(x);
  // Standard errors: 1/√n for the mean, √(2/n) for the variance, √(96/n) for E x⁴.
  EXPECT_LT(std::abs(m.m1), 4.0 / std::sqrt(n));
  EXPECT_LT(std::abs(m.m2 - 1.0), 4.0 * std::sqrt(2.0 / n));
  EXPECT_LT(std::abs(m.m4 - 3.0), 4.0 * std::sqrt(96.0 / n));
  std::sort(x.begin(), x.end());
  double ks = 0.0;
  for (int i = 0; i < n; ++i) {
    const double f = normal_cdf(x[static_cast<std::size_t>(i)]);
    ks = std::max({ks, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  // The 99.9 % quantile of √n D is 1.95.
  EXPECT_LT(std::sqrt(static_cast<double>(n)) * ks, 1.95);
  // The tails: P(|x| > 3.5) = erfc(3.5/√2).
  const double r = 3.5, p = std::erfc(r / std::numbers::sqrt2);
  const auto beyond = std::count_if(x.begin(), x.end(), [r](double v) { return std::abs(v) > r; });
  EXPECT_LT(std::abs(static_cast<double>(beyond) / n - p), 5.0 * std::sqrt(p / n));
}

}  // namespace
