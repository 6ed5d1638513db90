#include "apiary/evaluator.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>

namespace apiary {

void SerialEvaluator::Evaluate(const Problem& problem, const CandidateBatch& X,
                               std::vector<Objective>& out) {
  out.resize(X.cols());
  if (X.cols() > 0) problem.EvaluateRange(X, 0, static_cast<int>(X.cols()), out.data());
}

ThreadPoolEvaluator::ThreadPoolEvaluator(int threads) {
  if (threads < 1) {
    throw std::invalid_argument("threads = " + std::to_string(threads) + ": must be >= 1");
  }
  try {
    for (int w = 1; w < threads; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
  } catch (const std::exception& e) {
    // The destructor will not run for a constructor that throws: stop and join the threads
    // that did start here, then report (a thread left joinable would terminate the process).
    const std::size_t started = workers_.size() + 1;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    start_cv_.notify_all();
    for (auto& t : workers_) t.join();
    workers_.clear();
    throw std::runtime_error("threads = " + std::to_string(threads) + ": could start only " +
                             std::to_string(started) + " (" + e.what() + "); use fewer --threads");
  }
}

ThreadPoolEvaluator::~ThreadPoolEvaluator() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPoolEvaluator::WorkerLoop(int worker) {
  long seen = 0;
  for (;;) {
    std::function<void(int)> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    std::exception_ptr error;
    try {
      job(worker);
    } catch (...) {
      error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (error && !error_) error_ = error;
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

void ThreadPoolEvaluator::Evaluate(const Problem& problem, const CandidateBatch& X,
                                   std::vector<Objective>& out) {
  const int m = static_cast<int>(X.cols());
  out.resize(m);
  const int chunks = threads();
  auto run_chunk = [&](int c) {
    const int begin = static_cast<int>(static_cast<long long>(m) * c / chunks);
    const int end = static_cast<int>(static_cast<long long>(m) * (c + 1) / chunks);
    if (end > begin) problem.EvaluateRange(X, begin, end, out.data() + begin);
  };
  if (chunks == 1 || m < 2) {
    run_chunk(0);
    if (chunks > 1)
      for (int c = 1; c < chunks; ++c) run_chunk(c);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = run_chunk;
    pending_ = chunks - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  std::exception_ptr error;
  try {
    run_chunk(0);
  } catch (...) {
    error = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [&] { return pending_ == 0; });
  job_ = nullptr;
  if (!error) error = error_;
  error_ = nullptr;
  if (error) std::rethrow_exception(error);
}

std::unique_ptr<BatchEvaluator> MakeEvaluator(int threads) {
  if (threads < 1) {
    throw std::invalid_argument("threads = " + std::to_string(threads) + ": must be >= 1");
  }
  if (threads == 1) return std::make_unique<SerialEvaluator>();
  return std::make_unique<ThreadPoolEvaluator>(threads);
}

}  // namespace apiary
