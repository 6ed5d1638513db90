#include "station.hpp"

#include <algorithm>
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

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// "agent1, agent2, planner (2), ..." : the names sorted, repeats counted, at most 10.
std::string Names(std::vector<std::string> names) {
  std::sort(names.begin(), names.end());
  std::vector<std::pair<std::string, int>> counted;
  for (const std::string& n : names) {
    const std::string shown = n.empty() ? "(unnamed)" : n;
    if (!counted.empty() && counted.back().first == shown) {
      ++counted.back().second;
    } else {
      counted.emplace_back(shown, 1);
    }
  }
  std::string out;
  for (std::size_t i = 0; i < counted.size() && i < 10; ++i) {
    out += (i ? ", " : "") + counted[i].first;
    if (counted[i].second > 1) out += " (" + std::to_string(counted[i].second) + ")";
  }
  if (counted.size() > 10) out += " and " + std::to_string(counted.size() - 10) + " more names";
  return out;
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

DomainSight SightOf(const Node& node,
                    const std::vector<eprosima::fastdds::dds::DataReader*>& readers) {
  DomainSight s;
  // Every participant the discovery knows, this one first.
  std::vector<std::string> names = node.participant()->get_participant_names();
  if (!names.empty()) names.erase(names.begin());
  s.participants = std::move(names);
  for (eprosima::fastdds::dds::DataReader* r : readers) {
    eprosima::fastdds::dds::SubscriptionMatchedStatus m;
    if (r && r->get_subscription_matched_status(m) == ReturnCode_t::RETCODE_OK)
      s.matched_writers += m.current_count;
  }
  return s;
}

std::string IdList(const std::vector<int>& ids) {
  std::string out;
  for (int id : ids) out += (out.empty() ? "" : ", ") + std::to_string(id);
  return out.empty() ? "none" : out;
}

std::string SilenceHint(const StationOptions& o, const std::string& reads, double silent_s,
                        const DomainSight& sight, bool again) {
  const std::string dom = std::to_string(o.domain);
  const bool secure = !o.security.empty();
  std::string h = std::string(again ? "still nothing received" : "nothing received") +
                  " on domain " + dom + " after " + Fmt("%.0f", silent_s) + " s (network " +
                  o.network + ", DDS Security " +
                  (secure ? "on with the identity in " + o.security : std::string("off")) + ")";
  const std::size_t n = sight.participants.size();
  const std::string security_fix =
      secure ? "  - DDS Security: this station authenticates with " + o.security +
                   "; a swarm in plain mode (apiary-demo --security off), or one of another "
                   "deployment (other CAs), never matches it. Use the `station` identity of the "
                   "swarm's own deployment, or drop --security (and APIARY_SECURITY_DIR) for a "
                   "plain swarm (docs/security.md).\n"
             : std::string(
                   "  - DDS Security: the swarm is secured (apiary-demo is, unless --security "
                   "off) and this station, in plain mode, has no credentials: it can neither "
                   "read nor be read. Give it the `station` identity of the swarm's "
                   "deployment: --security DEPLOY/station (or APIARY_SECURITY_DIR=DEPLOY/"
                   "station). apiary-demo's own deployment lasts only for its run: make one "
                   "with scripts/apiary-security.sh create DEPLOY --uavs 1,2,3,4,5 --workers "
                   "worker1,worker2 and run apiary-demo --security DEPLOY, or run the demo with "
                   "--security off (docs/security.md).\n");
  const std::string domain_fix =
      "  - another domain: the swarm's --domain must be this station's (" + dom +
      "; apiary-demo's default is 42).\n";
  const std::string network_fix =
      "  - another host or network: --network " + o.network +
      (o.network == "loopback"
           ? " (the default) reaches only the processes on this host; for a swarm elsewhere use "
             "--network default here and in the swarm (multicast discovery; docs/dds.md).\n"
           : " finds a swarm by multicast: a firewall, another network interface, or a swarm "
             "on --network loopback (the default, this host only) keeps them apart.\n");
  if (n == 0) {
    h += ": no other DDS participant was found there. What may be wrong:\n"
         "  - no swarm is running (or it has not started yet): start one, e.g. apiary-demo "
         "--security off (on domain 42).\n" +
         domain_fix + network_fix + security_fix;
  } else if (sight.matched_writers == 0) {
    h += ": " + std::to_string(n) + " other DDS participant" + (n == 1 ? " was" : "s were") +
         " found there (" + Names(sight.participants) +
         "), but none of their writers matches this station's readers. What may be wrong:\n" +
         security_fix + "  - none of them publishes what this station reads (" + reads +
         "), or not with a QoS that matches (--qos): for instance only workers run yet, or "
         "the UAVs have other ids.\n";
  } else {
    h += ", though " + std::to_string(sight.matched_writers) + " writer" +
         (sight.matched_writers == 1 ? "" : "s") + " of " + std::to_string(n) +
         " other participant" + (n == 1 ? "" : "s") + " (" + Names(sight.participants) +
         ") match this station's readers: the swarm may just be quiet for now (a planner "
         "publishes its status as it starts and at each phase, agents their states as they "
         "fly, reports only at events).\n";
  }
  h += "  (said after --silence-s " + Fmt("%g", o.silence_s) +
       " s without a sample, and again later; --silence-s 0 turns this off)";
  return h;
}

void SilenceWatch::Log(const std::optional<Said>& said) {
  if (!said) return;
  if (said->warning) {
    log::Warning(said->text);
  } else {
    log::Info(said->text);
  }
}

int SilenceWatch::Kind(const DomainSight& s) {
  if (s.participants.empty()) return 0;
  return s.matched_writers == 0 ? 1 : 2;
}

std::optional<SilenceWatch::Said> SilenceWatch::Update(double t, long received,
                                                       const std::function<DomainSight()>& look) {
  if (done_) return std::nullopt;
  if (received > 0) {
    done_ = true;
    if (!silent_) return std::nullopt;
    silent_ = false;
    hint_.clear();
    return Said{false, "receiving samples now, after " + Fmt("%.0f", t) + " s of silence"};
  }
  if (!(o_.silence_s > 0)) return std::nullopt;
  if (next_ == 0) next_ = o_.silence_s;
  const bool due = t >= next_;
  bool changed = false;
  DomainSight sight;
  if (due || (said_ > 0 && t - last_look_ >= 1)) {
    sight = look();
    last_look_ = t;
    changed = said_ > 0 && Kind(sight) != kind_ && t - last_said_ >= o_.silence_s;
  }
  if (!due && !changed) return std::nullopt;
  hint_ = SilenceHint(o_, reads_, t, sight, said_ > 0);
  kind_ = Kind(sight);
  ++said_;
  silent_ = true;
  last_said_ = t;
  while (next_ <= t) next_ *= 4;  // 5, 20, 80, 320 s ...
  return Said{true, hint_};
}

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
  std::vector<eprosima::fastdds::dds::DataReader*> readers;
  readers.push_back(
      node.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &status));
  for (int id : uavs) {
    reports[id] = std::make_unique<SampleQueue<msg::AgentReport_>>();
    readers.push_back(node.Reader<msg::AgentReport_PubSubType>(ReportTopic(id), kReportReader,
                                                               reports[id].get()));
  }
  SilenceWatch silence(o_, "the planner's status and the reports of UAVs " + IdList(uavs));
  long received = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (!stop && (seconds <= 0 || Since(t0) < seconds)) {
    while (auto s = status.TryPop()) {
      Print(FormatStatus(*s));
      ++received;
    }
    for (auto& [id, q] : reports) {
      while (auto r = q->TryPop()) {
        Print(FormatReport(*r));
        ++received;
      }
    }
    SilenceWatch::Log(silence.Update(Since(t0), received, [&] { return SightOf(node, readers); }));
    std::this_thread::sleep_for(20ms);
  }
  return 0;
}

