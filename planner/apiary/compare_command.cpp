// `apiary compare`: every optimiser on several scenarios and seeds at one evaluation budget,
// runs in parallel over the cores; a table of medians and worst cases, and the raw results.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "apiary/app/finish_plan.hpp"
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
  long long evaluations = 100000;
  int jobs = 0;
  double trim = -1;  // < 0: each optimiser's own initialisation
  std::string out = "out/compare";
  std::string progress = "auto";
  std::string refine = "on";
  int starts = 4;
};

struct Job {
  std::string scenario_file, optimizer;
  std::uint64_t seed;
  RunResult result;
  std::string scenario;
  app::FinishedPlan finished;  // refined (with --refine on) and certified
  double total_s = 0;          // search + refinement + certificate (s)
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
        jobs.push_back({a.scenarios[s], o, a.first_seed + k, {}, scenarios[s].name, {}, 0});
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
    const auto t0 = std::chrono::steady_clock::now();
    const app::PipelineResult pr =
        app::PlanWithStarts(problem, job.optimizer, preset.settings, ev, budget, job.seed, a.starts,
                            a.refine == "on", 1);
    job.result = pr.run;
    job.finished = pr.plan;
    job.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
                   {"certificate", app::CertificateToJson(LoadScenarioFile(j.scenario_file),
                                                          j.finished.certificate)},
                   {"refinement", j.finished.refine ? app::RefineToJson(*j.finished.refine)
                                                    : nlohmann::json(nullptr)},
                   {"total_s", j.total_s},
                   {"evaluations", j.result.evaluations},
                   {"wall_s", j.result.wall_s},
                   {"convergence", app::TraceToJson(Thin(j.result.trace))}});
  }
  // Every figure is the certified one (the plan re-rolled out on the accuracy reference),
  // except the search-model error beside it, which shows what the search believed.
  std::string table =
      "| scenario | optimizer | median T (s) | worst T (s) | median certified error (m) | "
      "worst certified error (m) | certified (passed, no breach) | median search-model error (m) "
      "| median wall (s) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Scenario& sc : scenarios) {
    for (const auto& o : a.optimizers) {
      std::vector<double> T, err, serr, wall;
      int passed = 0;
      for (const Job& j : jobs) {
        if (j.scenario != sc.name || j.optimizer != o) continue;
        const Certificate& c = j.finished.certificate;
        T.push_back(c.objective.T);
        err.push_back(c.max_terminal_error_m);
        serr.push_back(j.finished.search.formation_error_m);
        wall.push_back(j.total_s);
        passed += c.passed() ? 1 : 0;
      }
      char row[512];
      std::snprintf(
          row, sizeof row, "| %s | %s | %.2f | %.2f | %.3g | %.3g | %d / %zu | %.3g | %.2f |\n",
          sc.name.c_str(), o.c_str(), Median(T), *std::max_element(T.begin(), T.end()), Median(err),
          *std::max_element(err.begin(), err.end()), passed, T.size(), Median(serr), Median(wall));
      table += row;
    }
  }
  std::printf(
      "budget: %lld evaluations per run in %d start(s), %d seeds from %llu, refinement %s\n\n%s",
      a.evaluations, a.starts, a.seeds, static_cast<unsigned long long>(a.first_seed),
      a.refine.c_str(), table.c_str());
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
      ->default_str("config/scenarios/{paper_v5,line5,triangle7}.yaml (shipped)");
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
  cmd->add_option("--starts", args->starts,
                  "Global searches per run, each with budget / starts, each refined (as apiary "
                  "plan)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--refine", args->refine,
                  "Refine every run's plan on the accurate model (every run is certified)")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  cmd->callback([args] { RunCompare(*args); });
}

}  // namespace apiary::cli
