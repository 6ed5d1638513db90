#include "apiary/optimizer.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "algorithms.hpp"
#include "apiary/check.hpp"

namespace apiary {

Optimizer::Optimizer(const Problem& problem, std::uint64_t seed)
    : problem_(problem),
      lo_(problem.lower()),
      hi_(problem.upper()),
      dim_(problem.dimension()),
      rng_(seed) {
  best_x_ = Eigen::VectorXd::Zero(dim_);
}

void Optimizer::Consider(const Eigen::Ref<const Eigen::VectorXd>& x, const Objective& obj) {
  if (!has_best_ || obj.J < best_.J) {
    best_ = obj;
    best_x_ = x;
    has_best_ = true;
  }
}

void Optimizer::RandomPoint(Eigen::Ref<Eigen::VectorXd> x) {
  for (int j = 0; j < dim_; ++j) x[j] = lo_[j] + rng_.Uniform() * (hi_[j] - lo_[j]);
}

void Optimizer::InitialPoint(int k, int n, Eigen::Ref<Eigen::VectorXd> x) {
  if (k < init_.trim_fraction * n && problem_.SampleNearTrim(rng_, init_.trim_spread, x)) return;
  RandomPoint(x);
}

void Optimizer::Clip(Eigen::Ref<Eigen::VectorXd> x) const {
  for (int j = 0; j < dim_; ++j) x[j] = std::min(std::max(x[j], lo_[j]), hi_[j]);
}

void Optimizer::CheckTell(const std::vector<Objective>& results,
                          const CandidateBatch& asked) const {
  if (static_cast<long>(results.size()) != asked.cols()) {
    throw std::invalid_argument(name() + ": Tell got " + std::to_string(results.size()) +
                                " results for a batch of " + std::to_string(asked.cols()));
  }
}

namespace {
void ValidatePso(const PsoSettings& p, const std::string& pre) {
  using namespace check;
  IntIn(pre + ".particles", p.particles, 2, 100000);
  Ge(pre + ".c1", p.c1, 0);
  Ge(pre + ".c2", p.c2, 0);
  InRightOpen(pre + ".inertia", p.inertia, 0, 1.5);
  InLeftOpen(pre + ".velocity_clamp", p.velocity_clamp, 0, 1);
}
void ValidateGa(const GaSettings& g, const std::string& pre) {
  using namespace check;
  IntIn(pre + ".population", g.population, 2, 100000);
  InClosed(pre + ".p_crossover", g.p_crossover, 0, 1);
  InClosed(pre + ".p_mutation", g.p_mutation, 0, 1);
  InClosed(pre + ".beta", g.beta, 0, 1);
  Gt(pre + ".rho", g.rho, 0);
  IntGe(pre + ".expected_cycles", g.expected_cycles, 1);
}
}  // namespace

void ValidateSettings(const OptimizerSettings& s) {
  using namespace check;
  const AbcSettings& a = s.abc;
  IntIn("abc.food_sources", a.food_sources, 2, 100000);
  IntIn("abc.onlookers", a.onlookers, 1, 100000);
  IntIn("abc.limit", a.limit, 1, 1000000000);
  IntIn("abc.sequential_batch", a.sequential_batch, 1, 100000);
  // The smallest positive rate that is not a subnormal: below it 1/MR is not finite.
  if (a.mr_min) InClosed("abc.mr_min", *a.mr_min, 1e-300, 1);
  if (a.mr_max) InClosed("abc.mr_max", *a.mr_max, 1e-300, 1);
  if (a.mr_min && a.mr_max) Ge("abc.mr_max", *a.mr_max, *a.mr_min, "abc.mr_min");
  ValidatePso(s.pso, "pso");
  ValidateGa(s.ga, "ga");
  IntIn("cmaes.population", s.cmaes.population, 0, 1000000);
  InLeftOpen("cmaes.sigma0", s.cmaes.sigma0, 0, 1);
  IntIn("cmaes.max_restarts", s.cmaes.max_restarts, 0, 30);
  Gt("cmaes.tol_x", s.cmaes.tol_x, 0);
  Gt("cmaes.tol_fun", s.cmaes.tol_fun, 0);
  InLeftOpen("hybrid.sigma0", s.hybrid.sigma0, 0, 1);
  IntIn("hybrid.sources", s.hybrid.sources, 1, 100000);
  IntGe("hybrid.abc_evaluations", s.hybrid.abc_evaluations, 0);
  InClosed("init.trim_fraction", s.init.trim_fraction, 0, 1);
  InClosed("init.trim_spread", s.init.trim_spread, 0, 10);
  ValidatePso(s.hpsoga.pso, "hpsoga.pso");
  ValidateGa(s.hpsoga.ga, "hpsoga.ga");
  InClosed("hpsoga.p_breed", s.hpsoga.p_breed, 0, 1);
}

OptimizerSettings BestSettings(const OptimizerSettings& s) {
  // IPOP-CMA-ES with its default parameters and uniform initialisation: the only algorithm
  // that met every target of the comparison (docs/results.md): at the paper's budget the
  // formation in 20/20 seeds on the V5, line5 and tri7, and at a tenth of it in 17/20 on the
  // V5. (The hybrid finds shorter manoeuvres at the full budget but needs all of it.)
  OptimizerSettings b = s;
  b.cmaes = CmaesSettings{};
  b.init = InitSettings{};
  return b;
}

std::unique_ptr<Optimizer> MakeOptimizer(const std::string& name, const OptimizerSettings& s,
                                         const Problem& problem, std::uint64_t seed) {
  ValidateSettings(s);
  for (const OptimizerEntry& e : OptimizerRegistry()) {
    if (e.name != name) continue;
    // The memory its state needs, before any is allocated: a clear error naming the
    // settings instead of a bare std::bad_alloc (issue 12's fuzzing found ten).
    const double D = problem.dimension();
    const double abc = static_cast<double>(s.abc.food_sources) + s.abc.onlookers;
    const double pso = 3.0 * s.pso.particles, ga = 2.0 * s.ga.population;
    const double cmaes_lambda =
        s.cmaes.population > 0 ? s.cmaes.population : 4 + std::floor(3 * std::log(D));
    const double cmaes = 2 * cmaes_lambda + 3 * D;  // candidates, and the D x D matrices / D
    double rows = 0;
    std::string what;
    if (name == "abc" || name == "mabc") {
      rows = abc;
      what = "abc.food_sources + abc.onlookers = " + FormatNumber(abc);
    } else if (name == "pso") {
      rows = pso;
      what = "pso.particles = " + std::to_string(s.pso.particles);
    } else if (name == "ga") {
      rows = ga;
      what = "ga.population = " + std::to_string(s.ga.population);
    } else if (name == "hpsoga") {
      rows = 3.0 * s.hpsoga.pso.particles + 2.0 * s.hpsoga.ga.population;
      what = "hpsoga's pso.particles and ga.population";
    } else if (name == "cmaes" || name == "best") {
      rows = cmaes;
      what = "CMA-ES with lambda = " + FormatNumber(cmaes_lambda) + " and its D x D covariance";
    } else if (name == "hybrid") {
      rows = abc + cmaes;
      what = "the ABC populations and CMA-ES's D x D covariance";
    }
    const double bytes = rows * D * sizeof(double);
    const double physical =
        static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGESIZE));
    if (physical > 0 && bytes > physical) {
      throw std::invalid_argument(
          "optimizer '" + name + "' on D = " + FormatNumber(D) +
          " decision variables needs about " + FormatNumber(std::round(bytes / 1e9)) + " GB (" +
          what + "): more than this machine's " + FormatNumber(std::round(physical / 1e9)) +
          " GB; reduce the population or cptd.segments");
    }
    try {
      return e.make(s, problem, seed);
    } catch (const std::bad_alloc&) {
      throw std::invalid_argument("optimizer '" + name + "' on D = " + FormatNumber(D) +
                                  ": out of memory allocating its state (" + what +
                                  "); reduce the population or cptd.segments");
    }
  }
  std::string all;
  for (const auto& n : OptimizerNames()) all += (all.empty() ? "" : ", ") + n;
  throw std::invalid_argument("optimizer = '" + Abbreviate(name) + "': must be one of " + all);
}

