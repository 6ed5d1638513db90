// Artificial bee colony, basic (Karaboga 2005) and modified (Yang et al. 2023).
//
// One cycle: N_f employed moves, N_p onlooker moves, then at most one scout (the source
// with the most failed trials, if it exceeds the limit), as in Karaboga's reference code.
// In batch-synchronous mode each phase is one batch; otherwise one candidate per batch.
#include <algorithm>
#include <cmath>

#include "algorithms.hpp"

namespace apiary::detail {
namespace {

// Karaboga's fitness, which also handles negative objectives (Schwefel).
double Fitness(double J) { return J >= 0 ? 1.0 / (1.0 + J) : 1.0 + std::abs(J); }

}  // namespace

Abc::Abc(const Problem& problem, const AbcSettings& s, std::uint64_t seed)
    : Optimizer(problem, seed), s_(s) {
  mr_min_ = s_.mr_min.value_or(1.0 / dim_);
  mr_max_ = s_.mr_max.value_or(2.0 / dim_);
  foods_.resize(dim_, s_.food_sources);
  trial_.assign(s_.food_sources, 0);
}

double Abc::ModificationRate(double J, double J_min, double J_max, double mr_min, double mr_max) {
  // Eq. 24 needs positive objectives; shift them so the best is 1 when it is not.
  const double shift = J_min > 0 ? 0.0 : 1.0 - J_min;
  const double lo = J_min + shift, hi = J_max + shift, j = J + shift;
  const double den = std::log10(hi / lo);
  double r = den > 0 ? std::log10(j / lo) / den : 0.0;
  r = std::min(std::max(r, 0.0), 1.0);
  return mr_min + (mr_max - mr_min) * r;
}

std::vector<Eigen::VectorXd> Abc::BestSources(int k) const {
  std::vector<int> order(obj_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return obj_[a].J < obj_[b].J; });
  std::vector<Eigen::VectorXd> out;
  for (int i : order) {
    if (static_cast<int>(out.size()) >= k) break;
    bool seen = false;
    for (const auto& x : out) seen = seen || x == foods_.col(i);
    if (!seen) out.push_back(foods_.col(i));
  }
  return out;
}

void Abc::EmployedCandidate(int i, Eigen::Ref<Eigen::VectorXd> out) {
  out = foods_.col(i);
  const int k = rng_.IndexOtherThan(s_.food_sources, i);
  if (!s_.modified) {
    const int j = rng_.Index(dim_);
    const double phi = rng_.Uniform(-1.0, 1.0);
    out[j] = foods_(j, i) + phi * (foods_(j, i) - foods_(j, k));
  } else {
    double jmin = obj_[0].J, jmax = obj_[0].J;
    for (const auto& o : obj_) {
      jmin = std::min(jmin, o.J);
      jmax = std::max(jmax, o.J);
    }
    const double mr = ModificationRate(obj_[i].J, jmin, jmax, mr_min_, mr_max_);
    bool changed = false;
    for (int j = 0; j < dim_; ++j) {
      if (rng_.Uniform() <= mr) {
        const double phi = rng_.Uniform(-1.0, 1.0);
        out[j] = foods_(j, i) + phi * (foods_(j, i) - foods_(j, k));
        changed = true;
      }
    }
    if (!changed) {  // as in Akay & Karaboga's MABC: change one random parameter
      const int j = rng_.Index(dim_);
      const double phi = rng_.Uniform(-1.0, 1.0);
      out[j] = foods_(j, i) + phi * (foods_(j, i) - foods_(j, k));
    }
  }
  Clip(out);
}

void Abc::OnlookerCandidate(int i, Eigen::Ref<Eigen::VectorXd> out) {
  out = foods_.col(i);
  const int k = rng_.IndexOtherThan(s_.food_sources, i);
  const int j = rng_.Index(dim_);
  const double phi = rng_.Uniform(-1.0, 1.0);
  out[j] = foods_(j, i) + phi * (foods_(j, i) - foods_(j, k));
  Clip(out);
}

