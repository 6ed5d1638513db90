#include "apiary/app/bench_support.hpp"

#include "apiary/rng.hpp"

namespace apiary::app {

CandidateBatch NearTrim(const FormationProblem& p, int count, std::uint64_t seed) {
  Rng rng(seed);
  const Scenario& sc = p.scenario();
  CandidateBatch X(p.dimension(), count);
  for (int c = 0; c < count; ++c) {
    for (int i = 0; i < sc.num_uavs(); ++i) {
      const double v = sc.uavs[i].initial.v;
      const double drag = sc.airframe.drag_factor() * v * v;
      for (int s = 0; s < sc.cptd.segments; ++s) {
        X(p.index(i, s, 0), c) = drag * (1 + 0.05 * rng.Normal());
        X(p.index(i, s, 1), c) = 1 + 0.05 * rng.Normal();
        X(p.index(i, s, 2), c) = 0.05 * rng.Normal();
      }
    }
    X(p.dt_index(), c) = rng.Uniform(10, 30);
    X.col(c) = X.col(c).cwiseMax(p.lower()).cwiseMin(p.upper());
  }
  return X;
}

}  // namespace apiary::app
