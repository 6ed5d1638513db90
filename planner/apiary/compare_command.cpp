// `apiary compare`: every optimiser on several scenarios and seeds at one evaluation budget,
// runs in parallel over the cores; a table of medians and worst cases, and the raw results.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "apiary/app/result_json.hpp"
#include "apiary/app/runs.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

struct CompareArgs {
  std::vector<std::string> scenarios{APIARY_CONFIG_DIR "/scenarios/paper_v5.yaml",
                                     APIARY_CONFIG_DIR "/scenarios/line5.yaml",
                                     APIARY_CONFIG_DIR "/scenarios/triangle7.yaml"};
  std::vector<std::string> optimizers{"mabc", "abc", "pso", "ga", "hpsoga", "cmaes", "best"};
  int seeds = 20;
  std::uint64_t first_seed = 1;
  long long evaluations = 540000;
  int jobs = 0;
  double trim = -1;  // < 0: each optimiser's own initialisation
  std::string out = "out/compare";
  std::string progress = "auto";
};

struct Job {
  std::string scenario_file, optimizer;
  std::uint64_t seed;
  RunResult result;
  std::string scenario;
};

// At most ~100 trace points per run, log-spaced in evaluations, plus the last.
std::vector<TracePoint> Thin(const std::vector<TracePoint>& t) {
  std::vector<TracePoint> out;
  double next = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (static_cast<double>(t[i].evaluations) >= next || i + 1 == t.size()) {
      out.push_back(t[i]);
      next = std::max(next * 1.07, static_cast<double>(t[i].evaluations) * 1.07);
    }
  }
  return out;
}

using app::Median;

void RunCompare(const CompareArgs& a) {
  std::vector<Scenario> scenarios;
  for (const auto& f : a.scenarios) scenarios.push_back(LoadScenarioFile(f));
  for (const auto& o : a.optimizers) {
    const auto& all = OptimizerNames();
    if (std::find(all.begin(), all.end(), o) == all.end()) {
      throw std::invalid_argument("--optimizers: '" + o + "' is not a known optimizer");
    }
  }
  std::vector<Job> jobs;
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    for (const auto& o : a.optimizers) {
      for (int k = 0; k < a.seeds; ++k)
        jobs.push_back({a.scenarios[s], o, a.first_seed + k, {}, scenarios[s].name});
    }
  }
  OptimizerPreset preset = DefaultPreset();
  const Budget budget = Budget::Evaluations(a.evaluations);
  FitGaHorizon(preset.settings, budget);
  if (a.trim >= 0) preset.settings.init.trim_fraction = a.trim;
  app::MakeDirectories(a.out, "--out");  // before any run: a bad --out fails at once
  app::ParallelRuns(static_cast<int>(jobs.size()), a.jobs, "compare", a.progress, [&](int j) {
    Job& job = jobs[j];
    const FormationProblem problem(LoadScenarioFile(job.scenario_file));
    SerialEvaluator ev;  // one run per core: parallel over runs, not within one
    auto opt = MakeOptimizer(job.optimizer, preset.settings, problem, job.seed);
    job.result = Minimize(*opt, problem, ev, budget, job.seed);
    return job.scenario + " " + job.optimizer + " seed " + std::to_string(job.seed);
  });

  // Raw results and the table.
  nlohmann::json raw = nlohmann::json::array();
  for (const Job& j : jobs) {
    const Objective& o = j.result.best;
    raw.push_back({{"scenario", j.scenario},
                   {"optimizer", j.optimizer},
                   {"seed", j.seed},
                   {"objective", app::ObjectiveToJson(o)},
                   {"evaluations", j.result.evaluations},
                   {"wall_s", j.result.wall_s},
                   {"convergence", app::TraceToJson(Thin(j.result.trace))}});
  }
  std::string table =
      "| scenario | optimizer | median J | worst J | median error (m) | worst error (m) | median T "
      "(s) | reached (J1 = J2 = 0, error < 1 m) | median wall (s) "
      "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Scenario& sc : scenarios) {
    for (const auto& o : a.optimizers) {
      std::vector<double> J, err, T, wall;
      int reached = 0;
      for (const Job& j : jobs) {
        if (j.scenario != sc.name || j.optimizer != o) continue;
        const Objective& b = j.result.best;
        J.push_back(b.J);
        err.push_back(b.formation_error_m);
        T.push_back(b.T);
        wall.push_back(j.result.wall_s);
        reached += (b.feasible() && b.formation_error_m < 1.0) ? 1 : 0;
      }
      char row[512];
      std::snprintf(
          row, sizeof row, "| %s | %s | %.4g | %.4g | %.3g | %.3g | %.1f | %d / %zu | %.2f |\n",
          sc.name.c_str(), o.c_str(), Median(J), *std::max_element(J.begin(), J.end()), Median(err),
          *std::max_element(err.begin(), err.end()), Median(T), reached, J.size(), Median(wall));
      table += row;
    }
  }
  std::printf("budget: %lld evaluations per run, %d seeds from %llu\n\n%s", a.evaluations, a.seeds,
              static_cast<unsigned long long>(a.first_seed), table.c_str());
  const std::string dir = a.out;
  app::WriteJsonFile(dir + "/results.json", {{"evaluations", a.evaluations},
                                             {"seeds", a.seeds},
                                             {"first_seed", a.first_seed},
                                             {"runs", raw}});
  std::ofstream(dir + "/table.md") << table;
  std::printf("\nwrote %s/results.json and %s/table.md\n", dir.c_str(), dir.c_str());
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  auto* cmd = app.add_subcommand(
      "compare", "Every optimiser on several scenarios and seeds at one evaluation budget");
  cmd->add_option("--scenario", args->scenarios, "Scenario files")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cmd->add_option("--optimizers", args->optimizers, "Optimisers to compare")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--seeds", args->seeds, "Seeds per optimiser and scenario")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--first-seed", args->first_seed, "First seed")->capture_default_str();
  cmd->add_option("--evals", args->evaluations, "Evaluation budget per run")
      ->check(CLI::Range(1LL, 100000000000LL))
      ->capture_default_str();
  cmd->add_option("--jobs", args->jobs, "Runs in parallel (0: one per core)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--init-trim", args->trim,
                  "Share of every initial population drawn near trim (default: none)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_option("--progress", args->progress, "auto, always, never")->capture_default_str();
  cmd->callback([args] { RunCompare(*args); });
}

}  // namespace apiary::cli
