// `apiary plan` and `apiary evaluate`.
#include <chrono>
#include <cstdio>
#include <memory>

#include "apiary/app/exit_codes.hpp"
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
  double trajectory_step_s = app::PlanMetadata::kDefaultTrajectoryStepS;
  RunOptions run;
};

std::string Plural(int n, const char* word) {
  const std::string w = word;
  return std::to_string(n) + " " + w + (n == 1 ? "" : (w.back() == 'h' ? "es" : "s"));
}

void RunPlan(const PlanArgs& a) {
  // A bad --output fails now, not after the run.
  if (!a.output.empty()) app::CheckOutputPath(a.output, {a.scenario, a.run.preset});
  std::vector<std::string> warnings;
  const Scenario scenario = LoadScenarioFile(a.scenario, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "apiary: warning: %s\n", w.c_str());
  const FormationProblem problem(scenario, a.run.ResolveKernel());
  OptimizerPreset preset = a.run.ResolvePreset();
  const Budget budget = a.run.ResolveBudget(preset);
  FitGaHorizon(preset.settings, budget);
  const std::string name = a.run.ResolveOptimizer(preset);
  const int threads = a.run.ResolveThreads();
  auto evaluator = MakeEvaluator(threads);
  const bool by_cycles = budget.kind == Budget::Kind::kCycles;
  app::PipelineProgress progress(static_cast<double>(budget.amount), by_cycles, a.run.progress);
  const app::ConstructMode construct = a.run.ResolveConstruct(scenario.num_uavs());
  const int starts = a.run.ResolveStarts(construct);
  const auto t0 = std::chrono::steady_clock::now();
  const app::PipelineResult pr = app::PlanWithStarts(
      problem, name, preset.settings, *evaluator, budget, a.run.seed, starts, a.refine == "on",
      threads, [&](const TracePoint& p) { progress.Search(p); }, {}, construct,
      [&](const app::StageEvent& e) { progress.Stage(e); });
  progress.Finish();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const app::FinishedPlan& f = pr.plan;
  const RunResult& r = pr.run;
  const Certificate& c = f.certificate;
  const Objective& o = c.objective;
  const bool any_constructed = pr.constructed > 0;
  // The verdict first, so that nobody reads a failed plan's numbers as a result.
  std::printf("%s\n", app::VerdictLine(scenario, c).c_str());
  if (!c.passed()) std::printf("%s", app::FailureHints(scenario, c, f.x, any_constructed).c_str());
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
    searches = Plural(pr.starts_run, "global search") + " of " +
               std::to_string(std::max(1LL, budget.amount / starts)) +
               (by_cycles ? " cycles" : " evaluations") + (pr.starts_run > 1 ? " each" : "");
  }
  std::printf(
      "starts: %s, %d constructed%s; T per start on the accuracy reference: %s s; chose "
      "start %d\n",
      searches.c_str(), pr.constructed,
      pr.fell_back ? " (the second way, tried because the first found no certified plan)" : "",
      each.c_str(), pr.chosen + 1);
  std::printf("%s", app::DescribeFinishedPlan(scenario, f).c_str());
  std::printf(
      "T = %.3f s   J = %.6g   J1 = %.6g   J2 = %.6g   J3 = %.6g   (accuracy reference, "
      "%s)\n",
      o.T, o.J, o.J1, o.J2, o.J3, c.passed() ? "certified" : "NOT CERTIFIED");
  std::printf("constraints: %s (inside the model, controls in bounds, d_safe <= pairs <= d_comm)\n",
              c.feasible() ? "held" : "BROKEN");
  std::printf("terminal formation error: %.4g m (worst UAV, tolerance %.4g m)\n",
              c.max_terminal_error_m, c.tolerance_m);
  if (pr.starts_run > 0) {
    std::printf("evaluations: %lld in %d cycles, %.2f s, %.0f evals/s, %s, %s kernel\n",
                r.evaluations, r.cycles, r.wall_s,
                r.wall_s > 0 ? static_cast<double>(r.evaluations) / r.wall_s : 0.0,
                Plural(threads, "thread").c_str(), KernelName(problem.kernel()).c_str());
  } else {
    std::printf("evaluations: none (no global search: the plan was constructed, %s)\n",
                Plural(threads, "thread").c_str());
  }
  std::printf("planned in %.2f s\n", wall_s);
  if (!a.output.empty()) {
    app::PlanMetadata meta{a.scenario, budget, threads};
    meta.optimizer = name;
    meta.preset = a.run.preset;
    meta.seed = a.run.seed;
    meta.construct = a.run.construct;
    meta.pipeline = &pr;
    meta.trajectory_step_s = a.trajectory_step_s;
    app::WriteJsonFile(a.output, app::PlanToJson(problem, r, meta, &f));
    std::printf("wrote %s%s\n", a.output.c_str(),
                c.passed() ? "" : " (a plan that FAILED its certificate: status not_certified)");
  }
  std::fflush(stdout);
  if (!c.passed())
    throw app::NotCertified("the plan failed its certificate: " + c.failure(scenario));
}

