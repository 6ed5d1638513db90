// Real-coded genetic algorithm: binary tournament selection, BLX-beta crossover with
// probability p_crossover, per-gene Michalewicz non-uniform mutation (exponent rho),
// and one elite kept from each generation to the next.
#include <algorithm>
#include <cmath>

#include "algorithms.hpp"

namespace apiary::detail {

double NonUniformMutation(Rng& rng, double x, double lo, double hi, int t, int horizon,
                          double rho) {
  const double frac = std::max(0.0, 1.0 - static_cast<double>(t) / horizon);
  const double r = rng.Uniform();
  const double shrink = 1.0 - std::pow(r, std::pow(frac, rho));
  if (rng.Uniform() < 0.5) return x + (hi - x) * shrink;
  return x - (x - lo) * shrink;
}

Ga::Ga(const Problem& problem, const GaSettings& s, std::uint64_t seed)
    : Optimizer(problem, seed), s_(s) {
  batch_.resize(dim_, s_.population);
}

const CandidateBatch& Ga::Ask() {
  if (!initialised_ && evaluations() == 0) {
    for (int p = 0; p < s_.population; ++p) InitialPoint(p, s_.population, batch_.col(p));
  }
  return batch_;
}

int Ga::Tournament() {
  const int a = rng_.Index(s_.population), b = rng_.Index(s_.population);
  return obj_[a].J <= obj_[b].J ? a : b;
}

void Ga::BuildOffspring() {
  for (int c = 0; c < s_.population; c += 2) {
    const int p1 = Tournament(), p2 = Tournament();
    const bool cross = rng_.Uniform() < s_.p_crossover;
    const bool second = c + 1 < s_.population;
    for (int j = 0; j < dim_; ++j) {
      const double a = pop_(j, p1), b = pop_(j, p2);
      if (cross) {
        const double lo = std::min(a, b), hi = std::max(a, b), I = hi - lo;
        batch_(j, c) = rng_.Uniform(lo - s_.beta * I, hi + s_.beta * I);
        if (second) batch_(j, c + 1) = rng_.Uniform(lo - s_.beta * I, hi + s_.beta * I);
      } else {
        batch_(j, c) = a;
        if (second) batch_(j, c + 1) = b;
      }
    }
  }
  for (int c = 0; c < s_.population; ++c) {
    for (int j = 0; j < dim_; ++j) {
      if (rng_.Uniform() < s_.p_mutation) {
        batch_(j, c) = NonUniformMutation(rng_, batch_(j, c), lo_[j], hi_[j], cycles_,
                                          s_.expected_cycles, s_.rho);
      }
    }
    Clip(batch_.col(c));
  }
}

void Ga::Tell(const std::vector<Objective>& results) {
  CheckTell(results, batch_);
  CountEvaluations(static_cast<long long>(results.size()));
  for (int p = 0; p < s_.population; ++p) Consider(batch_.col(p), results[p]);
  if (!initialised_) {
    pop_ = batch_;
    obj_ = results;
    initialised_ = true;
  } else {
    // Elitism: the previous generation's best replaces the worst child if it is better.
    const int elite = static_cast<int>(
        std::min_element(obj_.begin(), obj_.end(),
                         [](const Objective& a, const Objective& b) { return a.J < b.J; }) -
        obj_.begin());
    const int worst = static_cast<int>(
        std::max_element(results.begin(), results.end(),
                         [](const Objective& a, const Objective& b) { return a.J < b.J; }) -
        results.begin());
    Eigen::VectorXd elite_x = pop_.col(elite);
    const Objective elite_obj = obj_[elite];
    pop_ = batch_;
    obj_ = results;
    if (elite_obj.J < obj_[worst].J) {
      pop_.col(worst) = elite_x;
      obj_[worst] = elite_obj;
    }
    ++cycles_;
  }
  BuildOffspring();
}

}  // namespace apiary::detail
