// The paper's formation experiments (Figures 5-10) and the two ablations of the modified
// ABC, for `apiary reproduce`. Every run is one seed of one algorithm on one problem,
// budgeted in cycles as the paper does; runs go in parallel over the cores, each on one
// thread, so the result of a run does not depend on --jobs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>

#include "apiary/app/result_json.hpp"
#include "apiary/app/runs.hpp"
#include "apiary/benchmark_functions.hpp"
#include "apiary/certificate.hpp"
#include "apiary/formation_problem.hpp"
#include "commands.hpp"
#include "reproduce.hpp"

namespace apiary::cli {
namespace {

using nlohmann::json;

// One problem of an experiment: a scenario file or a test function (D = 30).
struct ProblemSpec {
  std::string name;
  std::string scenario_file;  // empty: a test function
  std::string function;

  std::unique_ptr<Problem> Make() const {
    if (!scenario_file.empty())
      return std::make_unique<FormationProblem>(LoadScenarioFile(scenario_file));
    return std::make_unique<TestFunctionProblem>(ParseTestFunction(function), 30);
  }
};

// One algorithm with its settings.
struct Variant {
  std::string label;      // as tables and plots show it
  std::string optimizer;  // MakeOptimizer's name
  OptimizerSettings settings;
  std::string description;
};

struct Series {
  const ProblemSpec* problem;
  const Variant* variant;
  std::vector<RunResult> runs;
};

struct Experiment {
  std::string name;  // fig5, fig6-8, ...
  std::string title;
  std::vector<ProblemSpec> problems;
  std::vector<Variant> variants;
  int runs = 50;
  int cycles = 600;
  bool plan_of_best_mabc = true;  // write the best modified-ABC run's plan per scenario
  bool apiary_best_plan = false;  // and one plan by Apiary's `best` at the same evaluations
};

double Nan() { return std::numeric_limits<double>::quiet_NaN(); }

using app::Mean;
using app::Median;
using app::Std;

// Everything the plots need of a scenario besides the plan: targets, limits, bounds.
json ScenarioInfo(const Scenario& sc, const std::string& file) {
  json targets = json::array();
  for (const auto& u : sc.uavs)
    targets.push_back(
        {{"uav", u.id},
         {"offset_m", {u.target_offset_m[0], u.target_offset_m[1], u.target_offset_m[2]}}});
  return {{"name", sc.name},
          {"file", file},
          {"d_safe_m", sc.d_safe_m},
          {"d_comm_m", sc.d_comm_m},
          {"centre_uav", sc.uavs[sc.centre_index].id},
          {"targets", targets},
          {"bounds",
           {{"thrust_n", {sc.bounds.lower.thrust_n, sc.bounds.upper.thrust_n}},
            {"load_factor", {sc.bounds.lower.load_factor, sc.bounds.upper.load_factor}},
            {"roll_rad", {sc.bounds.lower.roll_rad, sc.bounds.upper.roll_rad}}}},
          {"dimension", sc.dimension()},
          {"substeps", sc.cptd.substeps}};
}

// The plan's objective re-evaluated with 8x the scenario's RK4 sub-steps: how much of its
// precision is the planner's integration grid (docs/results.md).
json FineCheck(const FormationProblem& problem, const Eigen::VectorXd& x) {
  const int substeps = 8 * problem.scenario().cptd.substeps;
  const Trajectory t = problem.Simulate(x, substeps);
  json j = app::ObjectiveToJson(t.objective);
  j["substeps"] = substeps;
  j["min_pair_distance_m"] = t.min_pair_distance_m;
  j["max_pair_distance_m"] = t.max_pair_distance_m;
  return j;
}

struct Summary {
  std::vector<double> mean_J, median_J, mean_evaluations;  // per cycle
  double final_mean = 0, final_std = 0, final_median = 0, final_min = 0, final_max = 0;
  int feasible = 0, reached = 0;  // J1 = J2 = 0 in the model; and error < 1 m
  double median_error_m = 0, min_error_m = 0, median_T_s = 0;
  // The same plans certified on the accuracy reference (apiary/certificate.hpp).
  double median_certified_error_m = 0, min_certified_error_m = 0;
  int certified = 0;  // passed: feasible on the reference, within the formation tolerance
  double evaluations = 0, wall_s = 0;
  std::size_t best_run = 0;  // index of the lowest final J (the lowest seed on a tie)
};

Summary Summarise(const Series& s, int cycles) {
  Summary out;
  const std::size_t n = s.runs.size();
  std::vector<std::vector<double>> J(n), ev(n);
  for (std::size_t k = 0; k < n; ++k) {
    app::PerCycle pc = app::BestPerCycle(s.runs[k], cycles);
    J[k] = std::move(pc.J);
    ev[k] = std::move(pc.evaluations);
  }
  for (int c = 0; c <= cycles; ++c) {
    std::vector<double> col, ecol;
    for (std::size_t k = 0; k < n; ++k) {
      if (std::isfinite(J[k][c])) col.push_back(J[k][c]);
      if (std::isfinite(ev[k][c])) ecol.push_back(ev[k][c]);
    }
    out.mean_J.push_back(col.size() == n ? Mean(col) : Nan());
    out.median_J.push_back(col.size() == n ? Median(col) : Nan());
    out.mean_evaluations.push_back(ecol.size() == n ? Mean(ecol) : Nan());
  }
  std::vector<double> fin, err, T, evals, wall;
  for (std::size_t k = 0; k < n; ++k) {
    const Objective& b = s.runs[k].best;
    fin.push_back(b.J);
    err.push_back(b.formation_error_m);
    T.push_back(b.T);
    evals.push_back(static_cast<double>(s.runs[k].evaluations));
    wall.push_back(s.runs[k].wall_s);
    out.feasible += b.feasible() ? 1 : 0;
    out.reached += b.feasible() && b.formation_error_m < 1.0 ? 1 : 0;
    if (b.J < s.runs[out.best_run].best.J) out.best_run = k;
  }
  out.final_mean = Mean(fin);
  out.final_std = Std(fin);
  out.final_median = Median(fin);
  out.final_min = *std::min_element(fin.begin(), fin.end());
  out.final_max = *std::max_element(fin.begin(), fin.end());
  out.median_error_m = Median(err);
  out.min_error_m = *std::min_element(err.begin(), err.end());
  if (!s.problem->scenario_file.empty()) {
    const Scenario sc = LoadScenarioFile(s.problem->scenario_file);
    std::vector<double> cerr;
    for (std::size_t k = 0; k < n; ++k) {
      const Certificate c = Certify(sc, s.runs[k].best_x);
      cerr.push_back(c.max_terminal_error_m);
      out.certified += c.passed() ? 1 : 0;
    }
    out.median_certified_error_m = Median(cerr);
    out.min_certified_error_m = *std::min_element(cerr.begin(), cerr.end());
  }
  out.median_T_s = Median(T);
  out.evaluations = Mean(evals);
  out.wall_s = Mean(wall);
  return out;
}

json SeriesToJson(const Series& s, const Summary& m, int cycles) {
  json runs = json::array();
  for (const RunResult& r : s.runs) {
    runs.push_back({{"seed", r.seed},
                    {"J", app::BestPerCycle(r, cycles).J},
                    {"final", app::ObjectiveToJson(r.best)},
                    {"evaluations", r.evaluations},
                    {"cycles", r.cycles},
                    {"wall_s", r.wall_s}});
  }
  return {{"problem", s.problem->name},
          {"algorithm", s.variant->label},
          {"optimizer", s.variant->optimizer},
          {"description", s.variant->description},
          {"mean_J", m.mean_J},
          {"median_J", m.median_J},
          {"mean_evaluations", m.mean_evaluations},
          {"summary",
           {{"final_mean_J", m.final_mean},
            {"final_std_J", m.final_std},
            {"final_median_J", m.final_median},
            {"final_min_J", m.final_min},
            {"final_max_J", m.final_max},
            {"feasible_runs", m.feasible},
            {"reached_runs", m.reached},
            {"runs", s.runs.size()},
            {"median_error_m", m.median_error_m},
            {"median_certified_error_m", m.median_certified_error_m},
            {"min_certified_error_m", m.min_certified_error_m},
            {"certified", m.certified},
            {"min_error_m", m.min_error_m},
            {"median_T_s", m.median_T_s},
            {"evaluations_per_run", m.evaluations},
            {"wall_s_per_run", m.wall_s},
            {"best_seed", s.runs[m.best_run].seed}}},
          {"runs", runs}};
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// The Markdown table of one problem's series.
// The first cycle at which the mean best J is at or below `level` (-1: never).
int CyclesTo(const Summary& m, double level) {
  for (std::size_t c = 0; c < m.mean_J.size(); ++c) {
    if (m.mean_J[c] <= level) return static_cast<int>(c);
  }
  return -1;
}

// The Markdown table of one problem's series. With a `mabc` series, a column says at
// which cycle each algorithm's mean first reaches the modified ABC's final mean (the
// paper's "in fewer cycles").
std::string Table(const Experiment& e, const std::vector<Series>& series,
                  const std::vector<Summary>& sums, const std::string& problem) {
  const int c1 = std::max(1, e.cycles / 6), c2 = std::max(1, e.cycles / 2);
  const Summary* mabc = nullptr;
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (series[i].problem->name == problem && series[i].variant->label == "mabc") mabc = &sums[i];
  }
  std::string t =
      "| algorithm | mean J @ " + std::to_string(c1) + " | mean J @ " + std::to_string(c2) +
      " | mean J @ " + std::to_string(e.cycles) +
      " (± std) | median J | best J | pairs inside [d_safe, d_comm] (J1 = J2 = 0; not a "
      "certificate) | median error (m) | "
      "best error (m) | median certified error (m) | best certified error (m) | "
      "certificate passed | evaluations / run | wall (s) / run |";
  t += mabc ? " first cycle with mean J <= mabc's final "
              "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n"
            : "\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t i = 0; i < series.size(); ++i) {
    if (series[i].problem->name != problem) continue;
    const Summary& m = sums[i];
    t += "| " + series[i].variant->label + " | " + Fmt("%.4g", m.mean_J[c1]) + " | " +
         Fmt("%.4g", m.mean_J[c2]) + " | " + Fmt("%.4g", m.final_mean) + " ± " +
         Fmt("%.2g", m.final_std) + " | " + Fmt("%.4g", m.final_median) + " | " +
         Fmt("%.4g", m.final_min) + " | ";
    if (series[i].problem->scenario_file.empty()) {
      t += "n/a | n/a | n/a | n/a | n/a | n/a | ";  // a test function: no formation
    } else {
      t += std::to_string(m.feasible) + " / " + std::to_string(series[i].runs.size()) + " | " +
           Fmt("%.4g", m.median_error_m) + " | " + Fmt("%.4g", m.min_error_m) + " | " +
           Fmt("%.4g", m.median_certified_error_m) + " | " + Fmt("%.4g", m.min_certified_error_m) +
           " | " + std::to_string(m.certified) + " / " + std::to_string(series[i].runs.size()) +
           " | ";
    }
    t += Fmt("%.0f", m.evaluations) + " | " + Fmt("%.2f", m.wall_s) + " |";
    if (mabc) {
      const int c = CyclesTo(m, mabc->final_mean);
      t += c < 0 ? std::string(" never |") : " " + std::to_string(c) + " |";
    }
    t += "\n";
  }
  return t;
}

void RunExperiment(const ReproduceArgs& args, const Experiment& e) {
  std::vector<Series> series;
  for (const auto& p : e.problems) {
    for (const auto& v : e.variants) series.push_back({&p, &v, std::vector<RunResult>(e.runs)});
  }
  const Budget budget = Budget::Cycles(e.cycles);
  const int total = static_cast<int>(series.size()) * e.runs;
  ParallelRuns(args, e.name, total, [&](int t) {
    Series& s = series[t / e.runs];
    const int k = t % e.runs;
    const std::uint64_t seed = args.seed + static_cast<std::uint64_t>(k);
    const auto problem = s.problem->Make();
    SerialEvaluator ev;  // parallel over runs, not within one
    auto opt = MakeOptimizer(s.variant->optimizer, s.variant->settings, *problem, seed);
    s.runs[k] = Minimize(*opt, *problem, ev, budget, seed);
    s.runs[k].optimizer = s.variant->label;
    return s.problem->name + " " + s.variant->label + " seed " + std::to_string(seed);
  });

  std::vector<Summary> sums;
  json jseries = json::array();
  for (const Series& s : series) {
    sums.push_back(Summarise(s, e.cycles));
    jseries.push_back(SeriesToJson(s, sums.back(), e.cycles));
  }

  // Plans: the best modified-ABC run per scenario (the paper's figures show one), and
  // optionally Apiary's `best` optimiser at the modified ABC's evaluation count.
  json plans = json::array(), scenarios = json::object();
  for (const auto& p : e.problems) {
    if (p.scenario_file.empty()) continue;
    const FormationProblem problem(LoadScenarioFile(p.scenario_file));
    scenarios[p.name] = ScenarioInfo(problem.scenario(), p.scenario_file);
    for (std::size_t i = 0; i < series.size(); ++i) {
      if (series[i].problem != &p || series[i].variant->optimizer != "mabc" || !e.plan_of_best_mabc)
        continue;
      const RunResult& r = series[i].runs[sums[i].best_run];
      const std::string file = e.name + "_plan_" + p.name + "_mabc.json";
      app::WriteJsonFile(args.out + "/" + file,
                         app::PlanToJson(problem, r, {p.scenario_file, budget, 1}));
      plans.push_back({{"scenario", p.name},
                       {"algorithm", "mabc"},
                       {"file", file},
                       {"seed", r.seed},
                       {"objective", app::ObjectiveToJson(r.best)},
                       {"objective_fine", FineCheck(problem, r.best_x)}});
      break;
    }
  }
  if (e.apiary_best_plan) {
    // One run of `best` per scenario, seed = the first seed, with as many evaluations as
    // the modified ABC spends in the experiment's cycles.
    std::vector<const ProblemSpec*> specs;
    for (const auto& p : e.problems) {
      if (!p.scenario_file.empty()) specs.push_back(&p);
    }
    std::vector<RunResult> best(specs.size());
    const Variant& v = e.variants.front();
    const long long evals = static_cast<long long>(e.cycles) *
                                (v.settings.abc.food_sources + v.settings.abc.onlookers) +
                            v.settings.abc.food_sources;
    ParallelRuns(args, e.name + " best", static_cast<int>(specs.size()), [&](int i) {
      const FormationProblem problem(LoadScenarioFile(specs[i]->scenario_file));
      SerialEvaluator ev;
      auto opt = MakeOptimizer("best", v.settings, problem, args.seed);
      best[i] = Minimize(*opt, problem, ev, Budget::Evaluations(evals), args.seed);
      return specs[i]->name + " best";
    });
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const FormationProblem problem(LoadScenarioFile(specs[i]->scenario_file));
      const std::string file = e.name + "_plan_" + specs[i]->name + "_best.json";
      app::WriteJsonFile(args.out + "/" + file,
                         app::PlanToJson(problem, best[i],
                                         {specs[i]->scenario_file, Budget::Evaluations(evals), 1}));
      plans.push_back({{"scenario", specs[i]->name},
                       {"algorithm", "best"},
                       {"file", file},
                       {"seed", best[i].seed},
                       {"objective", app::ObjectiveToJson(best[i].best)},
                       {"objective_fine", FineCheck(problem, best[i].best_x)},
                       {"evaluations", best[i].evaluations},
                       {"wall_s", best[i].wall_s}});
    }
  }

