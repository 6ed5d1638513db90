// apiary-worker: evaluates the planner's candidate batches over DDS.
//
// Announces itself every 0.5 s on rt/apiary/workers/announce (with the job whose problem it
// holds), takes the problem from rt/apiary/eval/problem, evaluates the batches on its own
// topic rt/apiary/workers/<name>/batch with the core's evaluator, and replies on
// rt/apiary/eval/result. Malformed samples are rejected, counted and logged.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <memory>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary/evaluator.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "signals.hpp"

using namespace apiary;
using namespace apiary::dds;
using namespace std::chrono_literals;

int main(int argc, char** argv) {
  CLI::App app{"apiary-worker - evaluates candidate batches for apiary-planner over DDS"};
  // Default name: host and pid, so that workers in containers (all pid 1) stay distinct.
  char host[128] = {0};
  gethostname(host, sizeof host - 1);
  std::string name;
  for (const char* c = host; *c && name.size() < 40; ++c) {
    name += (std::isalnum(static_cast<unsigned char>(*c)) || *c == '-' || *c == '_') ? *c : '-';
  }
  name = (name.empty() ? "worker" : name) + "-" + std::to_string(getpid());
  int domain = 0, threads = 1;
  std::string network = "loopback", qos;
  app.add_option("--name", name, "Worker name (1-64 of [A-Za-z0-9_-]; default <host>-<pid>)");
  app.add_option("--domain", domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--network", network, "loopback or default")->capture_default_str();
  app.add_option("--qos", qos, "QoS profiles XML (default: config/dds/apiary_qos.xml)");
  app.add_option("--threads", threads, "Evaluation threads")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    if (!IsValidWorkerName(name)) {
      throw std::invalid_argument("--name = '" + name + "': must be 1-64 of [A-Za-z0-9_-]");
    }
    service::InstallStopHandlers();
    SampleQueue<msg::EvalProblem_> problems;  // listeners outlive the node's readers
    SampleQueue<msg::EvalBatch_> batches;
    Node node({domain, ParseNetwork(network), qos, name});
    node.Reader<msg::EvalProblem_PubSubType>(kProblemTopic, kProblemReader, &problems);
    node.Reader<msg::EvalBatch_PubSubType>(BatchTopic(name), kWorkReader, &batches);
    auto* announce = node.Writer<msg::WorkerAnnounce_PubSubType>(kAnnounceTopic, kWorkWriter);
    auto* results = node.Writer<msg::EvalResult_PubSubType>(kResultTopic, kWorkWriter);

    std::unique_ptr<FormationProblem> problem;
    std::uint32_t job_id = 0;
    std::unique_ptr<BatchEvaluator> evaluator;
    if (threads > 1)
      evaluator = std::make_unique<ThreadPoolEvaluator>(threads);
    else
      evaluator = std::make_unique<SerialEvaluator>();
    std::uint64_t evaluated = 0, rejected = 0;
    auto last_announce = std::chrono::steady_clock::now() - 1s;
    auto send_announce = [&](std::uint8_t state) {
      msg::WorkerAnnounce_ a;
      a.worker(name);
      a.pid(static_cast<std::uint32_t>(getpid()));
      a.threads(static_cast<std::uint32_t>(threads));
      a.job_id(job_id);
      a.evaluated(evaluated);
      a.rejected_samples(rejected);
      a.state(state);
      announce->write(&a);
      last_announce = std::chrono::steady_clock::now();
    };
    std::fprintf(stderr, "worker %s: ready on domain %d (%d thread%s)\n", name.c_str(), domain,
                 threads, threads == 1 ? "" : "s");
    std::vector<Objective> out;
    while (!service::StopRequested()) {
      while (auto p = problems.TryPop()) {
        try {
          problem = std::make_unique<FormationProblem>(FormationProblemFromMsg(*p));
          job_id = p->job_id();
          std::fprintf(stderr, "worker %s: holds job %u (%s, D = %d, %s kernel)\n", name.c_str(),
                       job_id, problem->name().c_str(), problem->dimension(),
                       KernelName(problem->kernel()).c_str());
          send_announce(0);
        } catch (const std::exception& e) {
          ++rejected;
          std::fprintf(stderr, "worker %s: rejected problem of job %u: %s\n", name.c_str(),
                       p->job_id(), e.what());
        }
      }
      if (std::chrono::steady_clock::now() - last_announce > 500ms) send_announce(0);
      auto b = batches.Pop(20ms);
      if (!b) continue;
      const std::string why =
          problem ? CheckBatch(*b, job_id, problem->dimension())
                  : "batch " + std::to_string(b->batch_id()) + ": no problem held yet";
      if (!why.empty()) {
        ++rejected;
        std::fprintf(stderr, "worker %s: rejected %s (%llu rejected so far)\n", name.c_str(),
                     why.c_str(), static_cast<unsigned long long>(rejected));
        continue;
      }
      const Eigen::Map<const CandidateBatch> X(b->candidates().data(), problem->dimension(),
                                               b->count());
      evaluator->Evaluate(*problem, X, out);
      evaluated += b->count();
      msg::EvalResult_ r;
      r.worker(name);
      r.job_id(b->job_id());
      r.batch_id(b->batch_id());
      r.first_index(b->first_index());
      FillResult(r, out);
      if (!results->write(&r))
        std::fprintf(stderr, "worker %s: could not write a result\n", name.c_str());
    }
    send_announce(1);
    std::fprintf(stderr, "worker %s: stopping (%llu evaluated, %llu rejected)\n", name.c_str(),
                 static_cast<unsigned long long>(evaluated),
                 static_cast<unsigned long long>(rejected));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-worker: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
