// Global-best particle swarm optimisation with inertia weight (Shi & Eberhart 1998) and
// velocity clamping; the paper's c1 = c2 = 2.01, w = 0.8 diverge without the clamp.
#include <cmath>

#include "algorithms.hpp"

namespace apiary::detail {

Pso::Pso(const Problem& problem, const PsoSettings& s, std::uint64_t seed)
    : Optimizer(problem, seed), s_(s) {
  vmax_ = s_.velocity_clamp * (hi_ - lo_);
  x_.resize(dim_, s_.particles);
  v_.resize(dim_, s_.particles);
}

const CandidateBatch& Pso::Ask() {
  if (!initialised_ && cycles_ == 0 && evaluations() == 0) {
    for (int p = 0; p < s_.particles; ++p) {
      InitialPoint(p, s_.particles, x_.col(p));
      for (int j = 0; j < dim_; ++j) v_(j, p) = rng_.Uniform(-vmax_[j], vmax_[j]);
    }
  }
  return x_;
}

void Pso::Tell(const std::vector<Objective>& results) {
  CheckTell(results, x_);
  CountEvaluations(static_cast<long long>(results.size()));
  if (!initialised_) {
    pbest_ = x_;
    pbest_obj_ = results;
    initialised_ = true;
  } else {
    for (int p = 0; p < s_.particles; ++p) {
      if (results[p].J < pbest_obj_[p].J) {
        pbest_.col(p) = x_.col(p);
        pbest_obj_[p] = results[p];
      }
    }
    ++cycles_;
  }
  for (int p = 0; p < s_.particles; ++p) {
    Consider(x_.col(p), results[p]);
    if (pbest_obj_[p].J < pbest_obj_[gbest_].J) gbest_ = p;
  }
  for (int p = 0; p < s_.particles; ++p) {
    for (int j = 0; j < dim_; ++j) {
      const double r1 = rng_.Uniform(), r2 = rng_.Uniform();
      double v = s_.inertia * v_(j, p) + s_.c1 * r1 * (pbest_(j, p) - x_(j, p)) +
                 s_.c2 * r2 * (pbest_(j, gbest_) - x_(j, p));
      v = std::min(std::max(v, -vmax_[j]), vmax_[j]);
      double x = x_(j, p) + v;
      if (x < lo_[j] || x > hi_[j]) {  // stop at the wall
        x = std::min(std::max(x, lo_[j]), hi_[j]);
        v = 0;
      }
      x_(j, p) = x;
      v_(j, p) = v;
    }
  }
  AfterMove();
}

}  // namespace apiary::detail