  // The tables.
  std::string md;
  std::printf("%s: %d runs (seeds %llu..%llu), %d cycles%s\n", e.title.c_str(), e.runs,
              static_cast<unsigned long long>(args.seed),
              static_cast<unsigned long long>(args.seed + e.runs - 1), e.cycles,
              args.quick ? " (--quick)" : "");
  for (const auto& p : e.problems) {
    const std::string t = Table(e, series, sums, p.name);
    md += "### " + p.name + "\n\n" + t + "\n";
    std::printf("\n%s\n%s", p.name.c_str(), t.c_str());
    // The paper's claim is a ratio of final means: print every algorithm's against mabc.
    const Summary* mabc = nullptr;
    for (std::size_t i = 0; i < series.size(); ++i) {
      if (series[i].problem == &p && series[i].variant->label == "mabc") mabc = &sums[i];
    }
    if (mabc && mabc->final_mean > 0) {  // a ratio means nothing for Schwefel's negative J
      std::string ratios;
      for (std::size_t i = 0; i < series.size(); ++i) {
        if (series[i].problem != &p || &sums[i] == mabc) continue;
        ratios += " " + series[i].variant->label + " " +
                  Fmt("%.3g", sums[i].final_mean / mabc->final_mean) + "x;";
      }
      if (!ratios.empty()) {
        std::printf("final mean J relative to mabc:%s\n", ratios.c_str());
        md += "final mean J relative to mabc:" + ratios + "\n\n";
      }
    }
  }
  for (const auto& pl : plans) {
    const std::string line =
        "plan " + pl["file"].get<std::string>() + ": " + pl["algorithm"].get<std::string>() +
        " seed " + std::to_string(pl["seed"].get<std::uint64_t>()) + ", J " +
        Fmt("%.6g", pl["objective"]["J"].get<double>()) + ", T " +
        Fmt("%.1f", pl["objective"]["T"].get<double>()) + " s, error " +
        Fmt("%.4g", pl["objective"]["formation_error_m"].get<double>()) + " m, pairs " +
        (pl["objective"]["feasible"].get<bool>() ? "inside" : "outside") +
        " [d_safe, d_comm]; at " + std::to_string(pl["objective_fine"]["substeps"].get<int>()) +
        " sub-steps: error " +
        Fmt("%.4g", pl["objective_fine"]["formation_error_m"].get<double>()) + " m, pairs " +
        (pl["objective_fine"]["feasible"].get<bool>() ? "inside" : "outside") +
        " (search model, not certified)";
    std::printf("%s\n", line.c_str());
    md += "- " + line + "\n";
  }

