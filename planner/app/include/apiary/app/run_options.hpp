// Command-line options shared by everything that runs an optimiser (apiary, apiary-planner).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>

#include "apiary/app/finish_plan.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"

namespace apiary::app {

// Which of RunOptions' options a command registers: all of them (a formation: apiary plan,
// apiary-planner), or those that apply to a benchmark function (apiary functions: no
// --starts, --construct or --kernel, which only a formation problem uses).
enum class RunOptionScope { kFormation, kFunction };

// Options shared by every subcommand that runs an optimiser.
struct RunOptions {
  std::string optimizer;  // empty: the preset's
  std::string preset;     // empty: the built-in paper preset
  std::uint64_t seed = 1;
  std::optional<long long> cycles, evaluations;
  int threads = 0;  // 0: all cores
  int starts = 4;   // global searches, each with budget / starts, each refined (finish_plan.hpp)
  std::string progress = "auto";
  std::string kernel = "auto";  // evaluation kernel: auto, scalar, sse2, avx2, avx512
  // The constructive start (apiary/construct.hpp): auto, off, join, only (ResolveConstruct).
  std::string construct = "auto";
  bool starts_given = false;  // --starts was on the command line

  void Register(CLI::App& cmd, RunOptionScope scope = RunOptionScope::kFormation);
  // The preset with command-line overrides applied; the budget; the optimiser's name.
  OptimizerPreset ResolvePreset() const;
  Budget ResolveBudget(const OptimizerPreset& p) const;
  std::string ResolveOptimizer(const OptimizerPreset& p) const;
  int ResolveThreads() const;
  Kernel ResolveKernel() const;
  // auto: only for swarms of more than kConstructAbove UAVs, off below.
  ConstructMode ResolveConstruct(int num_uavs) const;
  // The starts: --starts, or 1 by default when the plan is constructed only (each
  // constructed start is a full refinement; docs/optimizers.md).
  int ResolveStarts(ConstructMode mode) const;
};

// The built-in preset (identical to config/optimizers/apiary.yaml): optimizer `best`, the
// paper's parameters for every algorithm.
OptimizerPreset DefaultPreset();
// Sets the horizon of the GA's non-uniform mutation from the budget.
void FitGaHorizon(OptimizerSettings& s, const Budget& budget);

}  // namespace apiary::app
