#include "apiary/dds/farm_evaluator.hpp"

#include "apiary/log.hpp"
#include "apiary/scenario.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <thread>

#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"

namespace apiary::dds {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

FarmEvaluator::FarmEvaluator(Node& node, const FarmOptions& options)
    : node_(node), options_(options) {
  if (options_.chunk_size < 1 || options_.chunks_per_worker < 1 || options_.max_inflight < 1 ||
      options_.local_threads < 1) {
    throw std::invalid_argument(
        "farm: chunk_size, chunks_per_worker, max_inflight and local_threads must be >= 1");
  }
  announce_reader_ =
      node_.Reader<msg::WorkerAnnounce_PubSubType>(kAnnounceTopic, kWorkReader, &announce_);
  result_reader_ = node_.Reader<msg::EvalResult_PubSubType>(kResultTopic, kWorkReader, &results_);
  problem_writer_ = node_.Writer<msg::EvalProblem_PubSubType>(kProblemTopic, kProblemWriter);
  local_ = MakeEvaluator(std::max(1, options_.local_threads));
}

FarmEvaluator::~FarmEvaluator() {
  node_.DeleteReader(announce_reader_);
  node_.DeleteReader(result_reader_);
}

void FarmEvaluator::SetProblem(const FormationProblem& problem, std::uint32_t job_id) {
  job_id_ = job_id;
  sent_.clear();
  // Batches of an abandoned job (an error cut its search) are dropped with it.
  calls_.clear();
  unsent_.clear();
  done_.clear();
  for (auto& [name, w] : workers_) w.inflight = 0;
  msg::EvalProblem_ m = ProblemToMsg(problem.scenario(), job_id, problem.kernel());
  if (!problem_writer_->write(&m)) throw DdsError("cannot write the evaluation problem");
}

bool FarmEvaluator::Ready(const Worker& w) const {
  return w.alive && w.job_id == job_id_ && w.writer && w.matched;
}

void FarmEvaluator::Poll(bool lazy) {
  const auto now = Clock::now();
  // Announcements come every 0.5 s per worker and liveness is judged in seconds: in the
  // dispatch loop, looking every 5 ms is enough (each look takes locks that DDS's threads
  // contend for, and on this kind of machine a contended lock costs tens of us).
  if (lazy && now - polled_ < 5ms) return;
  polled_ = now;
  while (auto received = announce_.TryPopReceived()) {
    const msg::WorkerAnnounce_& a = received->data;
    const auto& from = received->writer.guidPrefix;
    auto reject = [&](const std::string& why) {
      ++stats_.rejected;
      throttle_.Warning("", "rejected a worker announcement: " + why);
    };
    if (!IsValidWorkerName(a.worker())) {
      reject("worker = '" + a.worker() + "': must be 1-64 of [A-Za-z0-9_-]");
      continue;
    }
    const std::optional<Peer> peer = node_.PeerOf(from);
    if (node_.secure()) {
      const std::string cn = peer ? CommonName(peer->subject) : std::string();
      if (cn != "worker-" + a.worker()) {
        reject("worker = '" + a.worker() + "' from a participant whose certificate is '" + cn +
               "': must be 'worker-" + a.worker() + "'");
        continue;
      }
    }
    Worker& w = workers_[a.worker()];
    if (w.bound && w.participant != from) {
      const bool old_gone = !node_.PeerOf(w.participant) || !node_.PeerOf(w.participant)->alive;
      if (a.state() == 0 && (a.pid() != w.pid || old_gone)) {
        log::Warning("worker '" + a.worker() + "' restarted (pid " + std::to_string(w.pid) +
                     " -> " + std::to_string(a.pid()) + "): its chunks in flight are re-sent");
        ++w.generation;
        w.inflight = 0;
        ++stats_.restarts;
      } else {
        reject("worker = '" + a.worker() + "' (pid " + std::to_string(a.pid()) +
               ") from another participant than the one it is bound to (pid " +
               std::to_string(w.pid) + ")");
        continue;
      }
    }
    w.bound = true;
    w.participant = from;
    w.pid = a.pid();
    if (!w.writer) {
      w.writer = node_.Writer<msg::EvalBatch_PubSubType>(BatchTopic(a.worker()), kWorkWriter);
    }
    w.last_seen = now;
    w.job_id = a.job_id();
    w.alive = a.state() == 0;
  }
  // Whether each batch topic is matched, asked of DDS at most every 20 ms: the call takes
  // the writer's lock, which DDS's own threads hold while they send and acknowledge.
  if (now - matches_checked_ > 20ms || !lazy) {
    matches_checked_ = now;
    for (auto& [name, w] : workers_) {
      eprosima::fastdds::dds::PublicationMatchedStatus status;
      if (w.writer) w.writer->get_publication_matched_status(status);
      w.matched = w.writer && status.current_count > 0;
    }
  }
  for (auto& [name, w] : workers_) {
    if (w.alive && now - w.last_seen > std::chrono::duration<double>(options_.worker_timeout_s)) {
      w.alive = false;
      log::Warning("worker '" + name + "' silent for " + FormatNumber(options_.worker_timeout_s) +
                   " s: taken out of the pool");
    }
  }
}

int FarmEvaluator::ready_workers() {
  Poll();
  int n = 0;
  for (auto& [name, w] : workers_) n += Ready(w) ? 1 : 0;
  return n;
}

int FarmEvaluator::WaitForWorkers(int n, std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  int have = ready_workers();
  while (have < n && Clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    have = ready_workers();
  }
  return have;
}

std::uint64_t ChunkTiming::transport() const {
  const std::uint64_t known = serialise + worker_queue + evaluation + reply + wake;
  return round_trip > known ? round_trip - known : 0;
}

namespace {

std::uint64_t Nanoseconds(Clock::duration d) {
  return static_cast<std::uint64_t>(
      std::max<long long>(0, std::chrono::duration_cast<std::chrono::nanoseconds>(d).count()));
}

}  // namespace

std::uint64_t FarmEvaluator::Submit(const Problem& problem, const CandidateBatch& X) {
  const std::uint64_t ticket = next_ticket_++;
  unsent_.push_back(Unsent{ticket, &problem, X});
  return ticket;
}

std::uint64_t FarmEvaluator::WaitAny(std::vector<Objective>& out) {
  if (done_.empty()) {
    // Everything submitted since the last wait travels together: one round trip for all the
    // starts' batches, cut into chunks over the ready workers.
    while (!unsent_.empty()) {
      const Problem* problem = unsent_.front().problem;
      long long cols = 0;
      std::size_t n = 0;
      while (n < unsent_.size() && unsent_[n].problem == problem) cols += unsent_[n++].X.cols();
      CandidateBatch X(unsent_.front().X.rows(), cols);
      std::vector<Part> parts;
      int at = 0;
      for (std::size_t k = 0; k < n; ++k) {
        const int m = static_cast<int>(unsent_[k].X.cols());
        X.middleCols(at, m) = unsent_[k].X;
        parts.push_back(Part{unsent_[k].ticket, at, m});
        at += m;
      }
      unsent_.erase(unsent_.begin(), unsent_.begin() + static_cast<long>(n));
      Launch(*problem, std::move(X), std::move(parts));
    }
    if (calls_.empty() && done_.empty()) {
      throw std::logic_error("FarmEvaluator::WaitAny: nothing submitted");
    }
    while (done_.empty()) Pump(2ms);
  }
  const std::uint64_t ticket = done_.front().first;
  out = std::move(done_.front().second);
  done_.pop_front();
  return ticket;
}

void FarmEvaluator::Evaluate(const Problem& problem, const CandidateBatch& X,
                             std::vector<Objective>& out) {
  const std::uint64_t ticket = next_ticket_++;
  Launch(problem, X, {Part{ticket, 0, static_cast<int>(X.cols())}});
  for (;;) {
    auto it =
        std::find_if(done_.begin(), done_.end(), [&](const auto& d) { return d.first == ticket; });
    if (it != done_.end()) {
      out = std::move(it->second);
      done_.erase(it);
      return;
    }
    Pump(2ms);
  }
}

void FarmEvaluator::Launch(const Problem& problem, CandidateBatch X, std::vector<Part> parts) {
  const std::uint64_t id = next_call_++;
  Call& call = calls_[id];
  call.problem = &problem;
  call.X = std::move(X);
  call.parts = std::move(parts);
  const int m = static_cast<int>(call.X.cols());
  call.out.assign(m, Objective{});
  // Few large chunks keep the messaging cost low; a couple per worker keeps them all busy
  // to the end of a batch.
  Poll(true);
  int ready = 0;
  for (auto& [name, w] : workers_) ready += Ready(w) ? 1 : 0;
  ready = std::max(1, ready);
  const int pieces = (ready + (options_.planner_helps ? 1 : 0)) * options_.chunks_per_worker;
  const int size = std::max(1, std::min(options_.chunk_size, (m + pieces - 1) / pieces));
  for (int first = 0; first < m; first += size) {
    Chunk c;
    c.first = first;
    c.count = std::min(size, m - first);
    call.chunks.push_back(c);
  }
  call.remaining = static_cast<int>(call.chunks.size());
  if (calls_.size() == 1) no_worker_since_ = Clock::now();
  if (call.remaining == 0) {
    Finish(id);
  } else {
    Pump(std::chrono::milliseconds(0));  // send it now
  }
}

void FarmEvaluator::Finish(std::uint64_t id) {
  auto it = calls_.find(id);
  Call& call = it->second;
  for (const Part& part : call.parts) {
    done_.emplace_back(part.ticket,
                       std::vector<Objective>(call.out.begin() + part.first,
                                              call.out.begin() + part.first + part.count));
  }
  calls_.erase(it);
}

bool FarmEvaluator::EvaluateHere(Call& call, Chunk& c) {
  std::vector<Objective> part;
  local_->Evaluate(*call.problem, call.X.middleCols(c.first, c.count), part);
  std::copy(part.begin(), part.end(), call.out.begin() + c.first);
  c.done = true;
  return --call.remaining == 0;
}

void FarmEvaluator::Pump(std::chrono::milliseconds wait) {
  Poll(true);
  const auto now = Clock::now();
  // Reassign chunks whose worker died or that timed out.
  for (auto& [ticket, call] : calls_) {
    for (auto& c : call.chunks) {
      if (c.done || c.worker.empty()) continue;
      Worker& w = workers_[c.worker];
      const bool late = now - c.sent > std::chrono::duration<double>(options_.chunk_timeout_s);
      const bool restarted = w.generation != c.generation;
      if (!Ready(w) || late || restarted) {
        if (late) {
          log::Warning("worker '" + c.worker + "' did not answer batch " +
                       std::to_string(c.batch_id) + " in " +
                       FormatNumber(options_.chunk_timeout_s) + " s: re-sending");
          w.alive = false;  // a worker that misses a deadline is not trusted with more
        }
        if (!restarted) w.inflight = std::max(0, w.inflight - 1);
        c.worker.clear();
        ++stats_.chunks_resent;
      }
    }
  }
  // Assign unassigned chunks, oldest batch first, to the least-loaded ready workers.
  bool any_ready = false;
  for (auto& [name, w] : workers_) any_ready = any_ready || Ready(w);
  bool full = false;
  for (auto& [ticket, call] : calls_) {
    if (full) break;
    const int dim = static_cast<int>(call.X.rows());
    for (auto& c : call.chunks) {
      if (c.done || !c.worker.empty()) continue;
      Worker* best = nullptr;
      std::string best_name;
      for (auto& [name, w] : workers_) {
        if (!Ready(w)) continue;
        const int cap = options_.planner_helps ? options_.chunks_per_worker : options_.max_inflight;
        if (w.inflight < cap && (!best || w.inflight < best->inflight)) {
          best = &w;
          best_name = name;
        }
      }
      if (!best) {
        full = true;
        break;
      }
      const auto t0 = Clock::now();
      msg::EvalBatch_ b;
      b.job_id(job_id_);
      b.batch_id(next_batch_id_++);
      b.first_index(static_cast<std::uint32_t>(c.first));
      b.count(static_cast<std::uint32_t>(c.count));
      b.dimension(static_cast<std::uint32_t>(dim));
      b.candidates().assign(call.X.col(c.first).data(),
                            call.X.col(c.first).data() + static_cast<std::size_t>(c.count) * dim);
      if (!best->writer->write(&b)) {
        best->alive = false;
        continue;
      }
      c.batch_id = b.batch_id();
      c.worker = best_name;
      c.generation = best->generation;
      c.sent = t0;
      c.serialise_ns = Nanoseconds(Clock::now() - t0);
      ++best->inflight;
      sent_[c.batch_id] = Sent{ticket, static_cast<int>(&c - call.chunks.data()), best_name,
                               best->participant, false};
      while (sent_.size() > kRememberedBatches) sent_.erase(sent_.begin());
      ++stats_.chunks_sent;
      stats_.workers_used.insert(best_name);
    }
  }
  if (any_ready) no_worker_since_ = now;
  // No worker at all: evaluate here, or wait.
  if (!any_ready) {
    if (options_.fallback == FarmOptions::Fallback::kLocal) {
      std::vector<std::uint64_t> finished;
      for (auto& [id, call] : calls_) {
        for (auto& c : call.chunks) {
          if (c.done || !c.worker.empty()) continue;
          ++stats_.chunks_local;
          if (EvaluateHere(call, c)) finished.push_back(id);
        }
      }
      for (std::uint64_t id : finished) Finish(id);
      return;
    } else if (now - no_worker_since_ >
               std::chrono::duration<double>(options_.wait_for_workers_s)) {
      throw DdsError("no worker holding job " + std::to_string(job_id_) + " for " +
                     std::to_string(options_.wait_for_workers_s) + " s (workers mode: wait)");
    }
  }
  // The planner takes one chunk that no worker has room for (the newest first, so that the
  // workers keep the older ones), and then only looks at the replies without waiting.
  bool helped = false;
  if (options_.planner_helps && any_ready) {
    std::optional<std::uint64_t> finished;
    for (auto it = calls_.rbegin(); it != calls_.rend() && !helped; ++it) {
      Call& call = it->second;
      for (auto c = call.chunks.rbegin(); c != call.chunks.rend(); ++c) {
        if (c->done || !c->worker.empty()) continue;
        ++stats_.chunks_helped;
        helped = true;
        if (EvaluateHere(call, *c)) finished = it->first;
        break;
      }
    }
    if (finished) Finish(*finished);
  }
  // Collect replies.
  auto received = results_.PopReceived(helped ? std::chrono::milliseconds(0) : wait);
  while (received) {
    TakeResult(*received);
    received = results_.TryPopReceived();
  }
}

void FarmEvaluator::TakeResult(const Received<msg::EvalResult_>& received) {
  const auto popped = Clock::now();
  const msg::EvalResult_& r = received.data;
  auto it = sent_.find(r.batch_id());
  std::string problem_text =
      r.job_id() != job_id_ ? "job_id = " + std::to_string(r.job_id()) + ": not the current job " +
                                  std::to_string(job_id_)
      : it == sent_.end()
          ? "batch_id = " + std::to_string(r.batch_id()) + ": not a batch of this job"
          : CheckResult(r);
  bool forged = false;
  if (problem_text.empty()) {
    Sent& sent = it->second;
    auto call = calls_.find(sent.call);
    if (received.writer.guidPrefix != sent.participant || r.worker() != sent.worker) {
      forged = true;
      problem_text = "batch " + std::to_string(r.batch_id()) + " was sent to worker '" +
                     sent.worker + "': a result from another participant is refused";
    } else if (sent.answered) {
      problem_text = "batch " + std::to_string(r.batch_id()) + " answered twice";
    } else if (call == calls_.end()) {
      sent.answered = true;
      ++stats_.duplicates;  // a late answer to a chunk re-sent and answered before
    } else if (const Chunk& c = call->second.chunks[sent.chunk];
               static_cast<int>(r.first_index()) != c.first ||
               static_cast<int>(r.count()) != c.count) {
      problem_text = "first_index/count = " + std::to_string(r.first_index()) + "/" +
                     std::to_string(r.count()) + ": batch was " + std::to_string(c.first) + "/" +
                     std::to_string(c.count);
    } else {
      sent.answered = true;
      Call& owner = call->second;
      Chunk& chunk = owner.chunks[sent.chunk];
      if (chunk.done) {
        ++stats_.duplicates;  // a re-sent chunk answered twice: the first answer stands
      } else {
        for (int k = 0; k < chunk.count; ++k) owner.out[chunk.first + k] = ResultAt(r, k);
        chunk.done = true;
        if (timing_log_ && timing_log_->size() < 1000000 && chunk.batch_id == r.batch_id()) {
          ChunkTiming t;
          t.count = chunk.count;
          t.round_trip = Nanoseconds(popped - chunk.sent);
          t.serialise = chunk.serialise_ns;
          t.worker_queue = r.queue_ns();
          t.evaluation = r.eval_ns();
          t.reply = r.build_ns();
          t.wake = Nanoseconds(popped - received.at);
          timing_log_->push_back(t);
        }
        if (!chunk.worker.empty()) workers_[chunk.worker].inflight--;
        chunk.worker.clear();
        if (--owner.remaining == 0) Finish(call->first);
      }
    }
  }
  if (!problem_text.empty()) {
    ++stats_.rejected;
    if (forged) ++stats_.forged;
    throttle_.Warning("", "rejected a result from '" + r.worker() + "': " + problem_text);
  }
}

}  // namespace apiary::dds