  json variants = json::array();
  for (const auto& v : e.variants)
    variants.push_back(
        {{"label", v.label}, {"optimizer", v.optimizer}, {"description", v.description}});
  app::WriteJsonFile(args.out + "/" + e.name + ".json", {{"experiment", e.name},
                                                         {"title", e.title},
                                                         {"quick", args.quick},
                                                         {"runs", e.runs},
                                                         {"cycles", e.cycles},
                                                         {"first_seed", args.seed},
                                                         {"preset", args.preset},
                                                         {"variants", variants},
                                                         {"scenarios", scenarios},
                                                         {"series", jseries},
                                                         {"plans", plans}});
  std::ofstream(args.out + "/" + e.name + "_table.md") << md;
  std::printf("wrote %s/%s.json and %s_table.md\n", args.out.c_str(), e.name.c_str(),
              e.name.c_str());
  Plot(args, e.name);
}

// The paper's parameters (the preset file, default config/optimizers/paper.yaml) with the
// GA's mutation horizon fitted to the run.
OptimizerSettings PaperSettings(const ReproduceArgs& args, int cycles) {
  OptimizerPreset p = LoadOptimizerPresetFile(args.preset);
  FitGaHorizon(p.settings, Budget::Cycles(cycles));
  return p.settings;
}

