#include "apiary/optimizer.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "algorithms.hpp"
#include "apiary/scenario.hpp"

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

const std::vector<std::string>& OptimizerNames() {
  static const std::vector<std::string> names = {"mabc",   "abc",   "pso",    "ga",
                                                 "hpsoga", "cmaes", "hybrid", "best"};
  return names;
}

namespace {
void RequireInt(bool ok, const std::string& field, long long v, const std::string& rule) {
  if (!ok) throw ValidationError(field, "= " + std::to_string(v) + ": " + rule);
}
void RequireReal(bool ok, const std::string& field, double v, const std::string& rule) {
  if (!ok) throw ValidationError(field, "= " + std::to_string(v) + ": " + rule);
}
void ValidatePso(const PsoSettings& p, const std::string& pre) {
  RequireInt(p.particles >= 2, pre + ".particles", p.particles, "must be >= 2");
  RequireReal(p.c1 >= 0 && std::isfinite(p.c1), pre + ".c1", p.c1, "must be finite and >= 0");
  RequireReal(p.c2 >= 0 && std::isfinite(p.c2), pre + ".c2", p.c2, "must be finite and >= 0");
  RequireReal(p.inertia >= 0 && p.inertia < 1.5, pre + ".inertia", p.inertia,
              "must lie in [0, 1.5)");
  RequireReal(p.velocity_clamp > 0 && p.velocity_clamp <= 1, pre + ".velocity_clamp",
              p.velocity_clamp, "must lie in (0, 1]");
}
void ValidateGa(const GaSettings& g, const std::string& pre) {
  RequireInt(g.population >= 2, pre + ".population", g.population, "must be >= 2");
  RequireReal(g.p_crossover >= 0 && g.p_crossover <= 1, pre + ".p_crossover", g.p_crossover,
              "must lie in [0, 1]");
  RequireReal(g.p_mutation >= 0 && g.p_mutation <= 1, pre + ".p_mutation", g.p_mutation,
              "must lie in [0, 1]");
  RequireReal(g.beta >= 0 && g.beta <= 1, pre + ".beta", g.beta, "must lie in [0, 1]");
  RequireReal(g.rho > 0 && std::isfinite(g.rho), pre + ".rho", g.rho, "must be finite and > 0");
  RequireInt(g.expected_cycles >= 1, pre + ".expected_cycles", g.expected_cycles, "must be >= 1");
}
}  // namespace

