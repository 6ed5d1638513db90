// `apiary plan` and `apiary evaluate`.
#include <cstdio>
#include <memory>

#include "apiary/app/finish_plan.hpp"
#include "apiary/app/progress.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

struct PlanArgs {
  std::string scenario;
  std::string output;
  std::string refine = "on";
  RunOptions run;
};

void RunPlan(const PlanArgs& a) {
  // A bad --output fails now, not after the run.
  if (!a.output.empty()) app::CheckOutputPath(a.output, {a.scenario, a.run.preset});
  const Scenario scenario = LoadScenarioFile(a.scenario);
  const FormationProblem problem(scenario, a.run.ResolveKernel());
  OptimizerPreset preset = a.run.ResolvePreset();
  const Budget budget = a.run.ResolveBudget(preset);
  FitGaHorizon(preset.settings, budget);
  const std::string name = a.run.ResolveOptimizer(preset);
  const int threads = a.run.ResolveThreads();
  auto evaluator = MakeEvaluator(threads);
  app::ProgressBar bar(name, static_cast<double>(budget.amount), a.run.progress);
  const bool by_cycles = budget.kind == Budget::Kind::kCycles;
  const app::ConstructMode construct = a.run.ResolveConstruct(scenario.num_uavs());
  const int starts = a.run.ResolveStarts(construct);
  const app::PipelineResult pr = app::PlanWithStarts(
      problem, name, preset.settings, *evaluator, budget, a.run.seed, starts, a.refine == "on",
      threads,
      [&](const TracePoint& p) {
        bar.Update(by_cycles ? p.cycle : static_cast<double>(p.evaluations),
                   "cycle " + std::to_string(p.cycle) + "  J " + Fmt("%.6g", p.best.J) + "  T " +
                       Fmt("%.1f", p.best.T) + " s");
      },
      {}, construct);
  bar.Finish();
  const app::FinishedPlan& f = pr.plan;
  const RunResult& r = pr.run;
  const Objective& o = f.certificate.objective;
  std::printf("scenario %s (%d UAVs, D = %d), optimizer %s, seed %llu\n", scenario.name.c_str(),
              scenario.num_uavs(), problem.dimension(), name.c_str(),
              static_cast<unsigned long long>(a.run.seed));
  std::string each;
  for (std::size_t k = 0; k < pr.start_T_s.size(); ++k) {
    each += (k ? ", " : "") + Fmt("%.2f", pr.start_T_s[k]) +
            (pr.start_constructed[k] ? " (constructed)" : "") +
            (pr.start_passed[k] ? "" : " (failed)");
  }
  std::string searches = "no global search";
  if (pr.starts_run > 0) {
    searches = std::to_string(pr.starts_run) + " global searches of " +
               std::to_string(std::max(1LL, budget.amount / starts)) +
               (by_cycles ? " cycles" : " evaluations") + " each";
  }
  std::printf("starts: %s, %d constructed; certified T per start: %s s; chose start %d\n",
              searches.c_str(), pr.constructed, each.c_str(), pr.chosen + 1);
  std::printf("%s", app::DescribeFinishedPlan(scenario, f).c_str());
  std::printf("T = %.3f s   J = %.6g   J1 = %.6g   J2 = %.6g   J3 = %.6g   (certified)\n", o.T, o.J,
              o.J1, o.J2, o.J3);
  std::printf(
      "feasible: %s (certified: inside the model, controls in bounds, d_safe <= pairs "
      "<= d_comm)\n",
      f.certificate.feasible() ? "yes" : "no");
  std::printf("terminal formation error: %.4g m (worst UAV, certified)\n",
              f.certificate.max_terminal_error_m);
  if (pr.starts_run > 0) {
    std::printf("evaluations: %lld in %d cycles, %.2f s, %.0f evals/s, %d thread%s, %s kernel\n",
                r.evaluations, r.cycles, r.wall_s,
                r.wall_s > 0 ? static_cast<double>(r.evaluations) / r.wall_s : 0.0, threads,
                threads == 1 ? "" : "s", KernelName(problem.kernel()).c_str());
  } else {
    std::printf("evaluations: none (no global search: the plan was constructed, %d thread%s)\n",
                threads, threads == 1 ? "" : "s");
  }
  if (!a.output.empty()) {
    app::WriteJsonFile(a.output, app::PlanToJson(problem, r, {a.scenario, budget, threads}, &f));
    std::printf("wrote %s\n", a.output.c_str());
  }
}

struct EvaluateArgs {
  std::string scenario;
  std::string candidate;
  std::string kernel = "auto";
};

void RunEvaluate(const EvaluateArgs& a) {
  const FormationProblem problem(LoadScenarioFile(a.scenario), ParseKernel(a.kernel));
  const Eigen::VectorXd x = app::ReadDecisionVector(a.candidate, problem);
  const Objective o = problem.Evaluate(x.data());
  nlohmann::json out = app::ObjectiveToJson(o);
  out["certificate"] = app::CertificateToJson(problem.scenario(), Certify(problem.scenario(), x));
  std::printf("%s\n", out.dump(1).c_str());
}

}  // namespace

void AddPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  auto* cmd = app.add_subcommand("plan", "Plan a formation reconfiguration for a scenario");
  cmd->add_option("--scenario", args->scenario, "Scenario YAML (config/scenarios/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--output,-o", args->output, "Write the plan as JSON to this file");
  cmd->add_option("--refine", args->refine,
                  "Local refinement (least time) on the accurate model after the global search")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  args->run.Register(*cmd);
  cmd->callback([args] { RunPlan(*args); });
}

void AddEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand("evaluate",
                                 "Evaluate a plan's decision vector; print its objective as JSON");
  cmd->add_option("--scenario", args->scenario, "Scenario YAML")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--candidate", args->candidate,
                  "JSON file holding `decision_vector` (e.g. a plan)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--kernel", args->kernel,
         "Evaluation kernel (as for plan; a plan's objective is exact with its own kernel)")
      ->check(CLI::IsMember(KernelChoices()))
      ->capture_default_str();
  cmd->callback([args] { RunEvaluate(*args); });
}

}  // namespace apiary::cli