RunResult Minimize(Optimizer& opt, const Problem& problem, BatchEvaluator& evaluator,
                   const Budget& budget, std::uint64_t seed, const ProgressFn& progress) {
  return MinimizeAll({&opt}, problem, evaluator, budget, {seed}, progress).front();
}

std::vector<RunResult> MinimizeAll(const std::vector<Optimizer*>& opts, const Problem& problem,
                                   BatchEvaluator& evaluator, const Budget& budget,
                                   const std::vector<std::uint64_t>& seeds,
                                   const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  if (budget.amount < 0) {
    throw std::invalid_argument("budget = " + std::to_string(budget.amount) + ": must be >= 0");
  }
  if (seeds.size() != opts.size()) {
    throw std::invalid_argument("MinimizeAll: " + std::to_string(opts.size()) + " searches but " +
                                std::to_string(seeds.size()) + " seeds");
  }
  const bool by_evals = budget.kind == Budget::Kind::kEvaluations;
  // An evaluation budget is honoured exactly: of a batch that would overshoot it, only the
  // first candidates it still pays for are evaluated (at least one, so that an optimiser
  // always has a best); the others are told J = +inf, "never evaluated", and the run ends.
  Objective unevaluated;
  unevaluated.J = unevaluated.J1 = unevaluated.J2 = unevaluated.J3 =
      std::numeric_limits<double>::infinity();
  unevaluated.T = std::numeric_limits<double>::infinity();
  unevaluated.in_model = false;

  struct Search {
    Optimizer* opt = nullptr;
    RunResult r;
    long long made = 0;  // evaluations actually made (the optimiser counts whole batches)
    long long cols = 0, pay = 0;
    int recorded_cycle = -1;
    Clock::time_point t0;
    Clock::duration in_optimizer{0};
  };
  std::vector<Search> searches(opts.size());
  std::map<std::uint64_t, std::size_t> by_ticket;
  long long all_made = 0;
  std::optional<Objective> all_best;

  auto done = [&](Search& s) {
    if (!s.opt->has_best()) return false;  // always evaluate (part of) the initial population
    if (by_evals ? s.made >= budget.amount : s.opt->cycles() >= budget.amount) return true;
    if (budget.stop_at && Clock::now() >= *budget.stop_at) {
      s.r.cut = true;
      return true;
    }
    return false;
  };
  auto finish = [&](Search& s) {
    RunResult& r = s.r;
    if (r.trace.empty() || r.trace.back().evaluations != s.made) {
      r.trace.push_back({s.opt->cycles(), s.made, s.opt->best()});
    }
    r.best_x = s.opt->best_x();
    r.best = s.opt->best();
    r.evaluations = s.made;
    r.cycles = s.opt->cycles();
    r.wall_s = std::chrono::duration<double>(Clock::now() - s.t0).count();
    r.optimizer_s = std::chrono::duration<double>(s.in_optimizer).count();
  };
  auto launch = [&](std::size_t k) {
    Search& s = searches[k];
    if (done(s)) {
      finish(s);
      return;
    }
    const auto a0 = Clock::now();
    const CandidateBatch& X = s.opt->Ask();
    s.in_optimizer += Clock::now() - a0;
    s.cols = X.cols();
    s.pay = by_evals ? std::min(s.cols, std::max(1LL, budget.amount - s.made)) : s.cols;
    const std::uint64_t ticket = s.pay == s.cols
                                     ? evaluator.Submit(problem, X)
                                     : evaluator.Submit(problem, CandidateBatch(X.leftCols(s.pay)));
    by_ticket[ticket] = k;
  };

  for (std::size_t k = 0; k < opts.size(); ++k) {
    searches[k].opt = opts[k];
    searches[k].r.optimizer = opts[k]->name();
    searches[k].r.seed = seeds[k];
    searches[k].t0 = Clock::now();
  }
  for (std::size_t k = 0; k < searches.size(); ++k) launch(k);
  std::vector<Objective> results;
  while (!by_ticket.empty()) {
    const std::uint64_t ticket = evaluator.WaitAny(results);
    const auto it = by_ticket.find(ticket);
    if (it == by_ticket.end()) throw std::logic_error("MinimizeAll: a batch it did not submit");
    const std::size_t k = it->second;
    by_ticket.erase(it);
    Search& s = searches[k];
    if (s.pay < s.cols) results.resize(static_cast<std::size_t>(s.cols), unevaluated);
    s.made += s.pay;
    all_made += s.pay;
    const auto t1 = Clock::now();
    s.opt->Tell(results);
    s.in_optimizer += Clock::now() - t1;
    if (s.opt->cycles() != s.recorded_cycle && s.opt->has_best()) {
      s.recorded_cycle = s.opt->cycles();
      s.r.trace.push_back({s.opt->cycles(), s.made, s.opt->best()});
      if (!all_best || s.opt->best().J < all_best->J) all_best = s.opt->best();
      if (progress) progress({s.opt->cycles(), all_made, *all_best});
    }
    launch(k);
  }
  std::vector<RunResult> out;
  out.reserve(searches.size());
  for (Search& s : searches) out.push_back(std::move(s.r));
  return out;
}

}  // namespace apiary
