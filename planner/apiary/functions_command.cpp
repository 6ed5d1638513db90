// `apiary functions`: an optimiser on a benchmark function.
#include <cmath>
#include <cstdio>
#include <memory>

#include "apiary/app/progress.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/benchmark_functions.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

struct FunctionsArgs {
  std::string function;
  int dimension = 30;
  int runs = 1;
  std::string output;
  RunOptions run;
};

void RunFunctions(const FunctionsArgs& a) {
  const TestFunctionProblem problem(ParseTestFunction(a.function), a.dimension);
  OptimizerPreset preset = a.run.ResolvePreset();
  const Budget budget = a.run.ResolveBudget(preset);
  FitGaHorizon(preset.settings, budget);
  const std::string name = a.run.ResolveOptimizer(preset);
  const int threads = a.run.ResolveThreads();
  std::unique_ptr<BatchEvaluator> evaluator = MakeEvaluator(threads);

  nlohmann::json runs = nlohmann::json::array();
  double sum = 0, sum2 = 0;
  app::ProgressBar bar(name + " on " + problem.name(), a.runs, a.run.progress);
  for (int k = 0; k < a.runs; ++k) {
    const std::uint64_t seed = a.run.seed + static_cast<std::uint64_t>(k);
    auto opt = MakeOptimizer(name, preset.settings, problem, seed);
    const RunResult r = Minimize(*opt, problem, *evaluator, budget, seed);
    sum += r.best.J;
    sum2 += r.best.J * r.best.J;
    runs.push_back({{"seed", seed},
                    {"best_J", r.best.J},
                    {"evaluations", r.evaluations},
                    {"cycles", r.cycles},
                    {"wall_s", r.wall_s},
                    {"convergence", app::TraceToJson(r.trace)}});
    bar.Update(k + 1, "best " + std::to_string(r.best.J));
  }
  bar.Finish();
  const double mean = sum / a.runs;
  const double sd =
      a.runs > 1 ? std::sqrt(std::max(0.0, (sum2 - a.runs * mean * mean) / (a.runs - 1))) : 0;
  std::printf("%s on %s (D = %d, optimum %.6g): best J mean %.6g, std %.6g over %d run%s\n",
              name.c_str(), problem.name().c_str(), a.dimension, problem.optimum(), mean, sd,
              a.runs, a.runs == 1 ? "" : "s");
  if (!a.output.empty()) {
    app::WriteJsonFile(a.output, {{"function", problem.name()},
                                  {"dimension", a.dimension},
                                  {"optimizer", name},
                                  {"optimum", problem.optimum()},
                                  {"mean", mean},
                                  {"std", sd},
                                  {"runs", runs}});
    std::printf("wrote %s\n", a.output.c_str());
  }
}

}  // namespace

void AddFunctionsCommand(CLI::App& app) {
  auto args = std::make_shared<FunctionsArgs>();
  auto* cmd = app.add_subcommand("functions", "Run an optimiser on a benchmark function");
  cmd->add_option("--function", args->function, "sphere, rosenbrock, ackley or schwefel")
      ->required()
      ->check(CLI::IsMember({"sphere", "rosenbrock", "ackley", "schwefel"}));
  cmd->add_option("--dim", args->dimension, "Dimension")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--runs", args->runs, "Independent runs (seeds seed, seed+1, ...)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--output,-o", args->output, "Write the results as JSON to this file");
  args->run.Register(*cmd, app::RunOptionScope::kFunction);
  cmd->callback([args] { RunFunctions(*args); });
}

}  // namespace apiary::cli
