// The worker role: evaluates the planner's candidate batches over DDS.
//
// Announces itself every 0.5 s on rt/apiary/workers/announce (with the job whose problem it
// holds), takes the problem from rt/apiary/eval/problem, evaluates the batches on its own
// topic rt/apiary/workers/<name>/batch with the core's evaluator, and replies on
// rt/apiary/eval/result. Malformed samples are rejected, counted and logged.
//
// The sample handling (OnProblem, OnBatch) needs no network and is unit-tested; Run() is the
// DDS loop around it.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "apiary/dds/node.hpp"
#include "apiary/evaluator.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/log.hpp"
#include "apiary_msgs.h"

namespace apiary::service {

namespace msg = apiary_msgs::msg::dds_;

struct WorkerOptions {
  std::string name;  // 1-64 of [A-Za-z0-9_-]
  int domain = 0;
  std::string network = "loopback";
  std::string qos;  // QoS profiles XML; empty: the default
  int threads = 1;
  std::string security;  // identity directory (docs/security.md); empty: plain mode
};

// "<host>-<pid>", so that workers in containers (all pid 1) stay distinct.
std::string DefaultWorkerName();

class Worker {
 public:
  // Throws std::invalid_argument for a bad name or thread count.
  explicit Worker(WorkerOptions options);

  // Takes a problem sample; false (counted as rejected, logged) if it is invalid.
  bool OnProblem(const msg::EvalProblem_& problem);
  // Evaluates a batch for the held problem; nothing (counted, logged) if it is invalid.
  // `queue_ns`: how long the batch waited since it arrived (reported in the result).
  std::optional<msg::EvalResult_> OnBatch(const msg::EvalBatch_& batch, std::uint64_t queue_ns = 0);
  msg::WorkerAnnounce_ Announcement(std::uint8_t state) const;

  // Joins the domain and serves until `stop` becomes true.
  void Run(const std::atomic<bool>& stop);

  std::uint64_t evaluated() const { return evaluated_; }
  std::uint64_t rejected() const { return rejected_; }
  std::uint32_t job_id() const { return job_id_; }

 private:
  WorkerOptions o_;
  std::unique_ptr<FormationProblem> problem_;
  std::uint32_t job_id_ = 0;
  std::unique_ptr<BatchEvaluator> evaluator_;
  std::uint64_t evaluated_ = 0, rejected_ = 0;
  log::Throttle throttle_;
  std::vector<Objective> out_;
};

}  // namespace apiary::service
