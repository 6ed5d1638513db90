#include "apiary/evaluator.hpp"

#include <algorithm>
#include <exception>
#include <stdexcept>
#include <string>

namespace apiary {

std::uint64_t BatchEvaluator::Submit(const Problem& problem, const CandidateBatch& X) {
  const std::uint64_t ticket = next_ticket_++;
  finished_.emplace_back(ticket, std::vector<Objective>{});
  Evaluate(problem, X, finished_.back().second);
  return ticket;
}

std::uint64_t BatchEvaluator::WaitAny(std::vector<Objective>& out) {
  if (finished_.empty()) throw std::logic_error("BatchEvaluator::WaitAny: nothing submitted");
  const std::uint64_t ticket = finished_.front().first;
  out = std::move(finished_.front().second);
  finished_.pop_front();
  return ticket;
}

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
      if (--pending_jobs_ == 0) done_cv_.notify_one();
    }
  }
}

void ThreadPoolEvaluator::Evaluate(const Problem& problem, const CandidateBatch& X,
                                   std::vector<Objective>& out) {
  const int m = static_cast<int>(X.cols());
  out.resize(m);
  const int chunks = threads();
  RunChunks(m, [&](int c) {
    const int begin = static_cast<int>(static_cast<long long>(m) * c / chunks);
    const int end = static_cast<int>(static_cast<long long>(m) * (c + 1) / chunks);
    if (end > begin) problem.EvaluateRange(X, begin, end, out.data() + begin);
  });
}

std::uint64_t ThreadPoolEvaluator::Submit(const Problem& problem, const CandidateBatch& X) {
  const std::uint64_t ticket = next_ticket_++;
  pending_.push_back(Batch{ticket, &problem, X, {}});
  return ticket;
}

std::uint64_t ThreadPoolEvaluator::WaitAny(std::vector<Objective>& out) {
  if (done_.empty()) {
    if (pending_.empty()) throw std::logic_error("ThreadPoolEvaluator::WaitAny: nothing submitted");
    // Every batch submitted so far at once, their candidates split evenly over the threads
    // (one synchronisation for all of them instead of one per batch).
    std::vector<Batch> run(std::make_move_iterator(pending_.begin()),
                           std::make_move_iterator(pending_.end()));
    pending_.clear();
    std::vector<long long> offset{0};
    for (Batch& b : run) {
      b.out.resize(b.X.cols());
      offset.push_back(offset.back() + b.X.cols());
    }
    const long long total = offset.back();
    const int chunks = threads();
    RunChunks(total, [&](int c) {
      const long long begin = total * c / chunks, end = total * (c + 1) / chunks;
      for (std::size_t k = 0; k < run.size(); ++k) {
        const long long lo = std::max(begin, offset[k]), hi = std::min(end, offset[k + 1]);
        if (hi > lo) {
          const int from = static_cast<int>(lo - offset[k]), to = static_cast<int>(hi - offset[k]);
          run[k].problem->EvaluateRange(run[k].X, from, to, run[k].out.data() + from);
        }
      }
    });
    for (Batch& b : run) done_.push_back(std::move(b));
  }
  const std::uint64_t ticket = done_.front().ticket;
  out = std::move(done_.front().out);
  done_.pop_front();
  return ticket;
}

void ThreadPoolEvaluator::RunChunks(long long items, const std::function<void(int)>& run_chunk) {
  const int chunks = threads();
  if (chunks == 1 || items < 2) {
    for (int c = 0; c < chunks; ++c) run_chunk(c);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = run_chunk;
    pending_jobs_ = chunks - 1;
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
  done_cv_.wait(lock, [&] { return pending_jobs_ == 0; });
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
