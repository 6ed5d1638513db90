// `apiary reproduce EXPERIMENT`: the paper's experiments (docs/results.md). This file holds
// the command, the shared machinery (parallel runs, the plotting step) and Table 2 (ABC vs
// modified ABC on Ackley and Generalized Schwefel 2.26, D = 30, best value at 100/300/500
// cycles, mean and std over the runs); the formation experiments are in
// reproduce_formation.cpp.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include <sys/wait.h>

#include "apiary/app/progress.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/app/runs.hpp"
#include "apiary/benchmark_functions.hpp"
#include "commands.hpp"
#include "reproduce.hpp"

namespace apiary::cli {

int ReproduceArgs::RunsOr(int paper_default, int quick_default) const {
  if (runs > 0) return quick ? std::min(runs, quick_default) : runs;
  return quick ? quick_default : paper_default;
}

void ParallelRuns(const ReproduceArgs& args, const std::string& label, int total,
                  const std::function<std::string(int)>& task) {
  app::ParallelRuns(total, args.jobs, label, args.progress, task);
}

namespace {

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void Plot(const ReproduceArgs& args, const std::string& experiment) {
  if (!args.plot) return;
  const char* env = std::getenv("APIARY_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  const std::string cmd = Quote(python) + " " + Quote(APIARY_SCRIPTS_DIR "/plot_reproduce.py") +
                          " " + Quote(experiment) + " " + Quote(args.out);
  std::fflush(stdout);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    const int code = rc > 0 && WIFEXITED(rc) ? WEXITSTATUS(rc) : rc;
    throw std::runtime_error("plotting " + experiment + " failed (exit " + std::to_string(code) +
                             "): " + cmd +
                             " (needs Debian's python3-matplotlib; scripts/setup.sh installs it; "
                             "--no-plot skips this step)");
  }
}

namespace {

// The paper's Table 2 (mean, std) at 100/300/500 cycles.
struct PaperRow {
  const char* function;
  const char* algorithm;
  double mean[3], sd[3];
};
const PaperRow kTable2[] = {
    {"ackley", "abc", {1.6262, 1.1151, 0.8964}, {0.2761, 0.6625, 0.6749}},
    {"ackley", "mabc", {1.3879, 0.8502, 0.6471}, {0.5508, 0.6448, 0.5075}},
    {"schwefel", "abc", {-118.3590, -9832.63, -10479.17}, {0.2761, 1143.32, 977.45}},
    {"schwefel", "mabc", {-157.3737, -11187.30, -11795.44}, {0.5508, 2899.20, 1809.46}},
};

// Mean over the runs of the best value at every cycle.
std::vector<double> MeanCurve(const std::vector<std::vector<double>>& runs) {
  std::vector<double> m(runs.front().size(), 0.0);
  for (const auto& r : runs) {
    for (std::size_t c = 0; c < m.size(); ++c) m[c] += r[c] / static_cast<double>(runs.size());
  }
  return m;
}

void Table2(const ReproduceArgs& a) {
  const int runs = a.RunsOr(100, 100);
  const int checkpoints[3] = {100, 300, 500};
  const int scale = a.quick ? 10 : 1;  // --quick: 10, 30, 50 cycles
  const int last = 500 / scale;
  OptimizerPreset preset = LoadOptimizerPresetFile(a.preset);
  struct Cell {
    std::string f, alg;
    std::vector<std::array<double, 3>> best;  // per run, at the checkpoints
    std::vector<std::vector<double>> curve;   // per run, best value at cycles 0..last
  };
  std::vector<Cell> cells;
  for (const char* f : {"ackley", "schwefel"}) {
    for (const char* alg : {"abc", "mabc"})
      cells.push_back({f, alg, std::vector<std::array<double, 3>>(runs),
                       std::vector<std::vector<double>>(runs)});
  }
  const int total = static_cast<int>(cells.size()) * runs;
  ParallelRuns(a, "table2", total, [&](int t) {
    Cell& c = cells[t / runs];
    const int k = t % runs;
    const TestFunctionProblem p(ParseTestFunction(c.f), 30);
    SerialEvaluator ev;
    const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(k);
    auto opt = MakeOptimizer(c.alg, preset.settings, p, seed);
    const RunResult r = Minimize(*opt, p, ev, Budget::Cycles(last), seed);
    c.curve[k] = app::BestPerCycle(r, last).J;
    for (int j = 0; j < 3; ++j) c.best[k][j] = c.curve[k][checkpoints[j] / scale];
    return c.f + " " + c.alg;
  });

  nlohmann::json rows = nlohmann::json::array();
  std::printf("Table 2 (D = 30, %d runs, seeds %llu..%llu%s): mean +- std of the best value\n",
              runs, static_cast<unsigned long long>(a.seed),
              static_cast<unsigned long long>(a.seed + runs - 1),
              a.quick ? ", --quick: 10, 30, 50 cycles" : "");
  char head[3][32];
  for (int j = 0; j < 3; ++j)
    std::snprintf(head[j], sizeof head[j], "%d cycles", checkpoints[j] / scale);
  std::printf("%-9s %-5s %28s %28s %28s\n", "function", "alg", head[0], head[1], head[2]);
  for (const Cell& c : cells) {
    double mean[3], sd[3];
    for (int j = 0; j < 3; ++j) {
      std::vector<double> at;
      for (const auto& b : c.best) at.push_back(b[j]);
      mean[j] = app::Mean(at);
      sd[j] = app::Std(at);
    }
    const PaperRow* paper = nullptr;
    for (const auto& pr : kTable2) {
      if (c.f == pr.function && c.alg == pr.algorithm) paper = &pr;
    }
    std::printf("%-9s %-5s", c.f.c_str(), c.alg.c_str());
    for (int j = 0; j < 3; ++j) std::printf(" %13.6g +- %-11.4g", mean[j], sd[j]);
    std::printf("\n%-9s %-5s", "  paper", "");
    for (int j = 0; j < 3; ++j) std::printf(" %13.6g +- %-11.4g", paper->mean[j], paper->sd[j]);
    std::printf("\n");
    nlohmann::json per_run = nlohmann::json::array();
    for (const auto& b : c.best) per_run.push_back({b[0], b[1], b[2]});
    rows.push_back(
        {{"function", c.f},
         {"algorithm", c.alg},
         {"cycles", {checkpoints[0] / scale, checkpoints[1] / scale, checkpoints[2] / scale}},
         {"mean", {mean[0], mean[1], mean[2]}},
         {"std", {sd[0], sd[1], sd[2]}},
         {"paper_mean", {paper->mean[0], paper->mean[1], paper->mean[2]}},
         {"paper_std", {paper->sd[0], paper->sd[1], paper->sd[2]}},
         {"mean_curve", MeanCurve(c.curve)},
         {"runs", per_run}});
  }
  app::WriteJsonFile(a.out + "/table2.json", {{"experiment", "table2"},
                                              {"dimension", 30},
                                              {"rows", rows},
                                              {"quick", a.quick},
                                              {"first_seed", a.seed},
                                              {"preset", a.preset}});
  std::printf("wrote %s/table2.json\n", a.out.c_str());
  Plot(a, "table2");
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  auto* cmd = app.add_subcommand(
      "reproduce",
      "Reproduce one of the paper's experiments: raw numbers (JSON), a table, PNG figures");
  const std::vector<std::string> experiments{"table2", "fig5",      "fig6-8", "fig9",
                                             "fig10",  "ablations", "all"};
  cmd->add_option("experiment", args->experiment,
                  "table2, fig5, fig6-8, fig9, fig10, ablations, or all (docs/results.md)")
      ->required()
      ->check(CLI::IsMember(experiments));
  cmd->add_option("--runs", args->runs,
                  "Independent runs (default: the paper's: 100 for table2, 50 for the figures; "
                  "20 for the ablations)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", args->seed, "First seed; run k uses seed + k")->capture_default_str();
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_option("--preset", args->preset, "Optimiser parameters (every algorithm's)")
      ->check(CLI::ExistingFile)
      ->default_str("config/optimizers/paper.yaml (shipped)");
  cmd->add_flag("--quick", args->quick,
                "CI scale: table2 at a tenth of its cycles (100 runs), the others 3 runs of 20 "
                "cycles; --runs can only lower these");
  cmd->add_flag_callback(
      "--no-plot", [args] { args->plot = false; }, "Write the numbers only, skip the PNG figures");
  cmd->add_option("--jobs", args->jobs, "Runs in parallel (0: one per core)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--progress", args->progress, "auto, always, never")
      ->check(CLI::IsMember({"auto", "always", "never"}))
      ->capture_default_str();
  cmd->callback([args] {
    const std::string& e = args->experiment;
    const bool all = e == "all";
    app::MakeDirectories(args->out, "--out");  // before any run: a bad --out fails at once
    if (all || e == "table2") Table2(*args);
    if (all || e == "fig5") Fig5(*args);
    if (all || e == "fig6-8") Fig6to8(*args);
    if (all || e == "fig9") Fig9(*args);
    if (all || e == "fig10") Fig10(*args);
    if (all || e == "ablations") Ablations(*args);
  });
}

}  // namespace apiary::cli
