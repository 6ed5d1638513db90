#include "station.hpp"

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

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;

namespace {
void Print(const std::string& line) {
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}
}  // namespace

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
    case kRevised:
      return "revised";
    case kComplete:
      return "complete";
    case kConflict:
      return "conflict";
  }
  return "?";
}

std::string FormatStatus(const msg::PlannerStatus_& s) {
  char b[1024];
  std::snprintf(
      b, sizeof b,
      "status job %u %s (revision %u): cycle %u, %llu evaluations (%.0f/s), %u workers, J %.6g "
      "(J1 %.4g J2 %.4g J3 %.4g) T %.2f s, error %.1f m, rejected %llu%s",
      s.job_id(), PhaseName(s.phase()), s.revision(), s.cycle(),
      static_cast<unsigned long long>(s.evaluations()), s.evaluations_per_s(), s.workers(),
      s.best_j(), s.best_j1(), s.best_j2(), s.best_j3(), s.best_t_s(), s.formation_error_m(),
      static_cast<unsigned long long>(s.rejected_samples()), s.message().empty() ? "" : ": ");
  return b + s.message();
}

std::string FormatReport(const msg::AgentReport_& r) {
  char b[512];
  std::snprintf(b, sizeof b,
                "report UAV %u plan %u t %.2f s kind %u other %u distance %.1f m error %.1f m "
                "breaches %u ",
                r.uav_id(), r.plan_id(), r.sim_time_s(), r.kind(), r.other_uav_id(), r.distance_m(),
                r.formation_error_m(), r.breaches());
  return b + r.detail();
}

int Station::Watch(const std::vector<int>& uavs, double seconds, const std::atomic<bool>& stop) {
  SampleQueue<msg::PlannerStatus_> status;
  std::map<int, std::unique_ptr<SampleQueue<msg::AgentReport_>>> reports;
  Node node({o_.domain, ParseNetwork(o_.network), o_.qos, "station", o_.security});
  node.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &status);
  for (int id : uavs) {
    reports[id] = std::make_unique<SampleQueue<msg::AgentReport_>>();
    node.Reader<msg::AgentReport_PubSubType>(ReportTopic(id), kReportReader, reports[id].get());
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (!stop && (seconds <= 0 || std::chrono::steady_clock::now() - t0 <
                                       std::chrono::duration<double>(seconds))) {
    while (auto s = status.TryPop()) Print(FormatStatus(*s));
    for (auto& [id, q] : reports) {
      while (auto r = q->TryPop()) {
        Print(FormatReport(*r));
      }
    }
    std::this_thread::sleep_for(20ms);
  }
  return 0;
}

int Station::Request(const msg::FormationRequest_& r, double timeout_s,
                     const std::atomic<bool>& stop) {
  SampleQueue<msg::PlannerStatus_> status;
  Node node({o_.domain, ParseNetwork(o_.network), o_.qos, "station", o_.security});
  node.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &status);
  auto* w = node.Writer<msg::FormationRequest_PubSubType>(kRequestTopic, kWorkWriter);
  // Send once a planner listens (a volatile request would be lost before that).
  eprosima::fastdds::dds::PublicationMatchedStatus matched;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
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
  msg::FormationRequest_ sent = r;
  if (!w->write(&sent)) throw DdsError("cannot write the formation request");
  std::printf("station: sent formation request %u\n", r.request_id());
  while (std::chrono::steady_clock::now() < deadline && !stop) {
    auto s = status.Pop(100ms);
    if (!s) continue;
    if (s->phase() == kFailed) {
      Print(FormatStatus(*s));
      return 1;
    }
    if (s->phase() == kDone && s->job_id() != before) {
      Print(FormatStatus(*s));
      return 0;
    }
  }
  std::fprintf(stderr, "apiary-station: no answer within %.0f s\n", timeout_s);
  return 1;
}

}  // namespace apiary::service