struct EvaluateArgs {
  std::string scenario;
  std::string candidate;
  std::string kernel = "auto";
  bool json = false;
};

void RunEvaluate(const EvaluateArgs& a) {
  const Scenario scenario = LoadScenarioFile(a.scenario);
  const FormationProblem problem(scenario, ParseKernel(a.kernel));
  const nlohmann::json doc = app::ParsePlanJson(app::ReadTextFile(a.candidate), a.candidate);
  const Eigen::VectorXd x = app::DecisionVectorFromJson(doc, problem, a.candidate);
  // The truth first: the vector re-rolled out on the accuracy reference, as the agents fly it.
  const Certificate c = Certify(scenario, x);
  const Objective search = problem.Evaluate(x.data());
  std::vector<std::string> warnings;
  if (doc.contains("scenario") && doc["scenario"].is_string() &&
      doc["scenario"].get<std::string>() != scenario.name) {
    warnings.push_back("the plan was made for scenario '" +
                       Abbreviate(doc["scenario"].get<std::string>()) + "', not '" + scenario.name +
                       "': its numbers below are for '" + scenario.name + "'");
  }
  if (doc.contains("scenario_digest") && doc["scenario_digest"].is_string() &&
      doc["scenario_digest"].get<std::string>() != app::ScenarioDigest(scenario)) {
    warnings.push_back("the scenario differs from the one the plan was made for (digest " +
                       Abbreviate(doc["scenario_digest"].get<std::string>()) + ", this one " +
                       app::ScenarioDigest(scenario) + ")");
  }
  if (doc.contains("certificate") && doc["certificate"].is_object() &&
      doc["certificate"].contains("passed") && doc["certificate"]["passed"].is_boolean() &&
      doc["certificate"]["passed"].get<bool>() != c.passed()) {
    warnings.push_back(std::string("the plan file says its certificate ") +
                       (c.passed() ? "failed" : "passed") + "; certified again here, it " +
                       (c.passed() ? "passes" : "fails"));
  }
  for (const auto& w : warnings) std::fprintf(stderr, "apiary: warning: %s\n", w.c_str());
  if (a.json) {
    nlohmann::ordered_json out;
    out["certified"] = c.passed();
    out["verdict"] = app::VerdictLine(scenario, c);
    out["warnings"] = warnings;
    out["certificate"] = app::CertificateToJson(scenario, c);
    out["objective"] = app::ObjectiveToJson(c.objective);
    out["search_model_objective"] = app::ObjectiveToJson(search);
    out["search_model_substeps"] = scenario.cptd.substeps;
    std::printf("%s\n", out.dump(1).c_str());
  } else {
    std::printf("%s\n", app::VerdictLine(scenario, c).c_str());
    if (!c.passed()) std::printf("%s", app::FailureHints(scenario, c, x, true).c_str());
    for (const auto& w : warnings) std::printf("warning: %s\n", w.c_str());
    std::printf("accuracy reference (%d RK4 steps per segment, h = %.4g s; what the agents fly):\n",
                c.steps_per_segment, c.step_s);
    std::printf("  T = %.3f s   J = %.6g   J1 = %.6g   J2 = %.6g   J3 = %.6g\n", c.objective.T,
                c.objective.J, c.objective.J1, c.objective.J2, c.objective.J3);
    std::printf(
        "  terminal formation error %.4g m (worst UAV, tolerance %.4g m), pairs %.1f .. "
        "%.1f m (d_safe %g m, d_comm %g m), constraints %s\n",
        c.max_terminal_error_m, c.tolerance_m, c.min_pair_m, c.max_pair_m, scenario.d_safe_m,
        scenario.d_comm_m, c.feasible() ? "held" : "BROKEN");
    std::printf(
        "search model only (%d RK4 steps per segment, the optimiser's own; not a result):\n",
        scenario.cptd.substeps);
    std::printf("  J = %.6g, formation error %.4g m\n", search.J, search.formation_error_m);
  }
  std::fflush(stdout);
  if (!c.passed())
    throw app::NotCertified("the plan failed its certificate: " + c.failure(scenario));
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
  cmd->add_option("--trajectory-step-s", args->trajectory_step_s,
                  "The plan file's trajectory samples: every this many seconds of the reference "
                  "grid (0: every grid step)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  args->run.Register(*cmd);
  cmd->callback([args] { RunPlan(*args); });
}

void AddEvaluateCommand(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  auto* cmd = app.add_subcommand(
      "evaluate", "Certify a plan's decision vector on the accuracy reference; exit 3 if it fails");
  cmd->add_option("--scenario", args->scenario, "Scenario YAML")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--candidate", args->candidate,
                  "JSON file holding `decision_vector` (e.g. a plan file)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", args->json,
                "Print JSON (certified, verdict, warnings, certificate, objective, "
                "search_model_objective) instead of text");
  cmd->add_option(
         "--kernel", args->kernel,
         "Evaluation kernel (as for plan; a plan's objective is exact with its own kernel)")
      ->check(CLI::IsMember(KernelChoices()))
      ->capture_default_str();
  cmd->callback([args] { RunEvaluate(*args); });
}

}  // namespace apiary::cli
