// HPSOGA read as PSO with breeding (Lovbjerg, Rasmussen & Krink 2001): after each PSO
// step, each particle joins the breeding pool with probability p_breed; random pairs of
// the pool cross arithmetically with probability ga.p_crossover (positions by a random
// weight, velocities as the normalised sum scaled to each parent's speed); then each gene
// mutates with ga.p_mutation (non-uniform mutation). Personal bests are kept.
#include <cmath>

#include "algorithms.hpp"

namespace apiary::detail {

Hpsoga::Hpsoga(const Problem& problem, const HpsogaSettings& s, std::uint64_t seed)
    : Pso(problem, s.pso, seed), h_(s) {}

void Hpsoga::AfterMove() {
  pool_.clear();
  for (int p = 0; p < s_.particles; ++p) {
    if (rng_.Uniform() < h_.p_breed) pool_.push_back(p);
  }
  for (int i = static_cast<int>(pool_.size()) - 1; i > 0; --i) {  // Fisher-Yates
    std::swap(pool_[i], pool_[rng_.Index(i + 1)]);
  }
  for (std::size_t k = 0; k + 1 < pool_.size(); k += 2) {
    if (rng_.Uniform() >= h_.ga.p_crossover) continue;
    const int a = pool_[k], b = pool_[k + 1];
    const double r = rng_.Uniform();
    const Eigen::VectorXd xa = x_.col(a), xb = x_.col(b);
    x_.col(a) = r * xa + (1 - r) * xb;
    x_.col(b) = r * xb + (1 - r) * xa;
    const Eigen::VectorXd sum = v_.col(a) + v_.col(b);
    const double ns = sum.norm();
    if (ns > 0) {
      const double na = v_.col(a).norm(), nb = v_.col(b).norm();
      v_.col(a) = sum * (na / ns);
      v_.col(b) = sum * (nb / ns);
    }
  }
  for (int p = 0; p < s_.particles; ++p) {
    for (int j = 0; j < dim_; ++j) {
      if (rng_.Uniform() < h_.ga.p_mutation) {
        x_(j, p) = NonUniformMutation(rng_, x_(j, p), lo_[j], hi_[j], cycles_,
                                      h_.ga.expected_cycles, h_.ga.rho);
      }
    }
    Clip(x_.col(p));
  }
}

}  // namespace apiary::detail
