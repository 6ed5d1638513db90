// `apiary bench`: the cost of one evaluation and of one paper-budget run.
//
// Kernel figures use candidates near trim (thrust near drag, n near 1, small roll), which
// stay inside the model for the whole manoeuvre: uniformly drawn candidates mostly leave
// it within seconds and would make a rollout look cheaper than the ones that matter.
#include <chrono>
#include <cstdio>
#include <memory>

#include "apiary/app/bench_support.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

struct BenchArgs {
  std::vector<std::string> scenarios{"config/scenarios/paper_v5.yaml",
                                     "config/scenarios/triangle7.yaml"};
  double min_time_s = 1.0;
  int candidates = 1000;
  long long run_cycles = 600;
  std::vector<int> run_threads{1, 2};
  bool skip_runs = false;
  std::string json;
};

void RunBench(const BenchArgs& a) {
  nlohmann::json kernels = nlohmann::json::array();
  std::printf("%-12s %-8s %6s %9s %12s %16s %9s\n", "scenario", "kernel", "UAVs", "substeps",
              "us/eval", "ns/UAV-substep", "in-model");
  for (const auto& file : a.scenarios) {
    const FormationProblem problem(LoadScenarioFile(file));
    const Scenario& sc = problem.scenario();
    const CandidateBatch X = app::NearTrim(problem, a.candidates, 7);
    std::vector<Objective> out(a.candidates);
    int in_model = 0;
    problem.EvaluateRange(X, 0, a.candidates, out.data());
    for (const auto& o : out) in_model += o.in_model ? 1 : 0;
    long long evals = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double elapsed = 0;
    do {
      problem.EvaluateRange(X, 0, a.candidates, out.data());
      evals += a.candidates;
      elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (elapsed < a.min_time_s);
    const double us = 1e6 * elapsed / static_cast<double>(evals);
    const double uav_substeps = double(sc.num_uavs()) * sc.cptd.segments * sc.cptd.substeps;
    const double ns = 1e3 * us / uav_substeps;
    std::printf("%-12s %-8s %6d %9d %12.2f %16.2f %8.1f%%\n", sc.name.c_str(), "scalar",
                sc.num_uavs(), sc.cptd.segments * sc.cptd.substeps, us, ns,
                100.0 * in_model / a.candidates);
    kernels.push_back({{"name", "scalar"},
                       {"scenario", sc.name},
                       {"ns_per_uav_substep", ns},
                       {"us_per_eval", us},
                       {"in_model_fraction", double(in_model) / a.candidates}});
  }
  nlohmann::json runs = nlohmann::json::array();
  if (!a.skip_runs) {
    const FormationProblem problem(LoadScenarioFile(a.scenarios.front()));
    OptimizerPreset preset = PaperPreset();
    std::printf("\nmodified ABC, paper budget (N_f = 300, N_p = 600, %lld cycles) on %s:\n",
                a.run_cycles, problem.name().c_str());
    for (int threads : a.run_threads) {
      std::unique_ptr<BatchEvaluator> ev;
      if (threads > 1)
        ev = std::make_unique<ThreadPoolEvaluator>(threads);
      else
        ev = std::make_unique<SerialEvaluator>();
      auto opt = MakeOptimizer("mabc", preset.settings, problem, 1);
      const RunResult r = Minimize(*opt, problem, *ev, Budget::Cycles(a.run_cycles), 1);
      std::printf(
          "  %d thread%s: %.2f s wall, %lld evaluations, %.0f evals/s, best J %.6g, T %.2f s, "
          "feasible %s, error %.1f m\n",
          threads, threads == 1 ? " " : "s", r.wall_s, r.evaluations,
          static_cast<double>(r.evaluations) / r.wall_s, r.best.J, r.best.T,
          r.best.feasible() ? "yes" : "no", r.best.formation_error_m);
      runs.push_back({{"threads", threads},
                      {"wall_s", r.wall_s},
                      {"evaluations", r.evaluations},
                      {"cycles", r.cycles},
                      {"best_J", r.best.J},
                      {"feasible", r.best.feasible()},
                      {"formation_error_m", r.best.formation_error_m}});
    }
  }
  if (!a.json.empty()) {
    app::WriteJsonFile(a.json, {{"kernels", kernels}, {"paper_budget_run", runs}});
    std::printf("wrote %s\n", a.json.c_str());
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand("bench", "Measure the evaluation kernel and a paper-budget run");
  cmd->add_option("--scenario", args->scenarios,
                  "Scenario files to time (the first is used for the runs)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--min-time", args->min_time_s, "Seconds to time each kernel")
      ->check(CLI::Range(0.01, 600.0))
      ->capture_default_str();
  cmd->add_option("--candidates", args->candidates, "Candidates per timed batch")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--run-cycles", args->run_cycles, "Cycles of the timed modified-ABC runs")
      ->check(CLI::Range(1LL, 100000LL))
      ->capture_default_str();
  cmd->add_option("--run-threads", args->run_threads, "Thread counts of the timed runs")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->add_flag("--skip-runs", args->skip_runs, "Time the kernels only");
  cmd->add_option("--json", args->json, "Also write the figures as JSON to this file");
  cmd->callback([args] { RunBench(*args); });
}

}  // namespace apiary::cli
