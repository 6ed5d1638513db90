// apiary-farm-bench: evaluation throughput of the DDS worker farm against the in-process
// thread pool on the same problem and batches, and the farm's dispatch overhead.
// Starts its own workers (loopback, a domain of its own) and stops them at the end.
#include <CLI/CLI.hpp>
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"apiary-farm-bench - DDS worker farm vs in-process thread pool"};
  std::string scenario = APIARY_CONFIG_DIR "/scenarios/paper_v5.yaml", json, kernel = "auto";
  int domain = 43, batches = 30, batch = 900, chunk = 500;
  app.add_option("--scenario", scenario)->check(CLI::ExistingFile)->capture_default_str();
  app.add_option("--domain", domain)->check(CLI::Range(0, 232))->capture_default_str();
  app.add_option("--batches", batches, "Timed batches per configuration")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--batch", batch, "Candidates per batch (900: one ABC cycle)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--chunk-size", chunk, "At most this many candidates per DDS sample")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--kernel", kernel, "Evaluation kernel (auto, scalar, sse2, avx2, avx512)")
      ->check(CLI::IsMember(KernelChoices()))
      ->capture_default_str();
  app.add_option("--json", json, "Also write the figures as JSON");
  CLI11_PARSE(app, argc, argv);
  try {
    const Scenario sc = LoadScenarioFile(scenario);
    const FormationProblem problem(sc, ParseKernel(kernel));
    std::printf("%s, %s kernel, %d batches of %d\n", sc.name.c_str(),
                KernelName(problem.kernel()).c_str(), batches, batch);
    const CandidateBatch X = app::NearTrim(problem, batch, 11);
    const double evals = static_cast<double>(batch) * batches;
    nlohmann::json rows = nlohmann::json::array();
    std::printf("%-26s %12s %14s\n", "evaluator", "evals/s", "ms/batch");
    auto row = [&](const std::string& name, double wall) {
      std::printf("%-26s %12.0f %14.2f\n", name.c_str(), evals / wall, 1e3 * wall / batches);
      rows.push_back({{"evaluator", name},
                      {"evals_per_s", evals / wall},
                      {"ms_per_batch", 1e3 * wall / batches}});
      return evals / wall;
    };
    SerialEvaluator serial;
    ThreadPoolEvaluator pool(2);
    row("in-process, 1 thread", TimeBatches(serial, problem, X, batches));
    const double pool2 = row("in-process, 2 threads", TimeBatches(pool, problem, X, batches));
    double farm2 = 0, overhead_ms = 0, latency_ms = 0;
    for (int workers : {1, 2}) {
      Node node({domain, Network::kLoopback, "", "farm-bench", ""});
      FarmOptions fo;
      fo.fallback = FarmOptions::Fallback::kWait;
      fo.chunk_size = chunk;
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
      farm.SetProblem(problem, 100 + static_cast<std::uint32_t>(workers));
      if (farm.WaitForWorkers(workers, std::chrono::seconds(20)) < workers)
        throw DdsError("workers did not come up");
      const double wall = TimeBatches(farm, problem, X, batches);
      const double r =
          row("DDS farm, " + std::to_string(workers) + " worker" + (workers == 1 ? "" : "s"), wall);
      if (workers == 2) {
        farm2 = r;
        // Round trip of a one-candidate batch: the fixed cost of one dispatch.
        const CandidateBatch one = X.leftCols(1);
        const int n = 200;
        const double w1 = TimeBatches(farm, problem, one, n);
        latency_ms = 1e3 * w1 / n;
        overhead_ms = 1e3 * wall / batches - 1e3 * (evals / pool2) / batches;
      }
      for (auto& p : procs) p->Stop();
    }
    std::printf("\n2 DDS workers reach %.1f%% of the 2-thread in-process throughput\n",
                100 * farm2 / pool2);
    std::printf(
        "dispatch overhead: %.2f ms per %d-candidate batch (farm minus pool), %.3f ms round trip "
        "for a 1-candidate batch\n",
        overhead_ms, batch, latency_ms);
    if (!json.empty()) {
      app::WriteJsonFile(json, {{"rows", rows},
                                {"farm2_over_pool2", farm2 / pool2},
                                {"overhead_ms_per_batch", overhead_ms},
                                {"round_trip_ms", latency_ms}});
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
