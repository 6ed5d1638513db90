// `apiary bench`: the cost of one evaluation for the scalar reference and the batch kernel,
// and of one full paper-budget run of the modified ABC.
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
  std::vector<std::string> scenarios{APIARY_CONFIG_DIR "/scenarios/paper_v5.yaml",
                                     APIARY_CONFIG_DIR "/scenarios/triangle7.yaml",
                                     APIARY_CONFIG_DIR "/scenarios/grid20.yaml"};
  double min_time_s = 1.0;
  int candidates = 1024;
  long long run_cycles = 600;
  std::vector<int> run_threads{1, 2};
  bool skip_runs = false;
  std::string kernel = "auto";
  std::string json;
};

// Short names for the JSON ("v5", "tri7", "n20"), else the scenario's own name.
std::string ShortName(const std::string& name) {
  if (name == "paper_v5") return "v5";
  if (name == "triangle7") return "tri7";
  if (name == "grid20") return "n20";
  return name;
}

struct KernelTiming {
  double us_per_eval, ns_per_uav_substep, in_model_fraction;
};

KernelTiming TimeKernel(const FormationProblem& problem, const CandidateBatch& X,
                        double min_time_s) {
  const Scenario& sc = problem.scenario();
  const int n = static_cast<int>(X.cols());
  std::vector<Objective> out(n);
  problem.EvaluateRange(X, 0, n, out.data());  // warm-up
  int in_model = 0;
  for (const auto& o : out) in_model += o.in_model ? 1 : 0;
  long long evals = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  do {
    problem.EvaluateRange(X, 0, n, out.data());
    evals += n;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (elapsed < min_time_s);
  const double us = 1e6 * elapsed / static_cast<double>(evals);
  const double uav_substeps = double(sc.num_uavs()) * sc.cptd.segments * sc.cptd.substeps;
  return {us, 1e3 * us / uav_substeps, double(in_model) / n};
}

void RunBench(const BenchArgs& a) {
  const Kernel batch = ParseKernel(a.kernel == "scalar" ? "auto" : a.kernel);
  nlohmann::json kernels = nlohmann::json::array();
  std::printf("batch kernel: %s\n\n", KernelName(batch).c_str());
  std::printf("%-10s %5s %8s %14s %14s %10s %9s\n", "scenario", "UAVs", "kernel", "us/eval",
              "ns/UAV-step", "speed-up", "in-model");
  for (const auto& file : a.scenarios) {
    const Scenario sc = LoadScenarioFile(file);
    const FormationProblem scalar(sc, Kernel::kScalar), fast(sc, batch);
    const CandidateBatch X = app::NearTrim(scalar, a.candidates, 7);
    const KernelTiming ts = TimeKernel(scalar, X, a.min_time_s);
    const KernelTiming tb = TimeKernel(fast, X, a.min_time_s);
    const std::string name = ShortName(sc.name);
    std::printf("%-10s %5d %8s %14.2f %14.2f %10s %8.1f%%\n", name.c_str(), sc.num_uavs(), "scalar",
                ts.us_per_eval, ts.ns_per_uav_substep, "1.0x", 100 * ts.in_model_fraction);
    std::printf("%-10s %5d %8s %14.2f %14.2f %9.1fx %8.1f%%\n", name.c_str(), sc.num_uavs(),
                "batch", tb.us_per_eval, tb.ns_per_uav_substep, ts.us_per_eval / tb.us_per_eval,
                100 * tb.in_model_fraction);
    for (const auto& [kname, t] : {std::pair{"scalar", ts}, std::pair{"batch", tb}}) {
      kernels.push_back({{"name", kname},
                         {"scenario", name},
                         {"kernel", kname == std::string("batch") ? KernelName(batch) : "scalar"},
                         {"ns_per_uav_substep", t.ns_per_uav_substep},
                         {"us_per_eval", t.us_per_eval},
                         {"uavs", sc.num_uavs()},
                         {"in_model_fraction", t.in_model_fraction}});
    }
  }
  nlohmann::json runs = nlohmann::json::array();
  if (!a.skip_runs) {
    const FormationProblem problem(LoadScenarioFile(a.scenarios.front()), batch);
    const OptimizerPreset preset = DefaultPreset();
    std::printf(
        "\nmodified ABC, paper budget (N_f = 300, N_p = 600, %lld cycles) on %s, %s kernel:\n",
        a.run_cycles, problem.name().c_str(), KernelName(batch).c_str());
    for (int threads : a.run_threads) {
      std::unique_ptr<BatchEvaluator> ev = MakeEvaluator(threads);
      auto opt = MakeOptimizer("mabc", preset.settings, problem, 1);
      const RunResult r = Minimize(*opt, problem, *ev, Budget::Cycles(a.run_cycles), 1);
      const double eps = static_cast<double>(r.evaluations) / r.wall_s;
      std::printf(
          "  %d thread%s: %.2f s wall, %lld evaluations, %.0f evals/s, optimiser bookkeeping %.2f "
          "s (%.1f%%), best J %.6g, feasible %s\n",
          threads, threads == 1 ? " " : "s", r.wall_s, r.evaluations, eps, r.optimizer_s,
          100 * r.optimizer_s / r.wall_s, r.best.J, r.best.feasible() ? "yes" : "no");
      runs.push_back({{"threads", threads},
                      {"wall_s", r.wall_s},
                      {"evaluations", r.evaluations},
                      {"optimizer_s", r.optimizer_s},
                      {"best_J", r.best.J},
                      {"feasible", r.best.feasible()}});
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
  auto* cmd =
      app.add_subcommand("bench", "Measure the scalar and batch kernels and a paper-budget run");
  cmd->add_option("--scenario", args->scenarios,
                  "Scenario files to time (the first is used for the runs)")
      ->check(CLI::ExistingFile)
      ->default_str("config/scenarios/{paper_v5,triangle7,grid20}.yaml (shipped)");
  cmd->add_option("--kernel", args->kernel, "Batch kernel to compare with the scalar reference")
      ->check(CLI::IsMember({"auto", "sse2", "avx2", "avx512"}))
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
