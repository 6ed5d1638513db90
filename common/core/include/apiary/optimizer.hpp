// Ask/tell optimisers and the loop that drives them.
//
// Ask() hands out the next batch of candidates (columns); Tell() takes their objectives in
// the same order. Between the two, any BatchEvaluator may run the batch. An optimiser owns
// its Rng, seeded at construction, and is deterministic for a seed.
#pragma once

#include <chrono>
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

// Physics-aware initialisation, for every optimiser: a share of the initial population (and
// of CMA-ES's restart means) drawn near trim (Problem::SampleNearTrim), the rest uniform.
struct InitSettings {
  double trim_fraction = 0;  // 0: all uniform (the paper's Eq. 23)
  double trim_spread = 0.2;  // relative noise around trim
};

class Optimizer {
 public:
  Optimizer(const Problem& problem, std::uint64_t seed);
  void set_init(const InitSettings& init) { init_ = init; }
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
  // Member k of an initial population of n: near trim for the first trim_fraction * n
  // members if the problem supports it, else uniform.
  void InitialPoint(int k, int n, Eigen::Ref<Eigen::VectorXd> x);
  void Clip(Eigen::Ref<Eigen::VectorXd> x) const;
  void CheckTell(const std::vector<Objective>& results, const CandidateBatch& asked) const;

  const Problem& problem_;
  const Eigen::VectorXd lo_, hi_;
  const int dim_;
  Rng rng_;
  InitSettings init_;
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
  // phase). false: the phases go in batches of `sequential_batch` candidates, each batch
  // generated from the sources as the previous one left them; 1 is the textbook
  // sequential loop.
  bool batch_synchronous = true;
  int sequential_batch = 1;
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

// CMA-ES (Hansen's (mu/mu_w, lambda)-CMA-ES) in the box normalised to [0, 1]^D, samples
// reflected into the box, with IPOP restarts (Auger & Hansen 2005): on stagnation the
// population doubles and the search restarts from a new initial point.
struct CmaesSettings {
  int population = 0;      // lambda; 0: 4 + floor(3 ln D)
  double sigma0 = 0.3;     // initial step size, in units of each variable's range
  bool restarts = true;    // IPOP
  double tol_x = 1e-11;    // restart when sigma * max axis < tol_x (normalised)
  double tol_fun = 1e-12;  // ... or the best J of recent generations spans < tol_fun (relative)
  int max_restarts = 20;
};

// The modified ABC for a share of the budget, then CMA-ES refining its best sources: the
// first restart from the best source, each later one from the next-best distinct source.
struct HybridSettings {
  long long abc_evaluations = 162000;  // the ABC phase (the caller sets it from the budget)
  double sigma0 = 0.05;                // CMA-ES step size around an ABC source (normalised)
  int sources = 8;                     // best ABC sources kept as restart points
};

struct OptimizerSettings {
  AbcSettings abc;  // used by "abc" (forced modified = false) and "mabc"
  PsoSettings pso;
  GaSettings ga;
  HpsogaSettings hpsoga;
  CmaesSettings cmaes;
  HybridSettings hybrid;
  InitSettings init;  // for every optimiser (the paper's: off)
};

// ---- The registry of optimisers (optimizer_registry.cpp). ----

// One registered optimiser: its name (for --optimizer, presets and requests), one line on
// what it is, and its factory. The factory validates nothing: MakeOptimizer does that first.
struct OptimizerEntry {
  std::string name;
  std::string summary;
  std::unique_ptr<Optimizer> (*make)(const OptimizerSettings& s, const Problem& problem,
                                     std::uint64_t seed);
};

// Every optimiser, in registration order: "mabc" (the paper's modified ABC), "abc", "pso",
// "ga", "hpsoga", "cmaes", "hybrid" (modified ABC + CMA-ES), "best" (Apiary's recommended
// preset, see docs/optimizers.md).
const std::vector<OptimizerEntry>& OptimizerRegistry();
// The registry's names, in its order.
const std::vector<std::string>& OptimizerNames();
// Throws std::invalid_argument for an unknown name or invalid settings.
std::unique_ptr<Optimizer> MakeOptimizer(const std::string& name, const OptimizerSettings& s,
                                         const Problem& problem, std::uint64_t seed);
// The settings "best" runs with: IPOP-CMA-ES with its default parameters and uniform
// initialisation (chosen by the comparison in docs/results.md).
OptimizerSettings BestSettings(const OptimizerSettings& s);
// Checks every field; throws ValidationError naming the first broken rule.
void ValidateSettings(const OptimizerSettings& s);

// ---- The driver. ----

struct Budget {
  enum class Kind { kCycles, kEvaluations };
  Kind kind = Kind::kCycles;
  long long amount = 600;
  // Anytime use (the planner's deadline): the run also stops at the first batch boundary
  // after this instant. A run cut by it depends on the machine's speed (RunResult::cut);
  // one that is not is the same as without it.
  std::optional<std::chrono::steady_clock::time_point> stop_at;
  static Budget Cycles(long long n) { return {Kind::kCycles, n, std::nullopt}; }
  static Budget Evaluations(long long n) { return {Kind::kEvaluations, n, std::nullopt}; }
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
  bool cut = false;        // stopped by Budget::stop_at before its budget was spent
};

using ProgressFn = std::function<void(const TracePoint&)>;

// Runs ask/tell until the budget is spent. An evaluation budget is never exceeded: the
// batch that would overshoot it is evaluated only as far as the budget pays (at least one
// candidate), its other candidates are told J = +inf, and the run ends. The result, and
// every trace point, count the evaluations actually made.
RunResult Minimize(Optimizer& opt, const Problem& problem, BatchEvaluator& evaluator,
                   const Budget& budget, std::uint64_t seed, const ProgressFn& progress = {});

// Several independent searches at once, each with its own budget share and seed
// (seeds[k] is recorded in result k): every search keeps one batch in flight through
// evaluator.Submit/WaitAny, so an evaluator that overlaps batches (the DDS farm) has
// several to work on while the others are being asked and told. Each search's result is
// exactly what Minimize would give it alone, whatever the evaluator or reply order, unless
// Budget::stop_at cuts them (then all are cut at about the same time). `progress` sees
// every search's cycles, with the evaluations and the best of all searches so far.
std::vector<RunResult> MinimizeAll(const std::vector<Optimizer*>& opts, const Problem& problem,
                                   BatchEvaluator& evaluator, const Budget& each,
                                   const std::vector<std::uint64_t>& seeds,
                                   const ProgressFn& progress = {});

}  // namespace apiary