int Cycles(const ReproduceArgs& args) { return args.quick ? 20 : 600; }

std::vector<Variant> FiveAlgorithms(const OptimizerSettings& s) {
  return {{"pso", "pso", s, "PSO (Table 4)"},
          {"ga", "ga", s, "GA (Table 4)"},
          {"hpsoga", "hpsoga", s, "HPSOGA (Table 4)"},
          {"abc", "abc", s, "basic ABC"},
          {"mabc", "mabc", s, "the paper's modified ABC"}};
}

ProblemSpec Scenario(const std::string& name) {
  return {name, std::string(APIARY_CONFIG_DIR) + "/scenarios/" + name + ".yaml", ""};
}

Experiment Convergence(const ReproduceArgs& args, const std::string& name, const std::string& title,
                       const std::string& scenario) {
  Experiment e;
  e.name = name;
  e.title = title;
  e.cycles = Cycles(args);
  e.runs = args.RunsOr(50, 3);
  e.problems = {Scenario(scenario)};
  e.variants = FiveAlgorithms(PaperSettings(args, e.cycles));
  return e;
}

}  // namespace

void Fig5(const ReproduceArgs& args) {
  RunExperiment(args, Convergence(args, "fig5", "Figure 5: the V5, five algorithms", "paper_v5"));
}