void ValidateSettings(const OptimizerSettings& s) {
  const AbcSettings& a = s.abc;
  RequireInt(a.food_sources >= 2, "abc.food_sources", a.food_sources, "must be >= 2");
  RequireInt(a.onlookers >= 1, "abc.onlookers", a.onlookers, "must be >= 1");
  RequireInt(a.limit >= 1, "abc.limit", a.limit, "must be >= 1");
  RequireInt(a.sequential_batch >= 1, "abc.sequential_batch", a.sequential_batch, "must be >= 1");
  if (a.mr_min)
    RequireReal(*a.mr_min > 0 && *a.mr_min <= 1, "abc.mr_min", *a.mr_min, "must lie in (0, 1]");
  if (a.mr_max)
    RequireReal(*a.mr_max > 0 && *a.mr_max <= 1, "abc.mr_max", *a.mr_max, "must lie in (0, 1]");
  if (a.mr_min && a.mr_max) {
    RequireReal(*a.mr_max >= *a.mr_min, "abc.mr_max", *a.mr_max,
                "must be >= abc.mr_min = " + std::to_string(*a.mr_min));
  }
  ValidatePso(s.pso, "pso");
  ValidateGa(s.ga, "ga");
  RequireInt(s.cmaes.population >= 0, "cmaes.population", s.cmaes.population,
             "must be >= 0 (0: 4 + 3 ln D)");
  RequireReal(s.cmaes.sigma0 > 0 && s.cmaes.sigma0 <= 1, "cmaes.sigma0", s.cmaes.sigma0,
              "must lie in (0, 1]");
  RequireInt(s.cmaes.max_restarts >= 0, "cmaes.max_restarts", s.cmaes.max_restarts, "must be >= 0");
  RequireReal(s.hybrid.sigma0 > 0 && s.hybrid.sigma0 <= 1, "hybrid.sigma0", s.hybrid.sigma0,
              "must lie in (0, 1]");
  RequireInt(s.hybrid.sources >= 1, "hybrid.sources", s.hybrid.sources, "must be >= 1");
  RequireInt(s.hybrid.abc_evaluations >= 0, "hybrid.abc_evaluations", s.hybrid.abc_evaluations,
             "must be >= 0");
  RequireReal(s.init.trim_fraction >= 0 && s.init.trim_fraction <= 1, "init.trim_fraction",
              s.init.trim_fraction, "must lie in [0, 1]");
  RequireReal(s.init.trim_spread >= 0 && s.init.trim_spread <= 10, "init.trim_spread",
              s.init.trim_spread, "must lie in [0, 10]");
  ValidatePso(s.hpsoga.pso, "hpsoga.pso");
  ValidateGa(s.hpsoga.ga, "hpsoga.ga");
  RequireReal(s.hpsoga.p_breed >= 0 && s.hpsoga.p_breed <= 1, "hpsoga.p_breed", s.hpsoga.p_breed,
              "must lie in [0, 1]");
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
  if (name == "mabc" || name == "abc") {
    AbcSettings a = s.abc;
    a.modified = (name == "mabc");
    auto abc = std::make_unique<detail::Abc>(problem, a, seed);
    abc->set_init(s.init);
    return abc;
  }
  std::unique_ptr<Optimizer> opt;
  if (name == "pso") opt = std::make_unique<detail::Pso>(problem, s.pso, seed);
  if (name == "ga") opt = std::make_unique<detail::Ga>(problem, s.ga, seed);
  if (name == "hpsoga") opt = std::make_unique<detail::Hpsoga>(problem, s.hpsoga, seed);
  if (name == "cmaes") opt = std::make_unique<detail::Cmaes>(problem, s.cmaes, seed);
  if (name == "hybrid") opt = std::make_unique<detail::Hybrid>(problem, s, seed);
  if (name == "best") {
    const OptimizerSettings b = BestSettings(s);
    opt = std::make_unique<detail::Cmaes>(problem, b.cmaes, seed);
    opt->set_init(b.init);
    return opt;
  }
  if (opt) {
    opt->set_init(s.init);
    return opt;
  }
  std::string all;
  for (const auto& n : OptimizerNames()) all += (all.empty() ? "" : ", ") + n;
  throw std::invalid_argument("optimizer = '" + name + "': must be one of " + all);
}

RunResult Minimize(Optimizer& opt, const Problem& problem, BatchEvaluator& evaluator,
                   const Budget& budget, std::uint64_t seed, const ProgressFn& progress) {
  if (budget.amount < 0) {
    throw std::invalid_argument("budget = " + std::to_string(budget.amount) + ": must be >= 0");
  }
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r;
  r.optimizer = opt.name();
  r.seed = seed;
  std::vector<Objective> results;
  int recorded_cycle = -1;
  auto done = [&] {
    if (!opt.has_best()) return false;  // always evaluate the initial population
    return budget.kind == Budget::Kind::kCycles ? opt.cycles() >= budget.amount
                                                : opt.evaluations() >= budget.amount;
  };
  std::chrono::steady_clock::duration in_optimizer{0};
  while (!done()) {
    const auto a0 = std::chrono::steady_clock::now();
    const CandidateBatch& X = opt.Ask();
    const auto a1 = std::chrono::steady_clock::now();
    evaluator.Evaluate(problem, X, results);
    const auto t1 = std::chrono::steady_clock::now();
    opt.Tell(results);
    in_optimizer += (a1 - a0) + (std::chrono::steady_clock::now() - t1);
    if (opt.cycles() != recorded_cycle && opt.has_best()) {
      recorded_cycle = opt.cycles();
      r.trace.push_back({opt.cycles(), opt.evaluations(), opt.best()});
      if (progress) progress(r.trace.back());
    }
  }
  if (r.trace.empty() || r.trace.back().evaluations != opt.evaluations()) {
    r.trace.push_back({opt.cycles(), opt.evaluations(), opt.best()});
  }
  r.best_x = opt.best_x();
  r.best = opt.best();
  r.evaluations = opt.evaluations();
  r.cycles = opt.cycles();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.optimizer_s = std::chrono::duration<double>(in_optimizer).count();
  return r;
}

}  // namespace apiary
