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

#include "apiary/problem.hpp"

namespace apiary {

class BatchEvaluator {
 public:
  virtual ~BatchEvaluator() = default;
  // out is resized to X.cols(); out[c] is the objective of column c.
  virtual void Evaluate(const Problem& problem, const CandidateBatch& X,
                        std::vector<Objective>& out) = 0;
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

 private:
  void WorkerLoop(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  std::function<void(int)> job_;  // job_(chunk) for chunk in [1, threads)
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// The evaluator for `threads` threads: the calling thread alone for 1 (no pool), a pool
// otherwise. Throws std::invalid_argument for threads < 1.
std::unique_ptr<BatchEvaluator> MakeEvaluator(int threads);

}  // namespace apiary
