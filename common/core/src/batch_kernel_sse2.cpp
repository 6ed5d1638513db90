// The batch kernel for baseline x86-64 (SSE2): 2 candidates per register. Runs on any
// x86-64 CPU; compiled with the default flags.
#include <emmintrin.h>
#include <sleef.h>

#include "batch_kernel.hpp"
#include "rollout.hpp"

namespace apiary::detail {
namespace {

struct Sse2 {
  using Vec = __m128d;
  static constexpr int kWidth = 2;
  static Vec Set(double a) { return _mm_set1_pd(a); }
  static Vec Load(const double* p) { return _mm_load_pd(p); }
  static void Store(double* p, Vec a) { _mm_storeu_pd(p, a); }
  static Vec Sqrt(Vec a) { return _mm_sqrt_pd(a); }
  static void SinCos(Vec a, Vec& s, Vec& c) {
    const Sleef___m128d_2 r = Sleef_sincosd2_u35sse2(a);
    s = r.x;
    c = r.y;
  }
  template <class M>
  static bool Any(M m) {
    return _mm_movemask_pd(reinterpret_cast<__m128d>(m)) != 0;
  }
  template <class M>
  static M AndNot(M a, M b) {
    return a & ~b;
  }
  template <class M>
  static void StoreMask(long long* p, M m) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), reinterpret_cast<__m128i>(m));
  }
};

}  // namespace

void BatchRolloutSse2(const Scenario& sc, const double* candidates, int count, Objective* out) {
  Rollout<Sse2>(sc, candidates, count, out, sc.cptd.substeps);
}

}  // namespace apiary::detail
