#pragma once

// A small, portable, seedable random generator (splitmix64-seeded xoshiro256**), with its own
// uniform and normal draws, so that the same seed gives byte-identical datasets on any platform
// and standard library (std::normal_distribution is implementation-defined).

#include <array>
#include <cmath>
#include <cstdint>

namespace tb::gt {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) {
    for (auto& s : s_) s = splitmix(seed);
  }
  // An independent stream for a sub-task (patient, frame, effect), reproducible from the ids.
  static Rng derive(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
    std::uint64_t x = seed ^ 0x9E3779B97F4A7C15ull;
    x = splitmix(x) ^ (a * 0xBF58476D1CE4E5B9ull);
    x = splitmix(x) ^ (b * 0x94D049BB133111EBull);
    x = splitmix(x) ^ (c * 0xD6E8FEB86659FD93ull);
    return Rng(x);
  }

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
  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int uniform_int(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(uniform() * (hi - lo + 1));
  }
  bool chance(double p) { return uniform() < p; }
  // Standard normal by Box–Muller (one value per call; the pair's second is kept).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = uniform();
    while (u <= 1e-300) u = uniform();
    const double v = uniform();
    const double r = std::sqrt(-2.0 * std::log(u));
    spare_ = r * std::sin(6.283185307179586 * v);
    has_spare_ = true;
    return r * std::cos(6.283185307179586 * v);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  // A standard normal from a 4096-entry quantile table with linear interpolation: about 20x
  // cheaper than Box–Muller, for per-pixel sensor noise (tails beyond ±3.9σ are clipped).
  // Three table normals from one draw (20 bits each: 12 for the entry, 8 to interpolate).
  void fast_normal3(float out[3]) {
    const auto& table = normal_table();
    const std::uint64_t r = next();
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t bits = r >> (4 + 20 * k);
      const auto i = static_cast<std::uint32_t>((bits >> 8) & 0xFFF);
      const float f = static_cast<float>(bits & 0xFF) * (1.0f / 256.0f);
      out[k] = table[i] + f * (table[i + 1] - table[i]);
    }
  }
  float fast_normal() {
    const auto& table = normal_table();
    const std::uint64_t r = next();
    const std::uint32_t i = static_cast<std::uint32_t>(r >> 52);            // 12 bits
    const float f = static_cast<float>((r >> 28) & 0xFFFFFF) * 0x1.0p-24f;  // 24 bits
    return table[i] + f * (table[i + 1] - table[i]);
  }

 private:
  static std::uint64_t splitmix(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  static const std::array<float, 4097>& normal_table() {
    static const std::array<float, 4097> table = [] {
      std::array<float, 4097> t{};
      for (int i = 0; i <= 4096; ++i) {
        const double p = (i + 0.5) / 4097.0;
        t[static_cast<std::size_t>(i)] = static_cast<float>(inverse_normal_cdf(p));
      }
      return t;
    }();
    return table;
  }
  // Acklam's rational approximation (relative error < 1.2e-9).
  static double inverse_normal_cdf(double p) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    if (p < 0.02425) {
      const double q = std::sqrt(-2 * std::log(p));
      return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
             ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    if (p > 1 - 0.02425) return -inverse_normal_cdf(1 - p);
    const double q = p - 0.5, r = q * q;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }

  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace tb::gt
