// libFuzzer target: an optimiser preset YAML (LoadOptimizerPresetString), then what
// `apiary plan --preset` does with a preset it accepted: the budget and the GA horizon
// (FitGaHorizon, per start as PlanWithStarts does), then the preset's optimiser (and one
// other) built on the V5 problem and driven for two cycles with made-up objectives (no
// rollouts).
// Optimisers whose populations are too large to build per input are skipped.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "apiary/app/run_options.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"

using namespace apiary;

namespace {

// Candidates per cycle an optimiser may ask for, at most, for the target to stay fast.
constexpr long long kMaxPopulation = 2000;

bool Small(const std::string& name, const OptimizerSettings& s) {
  const long long abc = static_cast<long long>(s.abc.food_sources) + s.abc.onlookers;
  if (name == "mabc" || name == "abc") return abc <= kMaxPopulation;
  if (name == "pso") return s.pso.particles <= kMaxPopulation;
  if (name == "ga") return s.ga.population <= kMaxPopulation;
  if (name == "hpsoga") return s.hpsoga.pso.particles <= kMaxPopulation;
  if (name == "cmaes" || name == "best") return s.cmaes.population <= kMaxPopulation;
  if (name == "hybrid")
    return abc <= kMaxPopulation && s.cmaes.population <= kMaxPopulation &&
           s.hybrid.sources <= kMaxPopulation;
  return false;  // an optimiser this target does not know the size of
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const FormationProblem& problem = fuzz::V5Problem();
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  OptimizerPreset p;
  if (!fuzz::GuardLoader<ConfigError>("LoadOptimizerPresetString", "fuzz/preset.yaml", [&] {
        p = LoadOptimizerPresetString(yaml, "fuzz/preset.yaml");
      })) {
    return 0;
  }
  // RunOptions::ResolveBudget with no command-line budget, then PlanWithStarts' share of
  // its default 4 starts.
  const Budget budget =
      p.evaluations ? Budget::Evaluations(*p.evaluations) : Budget::Cycles(p.cycles.value_or(600));
  OptimizerSettings whole = p.settings;
  fuzz::Guard("FitGaHorizon(preset budget)", [&] { app::FitGaHorizon(whole, budget); });
  Budget share = budget;
  share.amount = std::max(1LL, budget.amount / 4);
  OptimizerSettings fitted = p.settings;
  fuzz::Guard("FitGaHorizon(per-start budget)", [&] { app::FitGaHorizon(fitted, share); });

  // The preset's own optimiser (what `apiary plan --preset` runs) and one other, chosen by
  // the input, so that every optimiser meets every setting without building all of them.
  const std::vector<std::string>& names = OptimizerNames();
  for (const std::string& name : {p.default_optimizer, names[size % names.size()]}) {
    if (!Small(name, fitted)) continue;
    fuzz::Guard("an optimiser of an accepted preset", [&] {
      std::unique_ptr<Optimizer> opt = MakeOptimizer(name, fitted, problem, 1);
      std::vector<Objective> results;
      for (int cycle = 0; cycle < 2; ++cycle) {
        const CandidateBatch& X = opt->Ask();
        if (X.rows() != problem.dimension() || X.cols() < 1) {
          fuzz::Finding("Optimizer::Ask", name + " asked for a batch of the wrong shape");
        }
        results.assign(static_cast<std::size_t>(X.cols()), Objective{});
        for (Eigen::Index k = 0; k < X.cols(); ++k) {
          results[k].J = static_cast<double>((k * 7919 + cycle * 104729) % 1000);
          results[k].T = 1;
        }
        opt->Tell(results);
      }
    });
  }
  return 0;
}
