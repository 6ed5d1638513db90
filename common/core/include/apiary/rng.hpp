// Seeded random numbers for the optimizers.
//
// Every stochastic component owns one Rng built from an explicit seed. The engine is
// std::mt19937_64, whose output sequence the C++ standard fixes; the distributions are
// written out here (not std::uniform_real_distribution, whose algorithm is left to the
// library), so the same seed gives the same numbers with any conforming compiler.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace apiary {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1): the top 53 bits of one draw.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Uniform integer in [0, n), n > 0 (multiply-shift; bias below 2^-32 for n < 2^32).
  int Index(int n) {
    const std::uint64_t r = engine_() >> 32;
    return static_cast<int>((r * static_cast<std::uint64_t>(n)) >> 32);
  }
  // Uniform integer in [0, n) other than `excluded` (n >= 2).
  int IndexOtherThan(int n, int excluded) {
    int k = Index(n - 1);
    return k >= excluded ? k + 1 : k;
  }
  // Standard normal (Box-Muller; one value per call, no cached second value, so the
  // stream position depends only on the number of calls).
  double Normal() {
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  std::uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace apiary
