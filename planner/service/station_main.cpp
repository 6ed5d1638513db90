// apiary-station: a minimal ground station. `watch` prints the planner's status and every
// agent's reports; `request` sends a formation request and waits for the planner's answer.
// Both use only the public topics and types (docs/dds.md), as any DDS tool could.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "signals.hpp"

using namespace apiary::dds;
using namespace std::chrono_literals;

namespace {

const char* PhaseName(std::uint8_t p) {
  switch (p) {
    case kIdle:
      return "idle";
    case kWaitingForStates:
      return "waiting-for-states";
    case kOptimising:
      return "optimising";
    case kDone:
      return "done";
    case kFailed:
      return "failed";
  }
  return "?";
}

void PrintStatus(const msg::PlannerStatus_& s) {
  std::printf(
      "status job %u %s: cycle %u, %llu evaluations (%.0f/s), %u workers, J %.6g (J1 %.4g J2 %.4g "
      "J3 %.4g) T %.2f s, error %.1f m, rejected %llu%s%s\n",
      s.job_id(), PhaseName(s.phase()), s.cycle(), static_cast<unsigned long long>(s.evaluations()),
      s.evaluations_per_s(), s.workers(), s.best_j(), s.best_j1(), s.best_j2(), s.best_j3(),
      s.best_t_s(), s.formation_error_m(), static_cast<unsigned long long>(s.rejected_samples()),
      s.message().empty() ? "" : ": ", s.message().c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"apiary-station - watch the swarm or send a formation request"};
  app.require_subcommand(1);
  int domain = 0;
  std::string network = "loopback", qos;
  app.add_option("--domain", domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--network", network, "loopback or default")->capture_default_str();
  app.add_option("--qos", qos, "QoS profiles XML");

  auto* watch = app.add_subcommand("watch", "Print planner status and agent reports");
  std::vector<int> uavs{1, 2, 3, 4, 5};
  double seconds = 0;
  watch->add_option("--uavs", uavs, "UAV ids whose reports to print")->capture_default_str();
  watch->add_option("--seconds", seconds, "Stop after this long (0: until interrupted)")
      ->capture_default_str();

  auto* request =
      app.add_subcommand("request", "Send a formation request; wait for the planner's answer");
  msg::FormationRequest_ req;
  std::vector<double> offsets;
  double d_safe = 0, d_comm = 0, timeout = 600;
  std::string optimizer;
  unsigned long long evals = 0, seed = 0;
  unsigned request_id = 1;
  request->add_option("--id", request_id, "Request id")->capture_default_str();
  request->add_option("--target", offsets, "Target offsets, 3 per UAV in scenario order (m)");
  request->add_option("--d-safe-m", d_safe, "Safety distance (m; 0: the scenario's)");
  request->add_option("--d-comm-m", d_comm, "Communication range (m; 0: the scenario's)");
  request->add_option("--optimizer", optimizer, "Optimiser (empty: the planner's)");
  request->add_option("--evals", evals, "Evaluation budget (0: the planner's)");
  request->add_option("--seed", seed, "Seed (0: the planner's)");
  request->add_option("--timeout-s", timeout, "Give up after this long")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    apiary::service::InstallStopHandlers();
    SampleQueue<msg::PlannerStatus_> status;
    std::map<int, std::unique_ptr<SampleQueue<msg::AgentReport_>>> reports;
    Node node({domain, ParseNetwork(network), qos, "station"});
    node.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &status);
    if (*watch) {
      for (int id : uavs) {
        reports[id] = std::make_unique<SampleQueue<msg::AgentReport_>>();
        node.Reader<msg::AgentReport_PubSubType>(ReportTopic(id), kReportReader, reports[id].get());
      }
      const auto t0 = std::chrono::steady_clock::now();
      while (!apiary::service::StopRequested() &&
             (seconds <= 0 ||
              std::chrono::steady_clock::now() - t0 < std::chrono::duration<double>(seconds))) {
        while (auto s = status.TryPop()) PrintStatus(*s);
        for (auto& [id, q] : reports) {
          while (auto r = q->TryPop()) {
            std::printf(
                "report UAV %u plan %u t %.2f s kind %u other %u distance %.1f m error %.1f m "
                "breaches %u %s\n",
                r->uav_id(), r->plan_id(), r->sim_time_s(), r->kind(), r->other_uav_id(),
                r->distance_m(), r->formation_error_m(), r->breaches(), r->detail().c_str());
            std::fflush(stdout);
          }
        }
        std::this_thread::sleep_for(20ms);
      }
      return 0;
    }
    req.request_id(request_id);
    req.target_offsets_m(offsets);
    req.d_safe_m(d_safe);
    req.d_comm_m(d_comm);
    req.optimizer(optimizer);
    req.budget_evaluations(evals);
    req.seed(seed);
    auto* w = node.Writer<msg::FormationRequest_PubSubType>(kRequestTopic, kWorkWriter);
    // Send once a planner listens (a volatile request would be lost before that).
    eprosima::fastdds::dds::PublicationMatchedStatus matched;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    do {
      w->get_publication_matched_status(matched);
      if (matched.current_count > 0) break;
      std::this_thread::sleep_for(20ms);
    } while (std::chrono::steady_clock::now() < deadline);
    if (matched.current_count == 0)
      throw DdsError("no planner subscribed to " + std::string(kRequestTopic));
    std::uint32_t before = 0;  // the job running when we asked (its final status is not our answer)
    if (auto s = status.Pop(500ms)) before = s->job_id();
    while (status.TryPop()) {
    }
    if (!w->write(&req)) throw DdsError("cannot write the formation request");
    std::printf("station: sent formation request %u\n", request_id);
    while (std::chrono::steady_clock::now() < deadline && !apiary::service::StopRequested()) {
      auto s = status.Pop(100ms);
      if (!s) continue;
      if (s->phase() == kFailed) {
        PrintStatus(*s);
        return 1;
      }
      if (s->phase() == kDone && s->job_id() != before) {
        PrintStatus(*s);
        return 0;
      }
    }
    std::fprintf(stderr, "apiary-station: no answer within %.0f s\n", timeout);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-station: error: %s\n", e.what());
    return 1;
  }
}
