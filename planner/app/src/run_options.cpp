#include <algorithm>
#include <stdexcept>
#include <string>
#include <thread>

#include "apiary/app/run_options.hpp"

namespace apiary::app {

OptimizerPreset DefaultPreset() {
  OptimizerPreset p;
  p.default_optimizer = "best";  // config/optimizers/apiary.yaml
  // 100,000 evaluations, split over the starts (RunOptions::starts), each start refined:
  // the global search only has to find basins (docs/results.md, "Plans that fly"). The
  // paper's budget is --evals 540300 (600 ABC cycles) or the paper preset.
  p.evaluations = 100000;
  p.settings.hpsoga.pso = p.settings.pso;
  p.settings.hpsoga.ga = p.settings.ga;
  return p;
}

void FitGaHorizon(OptimizerSettings& s, const Budget& budget) {
  // The hybrid's ABC phase: 30% of the evaluation budget (cycles: as the ABC would spend).
  const double abc_per_cycle = s.abc.food_sources + s.abc.onlookers;
  const double evals =
      budget.kind == Budget::Kind::kEvaluations
          ? static_cast<double>(budget.amount)
          : static_cast<double>(budget.amount) * abc_per_cycle + s.abc.food_sources;
  s.hybrid.abc_evaluations = static_cast<long long>(0.3 * evals);
  long long cycles = budget.amount;
  if (budget.kind == Budget::Kind::kEvaluations) cycles = budget.amount / s.ga.population;
  s.ga.expected_cycles = static_cast<int>(std::max(1LL, std::min(cycles, 100000000LL)));
  cycles = budget.kind == Budget::Kind::kEvaluations ? budget.amount / s.hpsoga.pso.particles
                                                     : budget.amount;
  s.hpsoga.ga.expected_cycles = static_cast<int>(std::max(1LL, std::min(cycles, 100000000LL)));
}

void RunOptions::Register(CLI::App& cmd, RunOptionScope scope) {
  const bool formation = scope == RunOptionScope::kFormation;
  std::string names;
  for (const auto& n : OptimizerNames()) names += (names.empty() ? "" : ", ") + n;
  cmd.add_option("--optimizer", optimizer,
                 "Optimiser: " + names + " (default: the preset's, best)");
  cmd.add_option("--preset", preset,
                 "Optimiser preset YAML (default: config/optimizers/apiary.yaml, built in)")
      ->check(CLI::ExistingFile);
  cmd.add_option("--seed", seed, "Random seed")->capture_default_str();
  // ResolveBudget: --cycles, else --evals, else the preset's evaluations, else its cycles,
  // else 600 cycles. The built-in preset (DefaultPreset) gives 100,000 evaluations.
  const std::string split = formation ? ", split over the --starts" : "";
  auto* c = cmd.add_option("--cycles", cycles,
                           "Budget in the optimiser's cycles" + split +
                               " (default: the preset's budget; built in: 100,000 evaluations, "
                               "see --evals; a preset with none: 600 cycles)")
                ->check(CLI::Range(0LL, 100000000LL));
  auto* e = cmd.add_option("--evals", evaluations,
                           "Budget in evaluations" + split +
                               " (default: the preset's budget; built in: 100,000)")
                ->check(CLI::Range(1LL, 100000000000LL));
  c->excludes(e);
  if (formation) {
    cmd.add_option("--starts", starts,
                   "Global searches, each with an equal share of the budget and its own seed, "
                   "each refined; the plan is the best certified one (1: one search, the whole "
                   "budget). With --construct only: constructed starts (default 1)")
        ->check(CLI::Range(1, 64))
        ->each([this](const std::string&) { starts_given = true; })
        ->capture_default_str();
    cmd.add_option("--construct", construct,
                   "The constructive start (docs/optimizers.md): only (the plan is built and "
                   "refined without a global search; the search runs only if no constructed "
                   "start passes its certificate), join (one constructed start beside the "
                   "searches), off (the searches only: the paper's pipeline), auto (only above " +
                       std::to_string(kConstructAbove) +
                       " UAVs; up to that the searches, then one constructed start if no "
                       "searched start passes)")
        ->check(CLI::IsMember({"auto", "off", "join", "only"}))
        ->capture_default_str();
  }
  cmd.add_option("--threads", threads, "Evaluation threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  if (formation) {
    cmd.add_option("--kernel", kernel,
                   "Evaluation kernel: auto (fastest on this CPU), scalar (the reference), sse2, "
                   "avx2, avx512")
        ->check(CLI::IsMember(KernelChoices()))
        ->capture_default_str();
  }
  cmd.add_option("--progress", progress, "Progress bar: auto, always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
}

OptimizerPreset RunOptions::ResolvePreset() const {
  return preset.empty() ? DefaultPreset() : LoadOptimizerPresetFile(preset);
}

Budget RunOptions::ResolveBudget(const OptimizerPreset& p) const {
  if (cycles) return Budget::Cycles(*cycles);
  if (evaluations) return Budget::Evaluations(*evaluations);
  if (p.evaluations) return Budget::Evaluations(*p.evaluations);
  return Budget::Cycles(p.cycles.value_or(600));
}

std::string RunOptions::ResolveOptimizer(const OptimizerPreset& p) const {
  const std::string name = optimizer.empty() ? p.default_optimizer : optimizer;
  const auto& all = OptimizerNames();
  if (std::find(all.begin(), all.end(), name) == all.end()) {
    std::string names;
    for (const auto& n : all) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("--optimizer = '" + name + "': must be one of " + names);
  }
  return name;
}

Kernel RunOptions::ResolveKernel() const {
  const Kernel k = ParseKernel(kernel);
  if (!KernelSupported(k)) {
    throw std::invalid_argument("--kernel = '" + kernel + "': this CPU does not support it");
  }
  return k;
}

ConstructMode RunOptions::ResolveConstruct(int num_uavs) const {
  if (construct == "off") return ConstructMode::kOff;
  if (construct == "join") return ConstructMode::kJoin;
  if (construct == "only") return ConstructMode::kOnly;
  if (construct != "auto") {
    throw std::invalid_argument("--construct = '" + construct +
                                "': must be one of auto, off, join, only");
  }
  return num_uavs > kConstructAbove ? ConstructMode::kOnly : ConstructMode::kFallback;
}

int RunOptions::ResolveStarts(ConstructMode mode) const {
  if (mode == ConstructMode::kOnly && !starts_given) return 1;
  return starts;
}

int RunOptions::ResolveThreads() const {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

}  // namespace apiary::app
