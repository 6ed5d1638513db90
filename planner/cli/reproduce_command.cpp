// `apiary reproduce EXPERIMENT`: the paper's experiments. So far: table2 (ABC vs modified
// ABC on Ackley and Generalized Schwefel 2.26, D = 30, best value at 100/300/500 cycles,
// mean and std over the runs). Runs go in parallel over the cores.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "apiary/app/progress.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/benchmark_functions.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

struct ReproduceArgs {
  std::string experiment;
  int runs = 100;
  std::uint64_t seed = 1;
  std::string out = "out/reproduce";
  bool quick = false;
  int jobs = 0;
  std::string progress = "auto";
};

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

void Table2(const ReproduceArgs& a) {
  const int runs = a.quick ? std::min(a.runs, 4) : a.runs;
  const int checkpoints[3] = {100, 300, 500};
  const int last = a.quick ? 50 : 500;  // --quick: 50 cycles, checkpoints scaled by 1/10
  const int scale = a.quick ? 10 : 1;
  OptimizerPreset preset = DefaultPreset();
  struct Cell {
    std::string f, alg;
    std::vector<std::array<double, 3>> best;  // per run, at the checkpoints
  };
  std::vector<Cell> cells;
  for (const char* f : {"ackley", "schwefel"}) {
    for (const char* alg : {"abc", "mabc"})
      cells.push_back({f, alg, std::vector<std::array<double, 3>>(runs)});
  }
  std::atomic<int> next{0}, done{0};
  std::mutex mutex;
  const int total = static_cast<int>(cells.size()) * runs;
  app::ProgressBar bar("table2", total, a.progress);
  auto work = [&] {
    for (int t = next++; t < total; t = next++) {
      Cell& c = cells[t / runs];
      const int k = t % runs;
      const TestFunctionProblem p(ParseTestFunction(c.f), 30);
      SerialEvaluator ev;
      const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(k);
      auto opt = MakeOptimizer(c.alg, preset.settings, p, seed);
      const RunResult r = Minimize(*opt, p, ev, Budget::Cycles(last), seed);
      for (int j = 0; j < 3; ++j) {
        const int at = checkpoints[j] / scale;
        for (const TracePoint& tp : r.trace) {
          if (tp.cycle <= at) c.best[k][j] = tp.best.J;
        }
      }
      std::lock_guard<std::mutex> lock(mutex);
      bar.Update(++done, c.f + " " + c.alg);
    }
  };
  const int workers =
      a.jobs > 0 ? a.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  bar.Finish();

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
    double mean[3] = {0, 0, 0}, sd[3] = {0, 0, 0};
    for (int j = 0; j < 3; ++j) {
      for (const auto& b : c.best) mean[j] += b[j] / runs;
      for (const auto& b : c.best) sd[j] += (b[j] - mean[j]) * (b[j] - mean[j]);
      sd[j] = runs > 1 ? std::sqrt(sd[j] / (runs - 1)) : 0;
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
         {"runs", per_run}});
  }
  std::system(("mkdir -p '" + a.out + "'").c_str());
  app::WriteJsonFile(a.out + "/table2.json", {{"experiment", "table2"},
                                              {"dimension", 30},
                                              {"rows", rows},
                                              {"quick", a.quick},
                                              {"first_seed", a.seed}});
  std::printf("wrote %s/table2.json\n", a.out.c_str());
}

}  // namespace

void AddReproduceCommand(CLI::App& app) {
  auto args = std::make_shared<ReproduceArgs>();
  auto* cmd =
      app.add_subcommand("reproduce", "Reproduce one of the paper's experiments (so far: table2)");
  cmd->add_option("experiment", args->experiment, "Experiment: table2")
      ->required()
      ->check(CLI::IsMember({"table2"}));
  cmd->add_option("--runs", args->runs, "Independent runs")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "First seed")->capture_default_str();
  cmd->add_option("--out", args->out, "Output directory")->capture_default_str();
  cmd->add_flag("--quick", args->quick, "CI scale: at most 4 runs, a tenth of the cycles");
  cmd->add_option("--jobs", args->jobs, "Runs in parallel (0: one per core)")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--progress", args->progress, "auto, always, never")->capture_default_str();
  cmd->callback([args] {
    if (args->experiment == "table2") Table2(*args);
  });
}

}  // namespace apiary::cli