void Abc::PrepareOnlookers() {
  cumulative_fitness_.resize(s_.food_sources);
  double total = 0;
  for (int i = 0; i < s_.food_sources; ++i) {
    total += Fitness(obj_[i].J);
    cumulative_fitness_[i] = total;
  }
}

int Abc::PickByFitness() {
  const double u = rng_.Uniform() * cumulative_fitness_.back();
  const auto it = std::upper_bound(cumulative_fitness_.begin(), cumulative_fitness_.end(), u);
  return std::min(static_cast<int>(it - cumulative_fitness_.begin()), s_.food_sources - 1);
}

const CandidateBatch& Abc::Ask() {
  // Candidates in this batch: the whole phase, or the next `sequential_batch` of it.
  const auto count_of = [this](int phase_size) {
    return s_.batch_synchronous ? phase_size : std::min(s_.sequential_batch, phase_size - next_);
  };
  switch (phase_) {
    case Phase::kInit:
      batch_.resize(dim_, s_.food_sources);
      target_.resize(s_.food_sources);
      for (int i = 0; i < s_.food_sources; ++i) {
        InitialPoint(i, s_.food_sources, batch_.col(i));
        target_[i] = i;
      }
      break;
    case Phase::kEmployed: {
      const int count = count_of(s_.food_sources);
      batch_.resize(dim_, count);
      target_.resize(count);
      for (int c = 0; c < count; ++c) {
        target_[c] = next_ + c;
        EmployedCandidate(next_ + c, batch_.col(c));
      }
      break;
    }
    case Phase::kOnlooker: {
      if (next_ == 0) PrepareOnlookers();
      const int count = count_of(s_.onlookers);
      batch_.resize(dim_, count);
      target_.resize(count);
      for (int c = 0; c < count; ++c) {
        target_[c] = PickByFitness();
        OnlookerCandidate(target_[c], batch_.col(c));
      }
      break;
    }
    case Phase::kScout:
      batch_.resize(dim_, 1);
      target_.assign(1, scout_);
      RandomPoint(batch_.col(0));
      break;
  }
  return batch_;
}

void Abc::Greedy(int column, const Objective& o) {
  const int i = target_[column];
  Consider(batch_.col(column), o);
  if (o.J < obj_[i].J) {
    foods_.col(i) = batch_.col(column);
    obj_[i] = o;
    trial_[i] = 0;
  } else {
    ++trial_[i];
  }
}

void Abc::Tell(const std::vector<Objective>& results) {
  CheckTell(results, batch_);
  const int count = static_cast<int>(results.size());
  CountEvaluations(count);
  switch (phase_) {
    case Phase::kInit:
      foods_ = batch_;
      obj_ = results;
      for (int i = 0; i < count; ++i) Consider(batch_.col(i), results[i]);
      phase_ = Phase::kEmployed;
      next_ = 0;
      return;
    case Phase::kEmployed:
      for (int c = 0; c < count; ++c) Greedy(c, results[c]);
      next_ += count;
      if (next_ >= s_.food_sources) {
        phase_ = Phase::kOnlooker;
        next_ = 0;
      }
      return;
    case Phase::kOnlooker: {
      for (int c = 0; c < count; ++c) Greedy(c, results[c]);
      next_ += count;
      if (next_ < s_.onlookers) return;
      next_ = 0;
      const auto worst = std::max_element(trial_.begin(), trial_.end());
      if (*worst > s_.limit) {
        scout_ = static_cast<int>(worst - trial_.begin());
        phase_ = Phase::kScout;
      } else {
        phase_ = Phase::kEmployed;
        ++cycles_;
      }
      return;
    }
    case Phase::kScout:
      foods_.col(scout_) = batch_.col(0);
      obj_[scout_] = results[0];
      trial_[scout_] = 0;
      Consider(batch_.col(0), results[0]);
      phase_ = Phase::kEmployed;
      ++cycles_;
      return;
  }
}

}  // namespace apiary::detail
