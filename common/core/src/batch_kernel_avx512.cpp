// The batch kernel for AVX-512F: 8 candidates per register. Compiled with -mavx512f -mfma.
// GCC 12's avx512fintrin.h trips -Wmaybe-uninitialized in _mm512_sqrt_pd (its own
// _mm512_undefined_pd); not our code.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#include <sleef.h>

#include "batch_kernel.hpp"
#include "rollout.hpp"

namespace apiary::detail {
namespace {

struct Avx512 {
  using Vec = __m512d;
  static constexpr int kWidth = 8;
  static Vec Set(double a) { return _mm512_set1_pd(a); }
  static Vec Load(const double* p) { return _mm512_load_pd(p); }
  static void Store(double* p, Vec a) { _mm512_storeu_pd(p, a); }
  static Vec Sqrt(Vec a) { return _mm512_sqrt_pd(a); }
  static void SinCos(Vec a, Vec& s, Vec& c) {
    const Sleef___m512d_2 r = Sleef_sincosd8_u35avx512f(a);
    s = r.x;
    c = r.y;
  }
  template <class M>
  static bool Any(M m) {
    const __m512i i = reinterpret_cast<__m512i>(m);
    return _mm512_test_epi64_mask(i, i) != 0;
  }
  template <class M>
  static M AndNot(M a, M b) {
    return a & ~b;
  }
  template <class M>
  static void StoreMask(long long* p, M m) {
    _mm512_storeu_si512(p, reinterpret_cast<__m512i>(m));
  }
};

}  // namespace

void BatchRolloutAvx512(const Scenario& sc, const double* candidates, int count, Objective* out) {
  Rollout<Avx512>(sc, candidates, count, out, sc.cptd.substeps);
}

}  // namespace apiary::detail
