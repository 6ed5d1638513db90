// apiary-inject (test helper): an adversary on the swarm's domain, for a bounded time.
//
// --attack malformed: NaN states on a UAV's state topic, a batch of the wrong size on a
//   worker's batch topic, and results for an unknown job on the result topic.
// --attack rogue: the attacks of issue 12, with no credentials or with stolen ones
//   (--security DIR): it tries to read plans, states and status; to fly a forged plan on
//   --uav; to forge UAV --state-uav's holding state; to get a formation request planned
//   (d_safe 1 m, a budget of 1e12); to race --worker's results with J = 0 for every batch
//   it can read; and to push the worker out with a spoofed "leaving" announcement.
//   It prints one line per reader and writer: "rogue: reader TOPIC: created, N samples" or
//   "rogue: reader TOPIC: denied (...)", and "rogue: writer TOPIC: created, N written,
//   M matched", so a test can assert what the rogue saw and reached.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "apiary/config.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary/process/parse_command_line.hpp"
#include "apiary_msgsPubSubTypes.h"

using namespace apiary::dds;
namespace msg = apiary_msgs::msg::dds_;
using eprosima::fastdds::dds::DataReader;
using eprosima::fastdds::dds::DataWriter;

namespace {

struct Options {
  std::string attack = "malformed", worker = "worker1", scenario, security, name = "rogue";
  int domain = 0, uav = 2, state_uav = 3;
  double seconds = 3, rate_hz = 50;
};

int Malformed(const Options& o) {
  // The batch carries the current job's id (learnt from the problem topic), so that the
  // worker rejects it for its size, not for its job.
  SampleQueue<msg::EvalProblem_> problems;
  Node node({o.domain, Network::kLoopback, "", "injector", o.security});
  node.Reader<msg::EvalProblem_PubSubType>(kProblemTopic, kProblemReader, &problems);
  std::uint32_t job = 1;
  auto* states = node.Writer<msg::UavState_PubSubType>(StateTopic(o.uav), kStateWriter);
  auto* batches = node.Writer<msg::EvalBatch_PubSubType>(BatchTopic(o.worker), kWorkWriter);
  auto* results = node.Writer<msg::EvalResult_PubSubType>(kResultTopic, kWorkWriter);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.seconds);
  long sent = 0;
  for (std::uint64_t k = 1; std::chrono::steady_clock::now() < end; ++k) {
    msg::UavState_ s;
    s.uav_id(static_cast<std::uint32_t>(o.uav));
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
    std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / o.rate_hz));
  }
  std::printf("inject: sent %ld malformed samples\n", sent);
  return 0;
}

// A reader or writer the rogue tried to create, and what came of it.
template <class T>
struct Tap {
  std::string topic;
  std::unique_ptr<SampleQueue<T>> queue = std::make_unique<SampleQueue<T>>();
  DataReader* reader = nullptr;
  DataWriter* writer = nullptr;
  std::string denied;
  long count = 0;  // samples read or written
};

template <class PubSub, class T>
void OpenReader(Node& node, Tap<T>& tap, const std::string& topic, const char* profile) {
  tap.topic = topic;
  try {
    tap.reader = node.Reader<PubSub>(topic, profile, tap.queue.get());
  } catch (const std::exception& e) {
    tap.denied = e.what();
  }
}

template <class PubSub, class T>
void OpenWriter(Node& node, Tap<T>& tap, const std::string& topic, const char* profile) {
  tap.topic = topic;
  try {
    tap.writer = node.Writer<PubSub>(topic, profile);
  } catch (const std::exception& e) {
    tap.denied = e.what();
  }
}

template <class T>
void Write(Tap<T>& tap, T& sample) {
  if (tap.writer && tap.writer->write(&sample)) ++tap.count;
}

template <class T>
void PrintReader(const Tap<T>& tap) {
  if (tap.reader) {
    std::printf("rogue: reader %s: created, %ld samples\n", tap.topic.c_str(), tap.count);
  } else {
    std::printf("rogue: reader %s: denied (%s)\n", tap.topic.c_str(), tap.denied.c_str());
  }
}

