// The batch-evaluation seam: a batch of candidates in, their objectives out, same order.
//
// An optimiser never knows which evaluator runs its batches: the calling thread, a
// thread pool, or a farm of DDS workers (common/dds/, FarmEvaluator). Each result depends on its
// candidate only, so every evaluator gives identical results.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <cstdint>
#include <deque>
#include <utility>

#include "apiary/problem.hpp"

namespace apiary {

class BatchEvaluator {
 public:
  virtual ~BatchEvaluator() = default;
  // out is resized to X.cols(); out[c] is the objective of column c.
  virtual void Evaluate(const Problem& problem, const CandidateBatch& X,
                        std::vector<Objective>& out) = 0;

  // Several batches in flight at once, for a driver of independent searches (MinimizeAll):
  // Submit() hands a batch over (copied) and returns its ticket; WaitAny() returns a
  // finished batch's ticket and costs, in any order. Costs never depend on which batches
  // travel together. This default evaluates each batch at Submit (no overlap); the DDS
  // farm overrides both and keeps its workers busy while the driver thinks.
  virtual std::uint64_t Submit(const Problem& problem, const CandidateBatch& X);
  // Throws std::logic_error if nothing was submitted.
  virtual std::uint64_t WaitAny(std::vector<Objective>& out);

 private:
  std::uint64_t next_ticket_ = 1;
  std::deque<std::pair<std::uint64_t, std::vector<Objective>>> finished_;
};

class SerialEvaluator final : public BatchEvaluator {
 public:
  void Evaluate(const Problem& problem, const CandidateBatch& X,
                std::vector<Objective>& out) override;
};

// Splits each batch into contiguous chunks over a fixed set of threads (the caller's
// thread takes the first chunk).
class ThreadPoolEvaluator final : public BatchEvaluator {
 public:
  explicit ThreadPoolEvaluator(int threads);
  ~ThreadPoolEvaluator() override;
  ThreadPoolEvaluator(const ThreadPoolEvaluator&) = delete;
  ThreadPoolEvaluator& operator=(const ThreadPoolEvaluator&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  void Evaluate(const Problem& problem, const CandidateBatch& X,
                std::vector<Objective>& out) override;
  // Batches submitted since the last wait are evaluated together at the next WaitAny, their
  // candidates split evenly over the threads.
  std::uint64_t Submit(const Problem& problem, const CandidateBatch& X) override;
  std::uint64_t WaitAny(std::vector<Objective>& out) override;

 private:
  struct Batch {
    std::uint64_t ticket = 0;
    const Problem* problem = nullptr;
    CandidateBatch X;
    std::vector<Objective> out;
  };
  void WorkerLoop(int worker);
  // Runs run_chunk(c) for every c in [0, threads): c = 0 on the calling thread.
  void RunChunks(long long items, const std::function<void(int)>& run_chunk);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  std::function<void(int)> job_;  // job_(chunk) for chunk in [1, threads)
  long generation_ = 0;
  int pending_jobs_ = 0;
  std::uint64_t next_ticket_ = 1;
  std::deque<Batch> pending_, done_;
  bool stop_ = false;
  std::exception_ptr error_;
};

// The evaluator for `threads` threads: the calling thread alone for 1 (no pool), a pool
// otherwise. Throws std::invalid_argument for threads < 1.
std::unique_ptr<BatchEvaluator> MakeEvaluator(int threads);

}  // namespace apiary