int Station::Request(const msg::FormationRequest_& r, double timeout_s,
                     const std::atomic<bool>& stop) {
  SampleQueue<msg::PlannerStatus_> status;
  Node node({o_.domain, ParseNetwork(o_.network), o_.qos, "station", o_.security});
  const std::vector<eprosima::fastdds::dds::DataReader*> readers{
      node.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &status)};
  auto* w = node.Writer<msg::FormationRequest_PubSubType>(kRequestTopic, kWorkWriter);
  // Send once a planner listens (a volatile request would be lost before that); a silence
  // meanwhile is explained.
  eprosima::fastdds::dds::PublicationMatchedStatus matched;
  SilenceWatch silence(o_, "the planner's status; a planner must read the requests");
  const auto t0 = std::chrono::steady_clock::now();
  const auto deadline = t0 + std::chrono::duration<double>(timeout_s);
  do {
    w->get_publication_matched_status(matched);
    if (matched.current_count > 0) break;
    SilenceWatch::Log(silence.Update(Since(t0), 0, [&] { return SightOf(node, readers); }));
    std::this_thread::sleep_for(20ms);
  } while (std::chrono::steady_clock::now() < deadline && !stop);
  if (matched.current_count == 0) {
    throw DdsError("no planner subscribed to " + std::string(kRequestTopic) + " within " +
                   Fmt("%.0f", Since(t0)) + " s");
  }
  if (silence.silent()) {
    log::Info("a planner reads the requests now, after " + Fmt("%.0f", Since(t0)) + " s");
  }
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