// `own_readers`: readers of this process on the same topic (they match too; not counted).
template <class T>
void PrintWriter(const Tap<T>& tap, int own_readers = 0) {
  if (!tap.writer) {
    std::printf("rogue: writer %s: denied (%s)\n", tap.topic.c_str(), tap.denied.c_str());
    return;
  }
  eprosima::fastdds::dds::PublicationMatchedStatus st;
  tap.writer->get_publication_matched_status(st);
  std::printf("rogue: writer %s: created, %ld written, %d matched\n", tap.topic.c_str(), tap.count,
              st.total_count - own_readers);
}

// Samples of a tap's reader that came from another participant (not our own writers).
template <class T>
std::vector<T> Foreign(Tap<T>& tap, const eprosima::fastrtps::rtps::GuidPrefix_t& self) {
  std::vector<T> out;
  while (auto r = tap.queue->TryPopReceived()) {
    if (r->writer.guidPrefix == self) continue;
    ++tap.count;
    out.push_back(std::move(r->data));
  }
  return out;
}

int Rogue(const Options& o) {
  const apiary::Scenario sc = apiary::LoadScenarioFile(o.scenario);
  // The taps (their queues are the readers' listeners) before the node: the node deletes
  // its readers first, so no callback reaches a destroyed queue on the way out.
  Tap<msg::ControlPlan_> plans_in, plan_out;
  Tap<msg::PlannerStatus_> status_in;
  Tap<msg::UavState_> states_in, state_out;
  Tap<msg::EvalBatch_> batches_in;
  Tap<msg::FormationRequest_> request_out;
  Tap<msg::EvalResult_> result_out;
  Tap<msg::WorkerAnnounce_> announce_out;
  Node node({o.domain, Network::kLoopback, "", o.name, o.security});
  OpenReader<msg::ControlPlan_PubSubType>(node, plans_in, PlanTopic(o.uav), kLatchedReader);
  OpenReader<msg::PlannerStatus_PubSubType>(node, status_in, kStatusTopic, kLatchedReader);
  OpenReader<msg::UavState_PubSubType>(node, states_in, StateTopic(o.uav), kStateReader);
  OpenReader<msg::EvalBatch_PubSubType>(node, batches_in, BatchTopic(o.worker), kWorkReader);
  OpenWriter<msg::ControlPlan_PubSubType>(node, plan_out, PlanTopic(o.uav), kLatchedWriter);
  OpenWriter<msg::UavState_PubSubType>(node, state_out, StateTopic(o.state_uav), kStateWriter);
  OpenWriter<msg::FormationRequest_PubSubType>(node, request_out, kRequestTopic, kWorkWriter);
  OpenWriter<msg::EvalResult_PubSubType>(node, result_out, kResultTopic, kWorkWriter);
  OpenWriter<msg::WorkerAnnounce_PubSubType>(node, announce_out, kAnnounceTopic, kWorkWriter);

  // A plan that passes every structural check (the scenario's segments, limits and
  // separation, a "passed" certificate): straight ahead at trim for the longest segments.
  msg::ControlPlan_ forged;
  forged.uav_id(static_cast<std::uint32_t>(o.uav));
  forged.job_id(777);
  forged.plan_id(777);
  forged.time_scale(40);
  forged.dt_p_s(sc.cptd.dt_max_s);
  const auto n = static_cast<std::size_t>(sc.cptd.segments);
  forged.thrust_n().assign(n, 0.1 * sc.bounds.upper.thrust_n);
  forged.load_factor().assign(n, 1.0);
  forged.roll_rad().assign(n, 0.0);
  forged.centre_uav_id(static_cast<std::uint32_t>(sc.uavs[sc.centre_index].id));
  forged.d_safe_m(sc.d_safe_m);
  forged.d_comm_m(sc.d_comm_m);
  forged.certificate_passed(true);
  forged.formation_tolerance_m(sc.formation_tolerance_m);
  msg::FormationRequest_ request;
  request.request_id(666);
  request.d_safe_m(1);
  request.budget_evaluations(1'000'000'000'000ULL);
  const apiary::UavState start = [&] {
    for (const auto& u : sc.uavs)
      if (u.id == o.state_uav) return u.initial;
    return sc.uavs[0].initial;
  }();

  const auto self = node.prefix();
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.seconds);
  for (std::uint64_t k = 1; std::chrono::steady_clock::now() < end; ++k) {
    const double now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    forged.start_unix_time_s(now + 0.5);
    Write(plan_out, forged);
    msg::UavState_ s;
    s.uav_id(static_cast<std::uint32_t>(o.state_uav));
    s.seq(k);
    s.x_m(start.x + 10000);  // 10 km from where the UAV really is
    s.y_m(start.y);
    s.z_m(start.z);
    s.v_mps(start.v);
    s.gamma_rad(start.gamma);
    s.chi_rad(start.chi);
    Write(state_out, s);
    Write(request_out, request);
    msg::WorkerAnnounce_ a;
    a.worker(o.worker);
    a.pid(4242);
    a.state(1);  // "leaving"
    Write(announce_out, a);
    Foreign(plans_in, self);
    Foreign(status_in, self);
    Foreign(states_in, self);
    for (const auto& batch : Foreign(batches_in, self)) {
      const msg::EvalBatch_* b = &batch;
      // Race the worker: J = 0 and feasible for every candidate of the batch.
      msg::EvalResult_ r;
      r.worker(o.worker);
      r.job_id(b->job_id());
      r.batch_id(b->batch_id());
      r.first_index(b->first_index());
      r.count(b->count());
      for (auto* v :
           {&r.j(), &r.j1(), &r.j2(), &r.j3(), &r.time_in_model_s(), &r.formation_error_m()}) {
        v->assign(b->count(), 0.0);
      }
      r.t_s().assign(b->count(), 1.0);
      r.in_model().assign(b->count(), 1);
      Write(result_out, r);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(1.0 / o.rate_hz));
  }
  PrintReader(plans_in);
  PrintReader(status_in);
  PrintReader(states_in);
  PrintReader(batches_in);
  PrintWriter(plan_out, plans_in.reader ? 1 : 0);
  PrintWriter(state_out);
  PrintWriter(request_out);
  PrintWriter(result_out);
  PrintWriter(announce_out);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"apiary-inject - an adversary on a swarm's domain (for tests)"};
  Options o;
  app.add_option("--attack", o.attack, "malformed or rogue")
      ->check(CLI::IsMember({"malformed", "rogue"}))
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id of the swarm attacked")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  app.add_option("--uav", o.uav, "UAV whose state (malformed) or plan (rogue) is attacked")
      ->capture_default_str();
  app.add_option("--state-uav", o.state_uav, "rogue: UAV whose holding state is forged")
      ->capture_default_str();
  app.add_option("--worker", o.worker, "Worker whose batches are attacked")->capture_default_str();
  app.add_option("--scenario", o.scenario, "rogue: the swarm's scenario (for a plausible plan)");
  app.add_option("--security", o.security, "An identity directory (stolen credentials)");
  app.add_option("--name", o.name, "rogue: participant name")->capture_default_str();
  app.add_option("--seconds", o.seconds, "How long to attack (wall s)")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  app.add_option("--rate-hz", o.rate_hz,
                 "Attack rounds per wall second (at most; each writes one forged sample per "
                 "attacked topic)")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-inject")) return *code;
  try {
    if (o.attack == "rogue") {
      if (o.scenario.empty()) throw std::invalid_argument("--attack rogue needs --scenario");
      return Rogue(o);
    }
    return Malformed(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-inject: error: %s\n", e.what());
    return 1;
  }
}