void Fig9(const ReproduceArgs& args) {
  RunExperiment(args, Convergence(args, "fig9", "Figure 9: the 5-UAV line", "line5"));
}

void Fig10(const ReproduceArgs& args) {
  RunExperiment(args, Convergence(args, "fig10", "Figure 10: the 7-UAV triangle", "triangle7"));
}

void Fig6to8(const ReproduceArgs& args) {
  Experiment e;
  e.name = "fig6-8";
  e.title = "Figures 6-8: the modified ABC's best V5 plan, d_safe = 5 km and 5 m";
  e.cycles = Cycles(args);
  e.runs = args.RunsOr(50, 3);
  e.problems = {Scenario("paper_v5"), Scenario("paper_v5_dsafe5m")};
  e.variants = {{"mabc", "mabc", PaperSettings(args, e.cycles), "the paper's modified ABC"}};
  e.apiary_best_plan = true;
  RunExperiment(args, e);
}

void Ablations(const ReproduceArgs& args) {
  Experiment e;
  e.name = "ablations";
  e.title = "Ablations: batch-synchronous vs sequential ABC, the paper's MR range vs a wider one";
  e.cycles = Cycles(args);
  e.runs = args.RunsOr(20, 3);
  e.problems = {Scenario("paper_v5"), {"ackley30", "", "ackley"}, {"schwefel30", "", "schwefel"}};
  e.plan_of_best_mabc = false;
  OptimizerSettings s = PaperSettings(args, e.cycles);
  s.abc.batch_synchronous = true;     // the baseline, whatever the preset says
  const auto batches = [&s](int k) {  // k candidates per batch; 1: the textbook loop
    OptimizerSettings b = s;
    b.abc.batch_synchronous = false;
    b.abc.sequential_batch = k;
    return b;
  };
  OptimizerSettings wide = s;
  wide.abc.mr_max = 0.4;  // Akay & Karaboga's MR = 0.4 as the upper end; 1/D stays the lower
  e.variants = {
      {"mabc", "mabc", s, "modified ABC as the paper: batch-synchronous phases, MR in [1/D, 2/D]"},
      {"mabc-sequential", "mabc", batches(1), "modified ABC, the textbook sequential loop"},
      {"mabc-batch8", "mabc", batches(8), "modified ABC, phases in batches of 8"},
      {"mabc-batch32", "mabc", batches(32), "modified ABC, phases in batches of 32"},
      {"mabc-mr-wide", "mabc", wide, "modified ABC, MR in [1/D, 0.4]"},
      {"abc", "abc", s, "basic ABC, batch-synchronous"},
      {"abc-sequential", "abc", batches(1), "basic ABC, the textbook sequential loop"}};
  RunExperiment(args, e);
}

}  // namespace apiary::cli
