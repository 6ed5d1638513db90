// The batch kernel for AVX2 + FMA: 4 candidates per register. Compiled with -mavx2 -mfma.
#include <immintrin.h>
#include <sleef.h>

#include "batch_kernel.hpp"
#include "rollout.hpp"

namespace apiary::detail {
namespace {

struct Avx2 {
  using Vec = __m256d;
  static constexpr int kWidth = 4;
  static Vec Set(double a) { return _mm256_set1_pd(a); }
  static Vec Load(const double* p) { return _mm256_load_pd(p); }
  static void Store(double* p, Vec a) { _mm256_storeu_pd(p, a); }
  static Vec Sqrt(Vec a) { return _mm256_sqrt_pd(a); }
  static void SinCos(Vec a, Vec& s, Vec& c) {
    const Sleef___m256d_2 r = Sleef_sincosd4_u35avx2(a);
    s = r.x;
    c = r.y;
  }
  template <class M>
  static bool Any(M m) {
    return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0;
  }
  template <class M>
  static M AndNot(M a, M b) {
    return a & ~b;
  }
  template <class M>
  static void StoreMask(long long* p, M m) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), reinterpret_cast<__m256i>(m));
  }
};

}  // namespace

void BatchRolloutAvx2(const Scenario& sc, const double* candidates, int count, Objective* out) {
  Rollout<Avx2>(sc, candidates, count, out, sc.cptd.substeps);
}

}  // namespace apiary::detail
