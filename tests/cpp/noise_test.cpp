// The ziggurat normals of the turbulence streams (docs/montecarlo.md) against the closed forms of
// the standard normal: its layers' construction, the CDF (Kolmogorov–Smirnov), the moments, the
// tail beyond the base strip, and the stream's determinism.
#include "uavform/noise.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace {
using uavform::ZigguratStream;

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// Every layer has the area v of the base strip (which includes the tail beyond r), the top one
// included: with r and v to the published 13 digits the recursion closes at x = 0 within
// 1.2e-9 of v (a distortion of the top layer's share far below anything a sample can show).
TEST(Ziggurat, LayersHaveEqualAreas) {
  const auto& t = ZigguratStream::tables();
  const double r = t.x[1];
  const double tail = std::sqrt(std::numbers::pi / 2) * std::erfc(r / std::numbers::sqrt2);
  const double v = r * t.f[1] + tail;  // the base strip: the box under f(r) plus the tail
  EXPECT_NEAR(t.x[0] * t.f[1], v, 1e-12);
  for (int i = 1; i < 128; ++i) {
    EXPECT_NEAR(t.x[i] * (t.f[i + 1] - t.f[i]), v, i < 127 ? 1e-15 : 2e-11) << "layer " << i;
    EXPECT_GT(t.x[i], t.x[i + 1]);
  }
  EXPECT_EQ(t.x[128], 0.0);
  // The whole ziggurat covers the half normal's area √(π/2) with its overhangs.
  EXPECT_GT(128 * v, std::sqrt(std::numbers::pi / 2));
}

TEST(Ziggurat, DrawsAreStandardNormal) {
  ZigguratStream s(0x5eed);
  const int n = 1 << 20;
  std::vector<double> x(n);
  double m1 = 0, m2 = 0, m4 = 0;
  for (double& v : x) {
    v = s.normal();
    m1 += v;
    m2 += v * v;
    m4 += v * v * v * v;
  }
  m1 /= n;
  m2 /= n;
  m4 /= n;
  // Standard errors: 1/√n for the mean, √(2/n) for the variance, √(96/n) for E x⁴.
  EXPECT_LT(std::abs(m1), 4.0 / std::sqrt(n));
  EXPECT_LT(std::abs(m2 - 1.0), 4.0 * std::sqrt(2.0 / n));
  EXPECT_LT(std::abs(m4 - 3.0), 4.0 * std::sqrt(96.0 / n));
  std::sort(x.begin(), x.end());
  double ks = 0.0;
  for (int i = 0; i < n; ++i) {
    const double f = normal_cdf(x[static_cast<std::size_t>(i)]);
    ks = std::max({ks, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  // The 99.9 % quantile of √n D is 1.95.
  EXPECT_LT(std::sqrt(static_cast<double>(n)) * ks, 1.95);
  // The tail beyond the base strip's r (drawn by its own method): P(|x| > r) = erfc(r/√2).
  const double r = ZigguratStream::tables().x[1];
  const double p = std::erfc(r / std::numbers::sqrt2);
  const auto beyond = std::count_if(x.begin(), x.end(), [r](double v) { return std::abs(v) > r; });
  EXPECT_LT(std::abs(static_cast<double>(beyond) / n - p), 5.0 * std::sqrt(p / n));
}

TEST(Ziggurat, SameKeySameDraws) {
  ZigguratStream a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs = differs || x != c.normal();
  }
  EXPECT_TRUE(differs);
}

}  // namespace
