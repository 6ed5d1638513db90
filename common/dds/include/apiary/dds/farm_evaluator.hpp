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
// Submit / WaitAny (MinimizeAll, for the plan's independent starts): every batch submitted
// since the last wait travels together, one round trip for all of them, cut into chunks
// over the ready workers; the costs are split back by batch. A round trip costs more than
// 16 V5 candidates' work, so carrying the starts' batches together cuts the farm's overhead
// four-fold (it still does not beat two local threads on one host: docs/dds.md).
//
// Whom it trusts (docs/security.md): a worker name is bound to the participant that first
// announced it (with DDS Security, only to a participant whose certificate is
// "worker-<name>"); a result is accepted only from the participant its batch was sent to,
// and only once. A ready announcement from a new participant with another pid is a
// restarted worker: the name moves to it and its chunks in flight are re-sent at once.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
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
  int max_inflight = 4;            // chunks outstanding per worker (queued ones hide the trip)
  double chunk_timeout_s = 10;     // re-send a chunk not answered in this time
  double worker_timeout_s = 2;     // a worker silent this long is gone
  int local_threads = 1;           // threads for local evaluation
  // The planner evaluates chunks itself while it waits for replies: each worker is then
  // given at most chunks_per_worker at a time, and whatever is left the planner takes, one
  // chunk at a time between looks at the replies. Self-balancing: where a round trip is dear
  // (one host) the planner does much of the work, where workers are many they do it all.
  // Off by default: on this 2-core host it measured no better (its cores are the workers'),
  // docs/dds.md; for a planner with cores of its own.
  bool planner_helps = false;
};

// Where one chunk's round trip went (FarmEvaluator::set_timing_log), in nanoseconds. The
// planner measures its own steps on its clock, the worker its steps on its own and reports
// them in the result (EvalResult_ queue_ns / eval_ns / build_ns), so nothing compares two
// hosts' clocks; `transport` is what is left: both DDS hops, both directions.
struct ChunkTiming {
  int count = 0;                   // candidates
  std::uint64_t round_trip = 0;    // building the batch sample to the reply's pop
  std::uint64_t serialise = 0;     // the planner building and writing the batch sample
  std::uint64_t worker_queue = 0;  // the batch in the worker: listener to evaluation start
  std::uint64_t evaluation = 0;    // the worker's evaluation
  std::uint64_t reply = 0;         // the worker building its reply
  std::uint64_t wake = 0;          // the reply in the planner: listener to the planner's pop
  std::uint64_t transport() const;
};

struct FarmStats {
  std::uint64_t chunks_sent = 0;
  std::uint64_t chunks_local = 0;   // with no worker ready (Fallback::kLocal)
  std::uint64_t chunks_helped = 0;  // taken by the planner while it waited (planner_helps)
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
  std::uint64_t Submit(const Problem& problem, const CandidateBatch& X) override;
  std::uint64_t WaitAny(std::vector<Objective>& out) override;
  // Records every answered chunk's timing into *log (nullptr: off); at most 1e6 entries.
  void set_timing_log(std::vector<ChunkTiming>* log) { timing_log_ = log; }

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
    bool matched = false;  // its batch topic has a reader (checked every 20 ms)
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
    std::uint64_t call = 0;  // the call it belongs to
    int chunk = 0;           // its chunk in that call
    std::string worker;
    eprosima::fastrtps::rtps::GuidPrefix_t participant;
    bool answered = false;
  };
  static constexpr std::size_t kRememberedBatches = 65536;

  struct Chunk {
    int first = 0, count = 0;
    std::uint64_t batch_id = 0;
    std::string worker;            // empty: not assigned
    std::uint64_t generation = 0;  // of the worker when sent
    std::chrono::steady_clock::time_point sent;
    std::uint64_t serialise_ns = 0;
    bool done = false;
  };
  // A submitted batch of the caller's, within a call.
  struct Part {
    std::uint64_t ticket = 0;
    int first = 0, count = 0;
  };
  struct Unsent {
    std::uint64_t ticket = 0;
    const Problem* problem = nullptr;
    CandidateBatch X;
  };
  // Candidates on their way to the workers: one or several of the caller's batches.
  struct Call {
    const Problem* problem = nullptr;
    CandidateBatch X;
    std::vector<Part> parts;
    std::vector<Objective> out;
    std::vector<Chunk> chunks;
    int remaining = 0;
  };

  // Drains announcements and updates liveness; `lazy`: only if 5 ms have passed since.
  void Poll(bool lazy = false);
  bool Ready(const Worker& w) const;
  // One round of the dispatch loop over every batch in flight: re-send chunks of dead or
  // late workers, send unassigned chunks, evaluate locally with no worker, and take the
  // replies that arrive within `wait`.
  void Pump(std::chrono::milliseconds wait);
  void TakeResult(const Received<msg::EvalResult_>& received);
  void Launch(const Problem& problem, CandidateBatch X, std::vector<Part> parts);
  void Finish(std::uint64_t call);  // its parts' costs to done_, the call removed
  // Evaluates an unassigned chunk in this process; true if that finished its call.
  bool EvaluateHere(Call& call, Chunk& chunk);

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
  std::uint64_t next_ticket_ = 1;
  std::uint64_t next_call_ = 1;
  std::map<std::uint64_t, Call> calls_;  // in flight, by call id
  std::vector<Unsent> unsent_;           // submitted, sent at the next WaitAny
  std::deque<std::pair<std::uint64_t, std::vector<Objective>>> done_;  // by ticket
  std::map<std::uint64_t, Sent> sent_;
  std::chrono::steady_clock::time_point no_worker_since_, matches_checked_, polled_;
  std::vector<ChunkTiming>* timing_log_ = nullptr;
  FarmStats stats_;
  log::Throttle throttle_;
  std::unique_ptr<BatchEvaluator> local_;
};

}  // namespace apiary::dds
