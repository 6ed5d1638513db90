// apiary-farm-bench: evaluation throughput of the DDS worker farm against the in-process
// thread pool on the same problem and batches, and the farm's dispatch overhead.
// Starts its own workers (loopback, a domain of its own) and stops them at the end.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <new>
#include <thread>

#include "apiary/app/bench_support.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/check.hpp"
#include "apiary/config.hpp"
#include "apiary/dds/farm_evaluator.hpp"
#include "apiary/process/child_process.hpp"
#include "apiary/process/parse_command_line.hpp"

using namespace apiary;
using namespace apiary::dds;

namespace {

double TimeBatches(BatchEvaluator& ev, const Problem& p, const CandidateBatch& X, int batches) {
  std::vector<Objective> out;
  ev.Evaluate(p, X, out);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  for (int b = 0; b < batches; ++b) ev.Evaluate(p, X, out);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// `batches` batches of X with `inflight` of them submitted at a time (Submit / WaitAny), as
// the plan's side-by-side starts drive the evaluator.
double TimeInflight(BatchEvaluator& ev, const Problem& p, const CandidateBatch& X, int batches,
                    int inflight) {
  std::vector<Objective> out;
  ev.Evaluate(p, X, out);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  int sent = 0, done = 0;
  for (; sent < std::min(inflight, batches); ++sent) ev.Submit(p, X);
  while (done < batches) {
    ev.WaitAny(out);
    ++done;
    if (sent < batches) {
      ev.Submit(p, X);
      ++sent;
    }
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

// The round trip of `n` one-at-a-time batches of `m` candidates, in microseconds: median and
// p99 of the whole, and the median of each step (ChunkTiming).
// The medians of each step of the chunks in `log`, and the round trip's p99, in
// microseconds; printed as one row.
nlohmann::json Summarise(const std::vector<ChunkTiming>& log, const std::string& label) {
  auto us = [&](auto field) {
    std::vector<double> v;
    for (const ChunkTiming& t : log) v.push_back(1e-3 * static_cast<double>(field(t)));
    return v;
  };
  const auto rt = us([](const ChunkTiming& t) { return t.round_trip; });
  nlohmann::json j = {
      {"label", label},
      {"chunks", log.size()},
      {"round_trip_us_median", Quantile(rt, 0.5)},
      {"round_trip_us_p99", Quantile(rt, 0.99)},
      {"serialise_us_median", Quantile(us([](const ChunkTiming& t) { return t.serialise; }), 0.5)},
      {"transport_us_median",
       Quantile(us([](const ChunkTiming& t) { return t.transport(); }), 0.5)},
      {"worker_queue_us_median",
       Quantile(us([](const ChunkTiming& t) { return t.worker_queue; }), 0.5)},
      {"evaluation_us_median",
       Quantile(us([](const ChunkTiming& t) { return t.evaluation; }), 0.5)},
      {"reply_us_median", Quantile(us([](const ChunkTiming& t) { return t.reply; }), 0.5)},
      {"wake_us_median", Quantile(us([](const ChunkTiming& t) { return t.wake; }), 0.5)},
  };
  std::printf("%-28s %8.0f %8.0f %10.1f %10.1f %8.1f %8.1f %8.1f %8.1f\n", label.c_str(),
              j["round_trip_us_median"].get<double>(), j["round_trip_us_p99"].get<double>(),
              j["serialise_us_median"].get<double>(), j["transport_us_median"].get<double>(),
              j["worker_queue_us_median"].get<double>(), j["evaluation_us_median"].get<double>(),
              j["reply_us_median"].get<double>(), j["wake_us_median"].get<double>());
  return j;
}

// The round trip of `n` one-at-a-time batches of `m` candidates.
nlohmann::json RoundTrip(FarmEvaluator& farm, const Problem& p, const CandidateBatch& X, int m,
                         int n) {
  std::vector<ChunkTiming> log;
  const CandidateBatch part = X.leftCols(m);
  std::vector<Objective> out;
  for (int k = 0; k < 20; ++k) farm.Evaluate(p, part, out);  // warm-up
  farm.set_timing_log(&log);
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) farm.Evaluate(p, part, out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  farm.set_timing_log(nullptr);
  nlohmann::json j = Summarise(log, std::to_string(m) + " alone");
  j["candidates"] = m;
  j["call_us_mean"] = 1e6 * wall / n;
  std::printf("%-28s %8.0f (mean wall per call)\n", "", 1e6 * wall / n);
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"apiary-farm-bench - DDS worker farm vs in-process thread pool"};
  std::string scenario = APIARY_CONFIG_DIR "/scenarios/paper_v5.yaml", json, kernel = "auto";
  int domain = 43, batches = 30, batch = 900, chunk = 500, inflight = 4, narrow = 16,
      round_trips = 500, chunks_per_worker = 2;
  app.add_option("--scenario", scenario, "Scenario YAML of the timed problem")
      ->check(CLI::ExistingFile)
      ->default_str("config/scenarios/paper_v5.yaml (shipped)");
  app.add_option("--domain", domain, "DDS domain id of the benchmark's workers and farm")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--batches", batches, "Timed batches per configuration")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--batch", batch, "Candidates per batch (900: one ABC cycle)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--chunk-size", chunk, "At most this many candidates per DDS sample")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--inflight", inflight,
                 "Narrow batches submitted together (the plan's side-by-side starts)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--narrow", narrow, "Candidates per narrow batch (16: CMA-ES's lambda on the V5)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--round-trips", round_trips, "Timed one-at-a-time batches per round-trip row")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--chunks-per-worker", chunks_per_worker,
                 "Chunks per ready worker of each batch (the farm's default: 2)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--kernel", kernel, "Evaluation kernel (auto, scalar, sse2, avx2, avx512)")
      ->check(CLI::IsMember(KernelChoices()))
      ->capture_default_str();
  app.add_option("--json", json, "Also write the figures as JSON");
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-farm-bench"))
    return *code;
  try {
    const Scenario sc = LoadScenarioFile(scenario);
    const FormationProblem problem(sc, ParseKernel(kernel));
    std::printf("%s (D = %d), %s kernel: %d batches of %d; %d x %d together\n", sc.name.c_str(),
                problem.dimension(), KernelName(problem.kernel()).c_str(), batches, batch, inflight,
                narrow);
    const CandidateBatch X = app::NearTrim(problem, std::max(batch, narrow), 11);
    const CandidateBatch wide = X.leftCols(batch), small = X.leftCols(narrow);
    const int narrow_batches = std::max(inflight, batches * batch / narrow);
    nlohmann::json rows = nlohmann::json::array();
    std::printf("%-40s %12s %14s\n", "evaluator", "evals/s", "ms/batch");
    auto row = [&](const std::string& name, double wall, int n, int m) {
      const double evals = static_cast<double>(n) * m;
      std::printf("%-40s %12.0f %14.3f\n", name.c_str(), evals / wall, 1e3 * wall / n);
      rows.push_back(
          {{"evaluator", name}, {"evals_per_s", evals / wall}, {"ms_per_batch", 1e3 * wall / n}});
      return evals / wall;
    };
    const std::string narrow_name =
        std::to_string(inflight) + " x " + std::to_string(narrow) + " together";
    SerialEvaluator serial;
    ThreadPoolEvaluator pool(2);
    row("in-process, 1 thread", TimeBatches(serial, problem, wide, batches), batches, batch);
    const double pool2 =
        row("in-process, 2 threads", TimeBatches(pool, problem, wide, batches), batches, batch);
    const double pool2_narrow =
        row("in-process, 2 threads, " + narrow_name,
            TimeInflight(pool, problem, small, narrow_batches, inflight), narrow_batches, narrow);

    // Starts `workers` worker processes on this domain, runs fn on a farm over them, stops them.
    std::uint32_t job = 100;
    auto with_farm = [&](int workers, int per_worker, bool helps, const auto& fn) {
      Node node({domain, Network::kLoopback, "", "farm-bench", ""});
      FarmOptions fo;
      fo.fallback = FarmOptions::Fallback::kWait;
      fo.chunk_size = chunk;
      fo.chunks_per_worker = per_worker;
      fo.planner_helps = helps;
      FarmEvaluator farm(node, fo);
      std::vector<std::unique_ptr<service::ChildProcess>> procs;
      const std::string bin = service::ExecutableDir();
      for (int w = 1; w <= workers; ++w) {
        procs.push_back(std::make_unique<service::ChildProcess>(
            "worker",
            std::vector<std::string>{bin + "/apiary-worker", "--name", "bench" + std::to_string(w),
                                     "--domain", std::to_string(domain)},
            "/dev/null"));
      }
      farm.SetProblem(problem, ++job);
      if (farm.WaitForWorkers(workers, std::chrono::seconds(20)) < workers)
        throw DdsError("workers did not come up");
      fn(farm);
      for (auto& p : procs) p->Stop();
    };
    double farm2 = 0, farm2_narrow = 0, helped2 = 0, helped2_narrow = 0;
    for (int workers : {1, 2}) {
      with_farm(workers, chunks_per_worker, false, [&](FarmEvaluator& farm) {
        const std::string name =
            "DDS farm, " + std::to_string(workers) + " worker" + (workers == 1 ? "" : "s");
        const double r = row(name, TimeBatches(farm, problem, wide, batches), batches, batch);
        const double rn = row(name + ", " + narrow_name,
                              TimeInflight(farm, problem, small, narrow_batches, inflight),
                              narrow_batches, narrow);
        if (workers == 2) {
          farm2 = r;
          farm2_narrow = rn;
        }
      });
    }
    // The same with the planner taking chunks while it waits (FarmOptions::planner_helps,
    // apiary-planner --planner-helps).
    with_farm(2, chunks_per_worker, true, [&](FarmEvaluator& farm) {
      helped2 = row("DDS farm, 2 workers + the planner", TimeBatches(farm, problem, wide, batches),
                    batches, batch);
      helped2_narrow =
          row("DDS farm, 2 workers + the planner, " + narrow_name,
              TimeInflight(farm, problem, small, narrow_batches, inflight), narrow_batches, narrow);
      const auto& st = farm.stats();
      std::printf("  (the planner evaluated %llu of %llu chunks)\n",
                  static_cast<unsigned long long>(st.chunks_helped),
                  static_cast<unsigned long long>(st.chunks_helped + st.chunks_sent));
    });
    std::printf(
        "\n2 DDS workers / 2 in-process threads: %.1f%% (%d-candidate batches), %.1f%% (%s)\n",
        100 * farm2 / pool2, batch, 100 * farm2_narrow / pool2_narrow, narrow_name.c_str());
    std::printf("2 DDS workers + the planner / 2 in-process threads: %.1f%% (%d), %.1f%% (%s)\n",
                100 * helped2 / pool2, batch, 100 * helped2_narrow / pool2_narrow,
                narrow_name.c_str());

    // The round trip of one batch at a time, as one chunk to one worker: its fixed cost.
    nlohmann::json trips = nlohmann::json::array();
    std::printf("\nround trip of one batch (1 worker, one chunk), us: median over %d\n",
                round_trips);
    std::printf("%-28s %8s %8s %10s %10s %8s %8s %8s %8s\n", "candidates", "median", "p99",
                "serialise", "transport", "queue", "eval", "reply", "wake");
    with_farm(1, 1, false, [&](FarmEvaluator& farm) {
      for (int m : {1, narrow, inflight * narrow})
        trips.push_back(RoundTrip(farm, problem, X, m, round_trips));
    });
    // The plan's rounds: `inflight` batches submitted together, one chunk per worker.
    for (int workers : {1, 2}) {
      with_farm(workers, 1, false, [&](FarmEvaluator& farm) {
        std::vector<ChunkTiming> log;
        farm.set_timing_log(&log);
        TimeInflight(farm, problem, small, round_trips, inflight);
        farm.set_timing_log(nullptr);
        trips.push_back(Summarise(log, narrow_name + ", " + std::to_string(workers) + "w"));
      });
    }
    if (!json.empty()) {
      app::WriteJsonFile(json, {{"scenario", sc.name},
                                {"dimension", problem.dimension()},
                                {"kernel", KernelName(problem.kernel())},
                                {"rows", rows},
                                {"farm2_over_pool2", farm2 / pool2},
                                {"farm2_over_pool2_inflight", farm2_narrow / pool2_narrow},
                                {"farm2_helped_over_pool2", helped2 / pool2},
                                {"farm2_helped_over_pool2_inflight", helped2_narrow / pool2_narrow},
                                {"round_trips", trips}});
    }
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "apiary-farm-bench: error: %s\n", apiary::kOutOfMemory);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-farm-bench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
