// apiary-inject (test helper): publishes malformed samples into a running swarm for a
// bounded time: NaN states on a UAV's state topic, a batch of the wrong size on a worker's
// batch topic, and results for an unknown job on the result topic.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <thread>

#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"

using namespace apiary::dds;
namespace msg = apiary_msgs::msg::dds_;

int main(int argc, char** argv) {
  CLI::App app{"apiary-inject - publishes malformed samples (for tests)"};
  int domain = 0, uav = 2;
  double seconds = 3, rate_hz = 50;
  std::string worker = "worker1";
  app.add_option("--domain", domain)->check(CLI::Range(0, 232));
  app.add_option("--uav", uav, "UAV whose state topic gets NaN states");
  app.add_option("--worker", worker, "Worker whose batch topic gets a wrong-size batch");
  app.add_option("--seconds", seconds)->check(CLI::Range(0.1, 600.0));
  app.add_option("--rate-hz", rate_hz)->check(CLI::Range(1.0, 1000.0));
  CLI11_PARSE(app, argc, argv);
  try {
    // The batch carries the current job's id (learnt from the problem topic), so that the
    // worker rejects it for its size, not for its job.
    SampleQueue<msg::EvalProblem_> problems;
    Node node({domain, Network::kLoopback, "", "injector"});
    node.Reader<msg::EvalProblem_PubSubType>(kProblemTopic, kProblemReader, &problems);
    std::uint32_t job = 1;
    auto* states = node.Writer<msg::UavState_PubSubType>(StateTopic(uav), kStateWriter);
    auto* batches = node.Writer<msg::EvalBatch_PubSubType>(BatchTopic(worker), kWorkWriter);
    auto* results = node.Writer<msg::EvalResult_PubSubType>(kResultTopic, kWorkWriter);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    long sent = 0;
    for (std::uint64_t k = 1; std::chrono::steady_clock::now() < end; ++k) {
      msg::UavState_ s;
      s.uav_id(static_cast<std::uint32_t>(uav));
      s.seq(k);
      s.x_m(std::numeric_limits<double>::quiet_NaN());
      s.v_mps(200);
      states->write(&s);
      while (auto p = problems.TryPop()) job = p->job_id();
      msg::EvalBatch_ b;
      b.job_id(job);
      b.batch_id(1000000 + k);
      b.count(2);
      b.dimension(76);
      b.candidates().assign(75, 1.0);  // should be 2 x 76
      batches->write(&b);
      msg::EvalResult_ r;
      r.worker("intruder");
      r.job_id(999999);
      r.batch_id(k);
      r.count(1);
      for (auto* v : {&r.j(), &r.j1(), &r.j2(), &r.j3(), &r.t_s(), &r.time_in_model_s(),
                      &r.formation_error_m()}) {
        v->push_back(0.0);
      }
      r.in_model().push_back(1);
      results->write(&r);
      sent += 3;
      std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / rate_hz));
    }
    std::printf("inject: sent %ld malformed samples\n", sent);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-inject: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
