// The ziggurat's layers (noise.hpp, docs/montecarlo.md): 128 layers of equal area v under
// f(x) = exp(−x²/2), x ≥ 0, for r = 3.442619855899 and v = 9.91256303526217e-3 (Marsaglia &
// Tsang 2000). Layer i ≥ 1 is the box [0, x[i]] × [f(x[i]), f(x[i+1])]; layer 0 is the strip
// [0, x[0]] × [0, f(r)] of area v, of which the part beyond r stands for the tail.
#include "uavform/noise.hpp"

#include <cmath>

namespace uavform {

const ZigguratStream::Tables& ZigguratStream::tables() {
  static const Tables t = [] {
    constexpr double r = 3.442619855899, v = 9.91256303526217e-3;
    const auto f = [](double x) { return std::exp(-0.5 * x * x); };
    Tables z{};
    z.x[0] = v / f(r);
    z.x[1] = r;
    for (int i = 1; i < 127; ++i) z.x[i + 1] = std::sqrt(-2.0 * std::log(v / z.x[i] + f(z.x[i])));
    z.x[128] = 0.0;
    for (int i = 0; i <= 128; ++i) z.f[i] = f(z.x[i]);
    return z;
  }();
  return t;
}

}  // namespace uavform
