#include "worker.hpp"

#include <unistd.h>

#include <cctype>
#include <chrono>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary/log.hpp"
#include "apiary_msgsPubSubTypes.h"

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;

std::string DefaultWorkerName() {
  char host[128] = {0};
  gethostname(host, sizeof host - 1);
  std::string name;
  for (const char* c = host; *c && name.size() < 40; ++c) {
    name += (std::isalnum(static_cast<unsigned char>(*c)) || *c == '-' || *c == '_') ? *c : '-';
  }
  return (name.empty() ? "worker" : name) + "-" + std::to_string(getpid());
}

Worker::Worker(WorkerOptions options) : o_(std::move(options)) {
  if (!IsValidWorkerName(o_.name)) {
    throw std::invalid_argument("--name = '" + o_.name + "': must be 1-64 of [A-Za-z0-9_-]");
  }
  evaluator_ = MakeEvaluator(o_.threads);
}

bool Worker::OnProblem(const msg::EvalProblem_& p) {
  try {
    problem_ = std::make_unique<FormationProblem>(FormationProblemFromMsg(p));
    job_id_ = p.job_id();
    log::Info("holds job " + std::to_string(job_id_) + " (" + problem_->name() +
              ", D = " + std::to_string(problem_->dimension()) + ", " +
              KernelName(problem_->kernel()) + " kernel)");
    return true;
  } catch (const std::exception& e) {
    ++rejected_;
    throttle_.Warning("",
                      "rejected problem of job " + std::to_string(p.job_id()) + ": " + e.what());
    return false;
  }
}

std::optional<msg::EvalResult_> Worker::OnBatch(const msg::EvalBatch_& b, std::uint64_t queue_ns) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::string why = problem_
                              ? CheckBatch(b, job_id_, problem_->dimension())
                              : "batch " + std::to_string(b.batch_id()) + ": no problem held yet";
  if (!why.empty()) {
    ++rejected_;
    throttle_.Warning("", "rejected " + why);
    return std::nullopt;
  }
  const Eigen::Map<const CandidateBatch> X(b.candidates().data(), problem_->dimension(), b.count());
  evaluator_->Evaluate(*problem_, X, out_);
  const auto t1 = Clock::now();
  evaluated_ += b.count();
  msg::EvalResult_ r;
  r.worker(o_.name);
  r.job_id(b.job_id());
  r.batch_id(b.batch_id());
  r.first_index(b.first_index());
  FillResult(r, out_);
  auto ns = [](Clock::duration d) {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(d).count());
  };
  r.queue_ns(queue_ns);
  r.eval_ns(ns(t1 - t0));
  r.build_ns(ns(Clock::now() - t1));
  return r;
}

msg::WorkerAnnounce_ Worker::Announcement(std::uint8_t state) const {
  msg::WorkerAnnounce_ a;
  a.worker(o_.name);
  a.pid(static_cast<std::uint32_t>(getpid()));
  a.threads(static_cast<std::uint32_t>(o_.threads));
  a.job_id(job_id_);
  a.evaluated(evaluated_);
  a.rejected_samples(rejected_);
  a.state(state);
  return a;
}

void Worker::Run(const std::atomic<bool>& stop) {
  SampleQueue<msg::EvalProblem_> problems;  // listeners outlive the node's readers
  SampleQueue<msg::EvalBatch_> batches;
  Node node({o_.domain, ParseNetwork(o_.network), o_.qos, o_.name, o_.security});
  node.Reader<msg::EvalProblem_PubSubType>(kProblemTopic, kProblemReader, &problems);
  node.Reader<msg::EvalBatch_PubSubType>(BatchTopic(o_.name), kWorkReader, &batches);
  auto* announce = node.Writer<msg::WorkerAnnounce_PubSubType>(kAnnounceTopic, kWorkWriter);
  auto* results = node.Writer<msg::EvalResult_PubSubType>(kResultTopic, kWorkWriter);

  auto last_announce = std::chrono::steady_clock::now() - 1s;
  auto send_announce = [&](std::uint8_t state) {
    msg::WorkerAnnounce_ a = Announcement(state);
    announce->write(&a);
    last_announce = std::chrono::steady_clock::now();
  };
  log::Info("ready on domain " + std::to_string(o_.domain) + " (" + std::to_string(o_.threads) +
            (o_.threads == 1 ? " thread)" : " threads)"));
  while (!stop) {
    while (auto p = problems.TryPop()) {
      if (OnProblem(*p)) send_announce(0);
    }
    if (std::chrono::steady_clock::now() - last_announce > 500ms) send_announce(0);
    auto b = batches.PopReceived(20ms);
    if (!b) continue;
    const auto waited = std::chrono::steady_clock::now() - b->at;
    if (auto r = OnBatch(
            b->data, static_cast<std::uint64_t>(
                         std::chrono::duration_cast<std::chrono::nanoseconds>(waited).count()))) {
      if (!results->write(&*r)) log::Warning("could not write a result");
    }
  }
  send_announce(1);
  log::Info("stopping (" + std::to_string(evaluated_) + " evaluated, " + std::to_string(rejected_) +
            " rejected)");
}

}  // namespace apiary::service
