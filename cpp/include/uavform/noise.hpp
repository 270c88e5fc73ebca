// Deterministic random streams for the measurement noise, Eqs. (27)–(29) (docs/synchronization.md).
//
// One stream per (seed, run index, UAV index): the key is
//   key = splitmix64(splitmix64(splitmix64(seed) ^ run) ^ uav)        (stream_key)
// and seeds a xoshiro256** generator (Blackman & Vigna 2018) with four successive
// splitmix64 outputs of the key. Normals come from the
// Marsaglia polar method written here, so results do not depend on the standard library's
// std::normal_distribution. A run's noise therefore depends only on (seed, run, UAV),
// never on thread count, executor or batch split.
#pragma once

#include <cmath>
#include <cstdint>

namespace uavform {

inline constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline constexpr std::uint64_t stream_key(std::uint64_t seed, std::uint64_t run,
                                          std::uint64_t uav) {
  return splitmix64(splitmix64(splitmix64(seed) ^ run) ^ uav);
}

// The streams of the real-world conditions are keyed apart from the measurement noise's, so
// that switching one on never changes another's realization (docs/montecarlo.md):
//   key = splitmix64(stream_key(seed, run, index) ^ domain)
// with one constant per domain; index is the UAV, the link (the topology's CSR order), or 0
// for a stream a whole formation shares.
enum class StreamDomain : std::uint64_t {
  kTurbulence = 0x5475726275ULL,   // "Turbu": Dryden turbulence
  kCommonNoise = 0x436f6d6d6fULL,  // "Commo": the common part of the position error
  kNetwork = 0x4e6574776fULL,      // "Netwo": delays' jitter and losses of the radio
};

inline constexpr std::uint64_t domain_stream_key(StreamDomain domain, std::uint64_t seed,
                                                 std::uint64_t run, std::uint64_t index) {
  return splitmix64(stream_key(seed, run, index) ^ static_cast<std::uint64_t>(domain));
}

// The xoshiro256** generator of one stream: uniforms and raw 64-bit draws.
class UniformStream {
 public:
  UniformStream() : UniformStream(0) {}
  explicit UniformStream(std::uint64_t key) {
    std::uint64_t x = key;
    for (auto& s : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      s = splitmix64(x);
    }
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

// The same generator with standard normals.
class NormalStream : public UniformStream {
 public:
  NormalStream() = default;
  explicit NormalStream(std::uint64_t key) : UniformStream(key) {}

  // Standard normal (Marsaglia polar method; the second value is cached).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace uavform
