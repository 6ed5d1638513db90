// The DDS worker farm behind the batch-evaluation seam.
//
// Evaluate() cuts a batch into chunks, sends each chunk to a live worker that holds the
// job's problem (one batch topic per worker), and writes each reply's costs into the
// slots of its chunk: results are placed by candidate index, never by arrival order, so
// the optimiser sees the same costs whatever the number of workers or reply order. A
// chunk whose worker stops announcing itself, or does not answer in time, is re-sent to
// another worker; a late duplicate reply is ignored. With no live worker the chunk is
// evaluated in this process (Fallback::kLocal) or the call waits for one (kWait).
//
// Whom it trusts (docs/security.md): a worker name is bound to the participant that first
// announced it (with DDS Security, only to a participant whose certificate is
// "worker-<name>"); a result is accepted only from the participant its batch was sent to,
// and only once. A ready announcement from a new participant with another pid is a
// restarted worker: the name moves to it and its chunks in flight are re-sent at once.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/evaluator.hpp"
#include "apiary/log.hpp"

namespace apiary::dds {

struct FarmOptions {
  enum class Fallback { kLocal, kWait };
  Fallback fallback = Fallback::kLocal;
  double wait_for_workers_s = 30;  // kWait: give up (throw) after this long without a worker
  int chunk_size = 500;            // at most this many candidates per batch sample
  int chunks_per_worker = 2;       // a batch is cut into about this many chunks per ready worker
  int max_inflight = 2;            // chunks outstanding per worker
  double chunk_timeout_s = 10;     // re-send a chunk not answered in this time
  double worker_timeout_s = 2;     // a worker silent this long is gone
  int local_threads = 1;           // threads for local evaluation
};

struct FarmStats {
  std::uint64_t chunks_sent = 0;
  std::uint64_t chunks_local = 0;
  std::uint64_t chunks_resent = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t rejected = 0;  // invalid results and announcements
  std::uint64_t forged = 0;    // of those: from a participant the batch was not sent to
  std::uint64_t restarts = 0;  // workers that came back under their name
  std::set<std::string> workers_used;
};

class FarmEvaluator final : public BatchEvaluator {
 public:
  FarmEvaluator(Node& node, const FarmOptions& options);
  ~FarmEvaluator() override;

  // Publishes the problem of a new job (transient local, so late workers get it too).
  void SetProblem(const FormationProblem& problem, std::uint32_t job_id);
  void Evaluate(const Problem& problem, const CandidateBatch& X,
                std::vector<Objective>& out) override;

  // Live workers that hold the current job's problem.
  int ready_workers();
  const FarmStats& stats() const { return stats_; }
  // Waits up to `timeout` for at least `n` ready workers; returns how many there are.
  int WaitForWorkers(int n, std::chrono::milliseconds timeout);

 private:
  struct Worker {
    eprosima::fastdds::dds::DataWriter* writer = nullptr;
    std::chrono::steady_clock::time_point last_seen;
    std::uint32_t job_id = 0;
    bool alive = false;
    int inflight = 0;
    bool bound = false;                                  // participant and pid known
    eprosima::fastrtps::rtps::GuidPrefix_t participant;  // the one that announced it
    std::uint32_t pid = 0;
    std::uint64_t generation = 0;  // +1 on each restart: chunks sent before are lost
  };
  // A batch sent for the current job: to whom, and whether it was answered. Kept beyond
  // the Evaluate call that sent it (the most recent kRememberedBatches), so that a late
  // answer is told apart from a forged one.
  struct Sent {
    std::uint64_t call = 0;  // the Evaluate call that sent it
    int chunk = 0;           // its chunk in that call
    std::string worker;
    eprosima::fastrtps::rtps::GuidPrefix_t participant;
    bool answered = false;
  };
  static constexpr std::size_t kRememberedBatches = 65536;

  void Poll();  // drain announcements, update liveness
  bool Ready(const Worker& w) const;

  Node& node_;
  FarmOptions options_;
  SampleQueue<msg::WorkerAnnounce_> announce_;
  SampleQueue<msg::EvalResult_> results_;
  eprosima::fastdds::dds::DataReader* announce_reader_ = nullptr;
  eprosima::fastdds::dds::DataReader* result_reader_ = nullptr;
  eprosima::fastdds::dds::DataWriter* problem_writer_ = nullptr;
  std::map<std::string, Worker> workers_;
  std::uint32_t job_id_ = 0;
  std::uint64_t next_batch_id_ = 1;
  std::uint64_t calls_ = 0;
  std::map<std::uint64_t, Sent> sent_;
  FarmStats stats_;
  log::Throttle throttle_;
  std::unique_ptr<BatchEvaluator> local_;
};

}  // namespace apiary::dds
