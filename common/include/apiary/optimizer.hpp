// Ask/tell optimisers and the loop that drives them.
//
// Ask() hands out the next batch of candidates (columns); Tell() takes their objectives in
// the same order. Between the two, any BatchEvaluator may run the batch. An optimiser owns
// its Rng, seeded at construction, and is deterministic for a seed.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apiary/evaluator.hpp"
#include "apiary/problem.hpp"
#include "apiary/rng.hpp"

namespace apiary {

class Optimizer {
 public:
  Optimizer(const Problem& problem, std::uint64_t seed);
  virtual ~Optimizer() = default;

  virtual std::string name() const = 0;
  // The next batch to evaluate (dimension x count, count >= 1).
  virtual const CandidateBatch& Ask() = 0;
  // The objectives of the last Ask()'s columns, in column order.
  virtual void Tell(const std::vector<Objective>& results) = 0;
  // Completed iterations of the algorithm's main loop ("cycles" in the paper);
  // evaluating the initial population is cycle 0.
  int cycles() const { return cycles_; }
  long long evaluations() const { return evaluations_; }
  const Eigen::VectorXd& best_x() const { return best_x_; }
  const Objective& best() const { return best_; }
  bool has_best() const { return has_best_; }

 protected:
  // Records an evaluated candidate as the best so far if it is strictly better.
  void Consider(const Eigen::Ref<const Eigen::VectorXd>& x, const Objective& obj);
  void CountEvaluations(long long n) { evaluations_ += n; }
  // A uniformly random point of the box.
  void RandomPoint(Eigen::Ref<Eigen::VectorXd> x);
  void Clip(Eigen::Ref<Eigen::VectorXd> x) const;
  void CheckTell(const std::vector<Objective>& results, const CandidateBatch& asked) const;

  const Eigen::VectorXd lo_, hi_;
  const int dim_;
  Rng rng_;
  int cycles_ = 0;

 private:
  long long evaluations_ = 0;
  Eigen::VectorXd best_x_;
  Objective best_;
  bool has_best_ = false;
};

// ---- Settings of each algorithm; defaults are the paper's (Table 4, Section 4). ----

// Artificial bee colony: Karaboga's basic form, or the paper's modified form whose
// employed bees change each parameter with the adaptive modification rate of Eq. 24.
struct AbcSettings {
  bool modified = true;
  int food_sources = 300;  // N_f
  int onlookers = 600;     // N_p onlooker trials per cycle (see docs/optimizers.md)
  int limit = 1000;        // T_l: trials without improvement before a scout
  // MR range; MR_i runs from mr_min (best source) to mr_max (worst). Unset: the
  // paper's 1/D and 2/D.
  std::optional<double> mr_min, mr_max;
  // true: each phase is one batch (onlookers see the sources as after the employed
  // phase). false: the textbook sequential loop, one candidate per batch.
  bool batch_synchronous = true;
};

struct PsoSettings {
  int particles = 300;
  double c1 = 2.01, c2 = 2.01;
  double inertia = 0.8;
  double velocity_clamp = 0.2;  // |v_j| <= velocity_clamp * (hi_j - lo_j)
};

// Real-coded GA: binary tournament, BLX-beta crossover, Michalewicz non-uniform
// mutation with exponent rho over the run's expected cycles, one elite.
struct GaSettings {
  int population = 300;
  double p_crossover = 0.9;
  double p_mutation = 0.05;   // per gene
  double beta = 0.2;          // BLX-beta blend range
  double rho = 1.0;           // non-uniform mutation exponent
  int expected_cycles = 600;  // horizon of the non-uniform mutation's decay
};

// HPSOGA read as PSO with breeding (Lovbjerg, Rasmussen & Krink 2001, the scheme Duan et
// al. 2013 hybridise): each cycle a PSO step, then each particle joins the breeding pool
// with probability p_breed; pool pairs cross arithmetically (probability
// ga.p_crossover), then genes mutate with ga.p_mutation.
struct HpsogaSettings {
  PsoSettings pso;
  GaSettings ga;
  double p_breed = 0.5;  // the paper's P
};

struct OptimizerSettings {
  AbcSettings abc;  // used by "abc" (forced modified = false) and "mabc"
  PsoSettings pso;
  GaSettings ga;
  HpsogaSettings hpsoga;
};

// Names: "mabc" (the paper's modified ABC), "abc", "pso", "ga", "hpsoga".
const std::vector<std::string>& OptimizerNames();
// Throws std::invalid_argument for an unknown name or invalid settings.
std::unique_ptr<Optimizer> MakeOptimizer(const std::string& name, const OptimizerSettings& s,
                                         const Problem& problem, std::uint64_t seed);
// Checks every field; throws ValidationError naming the first broken rule.
void ValidateSettings(const OptimizerSettings& s);

// ---- The driver. ----

struct Budget {
  enum class Kind { kCycles, kEvaluations };
  Kind kind = Kind::kCycles;
  long long amount = 600;
  static Budget Cycles(long long n) { return {Kind::kCycles, n}; }
  static Budget Evaluations(long long n) { return {Kind::kEvaluations, n}; }
};

struct TracePoint {
  int cycle = 0;
  long long evaluations = 0;
  Objective best;
};

struct RunResult {
  std::string optimizer;
  std::uint64_t seed = 0;
  Eigen::VectorXd best_x;
  Objective best;
  std::vector<TracePoint> trace;  // one point per completed cycle (cycle 0 = initial)
  long long evaluations = 0;
  int cycles = 0;
  double wall_s = 0;
  double optimizer_s = 0;  // of wall_s, the time spent in Ask() and Tell() (bookkeeping)
};

using ProgressFn = std::function<void(const TracePoint&)>;

// Runs ask/tell until the budget is spent. An evaluation budget is checked between
// batches, so the last batch may overshoot it by less than one batch; the result counts
// the evaluations actually made.
RunResult Minimize(Optimizer& opt, const Problem& problem, BatchEvaluator& evaluator,
                   const Budget& budget, std::uint64_t seed, const ProgressFn& progress = {});

}  // namespace apiary
