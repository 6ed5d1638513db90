#include "planner.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "apiary/app/exit_codes.hpp"
#include "apiary/app/finish_plan.hpp"
#include "apiary/app/result_json.hpp"
#include "apiary/app/run_options.hpp"
#include "apiary/config.hpp"
#include "apiary/dds/binding.hpp"
#include "apiary/dds/cli.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary/dds/farm_evaluator.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/log.hpp"
#include "apiary/refine.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "tracker.hpp"

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::string ApplyFormationRequest(const msg::FormationRequest_& r, Scenario& s,
                                  const RequestLimits& limits) {
  const std::size_t n = s.uavs.size();
  if (r.budget_evaluations() > static_cast<unsigned long long>(limits.max_evaluations)) {
    return "budget_evaluations = " + std::to_string(r.budget_evaluations()) +
           ": must be <= this planner's limit of " + std::to_string(limits.max_evaluations) +
           " (--max-request-evals)";
  }
  if (!r.target_offsets_m().empty()) {
    if (r.target_offsets_m().size() != 3 * n) {
      return "target_offsets_m has " + std::to_string(r.target_offsets_m().size()) +
             " values: must have 3 per UAV (" + std::to_string(3 * n) + ") or none";
    }
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) s.uavs[i].target_offset_m[k] = r.target_offsets_m()[3 * i + k];
    }
  }
  if (r.d_safe_m() > 0) {
    if (!(r.d_safe_m() >= s.d_safe_m)) {
      return "d_safe_m = " + FormatNumber(r.d_safe_m()) + ": must be >= the scenario's " +
             FormatNumber(s.d_safe_m) +
             " m (a request may tighten the separation, never loosen it)";
    }
    s.d_safe_m = r.d_safe_m();
  }
  if (r.d_comm_m() > 0) {
    if (!(r.d_comm_m() <= s.d_comm_m)) {
      return "d_comm_m = " + FormatNumber(r.d_comm_m()) + ": must be <= the scenario's " +
             FormatNumber(s.d_comm_m) + " m (a request may tighten the range, never loosen it)";
    }
    s.d_comm_m = r.d_comm_m();
  }
  if (!r.optimizer().empty()) {
    const auto& all = OptimizerNames();
    if (std::find(all.begin(), all.end(), r.optimizer()) == all.end()) {
      return "optimizer = '" + r.optimizer() + "': not a known optimizer";
    }
  }
  try {
    s.Validate();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class Planner::Impl {
 public:
  Impl(const PlannerOptions& o, Scenario base)
      : o_(o),
        base_(std::move(base)),
        node_({o.domain, ParseNetwork(o.network), o.qos, kPlannerIdentity, o.security}),
        tracker_(base_, o.estimate_window_s) {
    o_.clock.Validate();
    FarmOptions f = o_.farm;
    if (o_.workers_mode == "local")
      f.fallback = FarmOptions::Fallback::kLocal;
    else if (o_.workers_mode == "wait")
      f.fallback = FarmOptions::Fallback::kWait;
    else
      throw std::invalid_argument("--workers = '" + o_.workers_mode + "': must be local or wait");
    f.local_threads = o_.run.ResolveThreads();
    farm_ = std::make_unique<FarmEvaluator>(node_, f);
    status_writer_ = node_.Writer<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedWriter);
    node_.Reader<msg::PlannerStatus_PubSubType>(kStatusTopic, kLatchedReader, &others_status_);
    node_.Reader<msg::FormationRequest_PubSubType>(kRequestTopic, kWorkReader, &requests_);
    for (const UavSpec& u : base_.uavs) {
      auto q = std::make_unique<SampleQueue<msg::UavState_>>();
      node_.Reader<msg::UavState_PubSubType>(StateTopic(u.id), kStateReader, q.get());
      states_[u.id] = std::move(q);
      auto pq = std::make_unique<SampleQueue<msg::ControlPlan_>>();
      node_.Reader<msg::ControlPlan_PubSubType>(PlanTopic(u.id), kLatchedReader, pq.get());
      others_plans_[u.id] = std::move(pq);
      plan_writers_[u.id] =
          node_.Writer<msg::ControlPlan_PubSubType>(PlanTopic(u.id), kLatchedWriter);
    }
  }

  // Once: plan the scenario file's target and return 0 on success. Serve: also answer requests.
  int Run(const std::atomic<bool>& stop) {
    stop_ = &stop;
    // A bad --output fails now, not after the first plan.
    if (!o_.output.empty()) app::CheckOutputPath(o_.output, {o_.scenario, o_.run.preset});
    if (!o_.serve) {
      if (Job(base_, o_.run.seed, o_.run.ResolveOptimizer(Preset()), std::nullopt))
        return app::kExitOk;
      return not_certified_ ? app::kExitNotCertified : app::kExitError;
    }
    Status(kIdle, "serving: waiting for a formation request on " + std::string(kRequestTopic));
    std::fprintf(stderr, "planner: serving formation requests on domain %d\n", o_.domain);
    while (!*stop_) {
      Poll();
      auto r = requests_.Pop(100ms);
      if (!r) continue;
      Scenario s = base_;
      std::string why = ApplyFormationRequest(*r, s, o_.limits);
      if (!why.empty()) {
        ++rejected_;
        std::fprintf(stderr, "planner: rejected formation request %u: %s\n", r->request_id(),
                     why.c_str());
        Status(kFailed,
               "rejected formation request " + std::to_string(r->request_id()) + ": " + why);
        continue;
      }
      std::optional<Budget> budget;
      if (r->budget_evaluations() > 0)
        budget = Budget::Evaluations(static_cast<long long>(r->budget_evaluations()));
      Job(s, r->seed() ? r->seed() : o_.run.seed,
          r->optimizer().empty() ? o_.run.ResolveOptimizer(Preset()) : r->optimizer(), budget);
    }
    return 0;
  }

 private:
  OptimizerPreset Preset() const { return o_.run.ResolvePreset(); }

  void Status(std::uint8_t phase, const std::string& message, const RunResult* r = nullptr,
              int cycle = 0, long long evals = 0, const Objective* best = nullptr,
              double evals_per_s = 0) {
    msg::PlannerStatus_ m;
    m.job_id(job_id_);
    m.phase(phase);
    m.revision(revision_);
    m.revision_wall_s(revision_wall_s_);
    m.manoeuvre_end_sim_time_s(end_s_);
    for (int id : lost_) m.lost_uavs().push_back(static_cast<std::uint32_t>(id));
    for (const UavSpec& u : base_.uavs) m.uav_ids().push_back(static_cast<std::uint32_t>(u.id));
    m.other_planner(other_planner_);
    m.cycle(static_cast<std::uint32_t>(r ? r->cycles : cycle));
    m.evaluations(static_cast<std::uint64_t>(r ? r->evaluations : evals));
    m.evaluations_per_s(evals_per_s);
    m.workers(static_cast<std::uint32_t>(farm_->ready_workers()));
    const Objective* o = r ? &r->best : best;
    if (o) {
      m.best_j(o->J);
      m.best_j1(o->J1);
      m.best_j2(o->J2);
      m.best_j3(o->J3);
      m.best_t_s(o->T);
      m.formation_error_m(o->formation_error_m);
    }
    if (last_certificate_ && phase != kOptimising && phase != kWaitingForStates) {
      m.certificate_passed(last_certificate_->passed());
      m.certified_error_m(last_certificate_->max_terminal_error_m);
      m.certified_min_pair_m(last_certificate_->min_pair_m);
      m.certified_max_pair_m(last_certificate_->max_pair_m);
      m.search_t_s(search_t_);
      if (!o) {
        m.best_j(last_certificate_->objective.J);
        m.best_j1(last_certificate_->objective.J1);
        m.best_j2(last_certificate_->objective.J2);
        m.best_j3(last_certificate_->objective.J3);
        m.best_t_s(last_certificate_->objective.T);
        m.formation_error_m(last_certificate_->max_terminal_error_m);
      }
    }
    m.rejected_samples(rejected_ + farm_->stats().rejected);
    m.resent_chunks(farm_->stats().chunks_resent);
    m.message(message);
    CheckedWrite(status_writer_, &m, "the planner status", throttle_);
  }

  int IndexOf(int id) const {
    for (int i = 0; i < base_.num_uavs(); ++i)
      if (base_.uavs[i].id == id) return i;
    return -1;
  }

  // Drains the states into the tracker, watches liveness and other planners.
  void Poll() {
    for (auto& [id, q] : states_) {
      while (auto received = q->TryPopReceived()) {
        const msg::UavState_* m = &received->data;
        if (const std::string why = CheckState(*m);
            !why.empty() || static_cast<int>(m->uav_id()) != id) {
          ++rejected_;
          throttle_.Warning("", "rejected " + (why.empty() ? "state on UAV " + std::to_string(id) +
                                                                 "'s topic carries uav_id " +
                                                                 std::to_string(m->uav_id())
                                                           : why));
          continue;
        }
        if (const std::string why =
                state_senders_.Check(id, received->writer.guidPrefix, AgentIdentity(id));
            !why.empty()) {
          ++rejected_;
          throttle_.Warning("", "rejected a state for UAV " + std::to_string(id) + ": " + why);
          continue;
        }
        last_rx_[id] = Clock::now();
        tracker_.Add(IndexOf(id),
                     {m->sim_time_s(), StateFromMsg(*m), m->plan_id(), m->phase() == kFlying});
        phase_[id] = m->phase();
        if (lost_.erase(id)) {
          std::fprintf(stderr, "planner: UAV %d is back\n", id);
          Status(following_ ? kRevised : kIdle, "UAV " + std::to_string(id) + " is back");
        }
      }
    }
    // Liveness: only while a job wants the states (or a manoeuvre flies).
    if (watching_) {
      const auto now = Clock::now();
      for (const UavSpec& u : base_.uavs) {
        if (lost_.count(u.id)) continue;
        auto it = last_rx_.find(u.id);
        const auto since = it == last_rx_.end() ? watch_since_ : std::max(it->second, watch_since_);
        if (now - since > std::chrono::duration<double>(o_.liveness_s)) {
          lost_.insert(u.id);
          const double silent = std::chrono::duration<double>(now - since).count();
          std::fprintf(stderr,
                       "planner: UAV %d LOST: no state for %.1f s (liveness deadline %g s)\n", u.id,
                       silent, o_.liveness_s);
          Status(following_ ? kRevised : kWaitingForStates,
                 "UAV " + std::to_string(u.id) + " lost: no state for " + Fmt(silent) +
                     " s (liveness deadline " + Fmt(o_.liveness_s) + " s)");
        }
      }
    }
    // Another planner: its status naming one of our UAVs, or a plan for one of them.
    // Only a participant with the planner's identity (its name, or its certificate's CN
    // with security on) is a planner: anything else sending plans is a forgery the agents
    // refuse, counted here and otherwise ignored (a rogue cannot make this planner stand down).
    auto foreign = [&](const eprosima::fastrtps::rtps::GuidPrefix_t& from,
                       const std::string& what) {
      if (from == node_.prefix()) return;
      std::string who = IdentityOf(node_, from);
      if (who != kPlannerIdentity) {
        ++rejected_;
        throttle_.Warning(
            "", "ignored a sample from '" + who + "' (" + what + "): not a planner's identity");
        return;
      }
      if (other_planner_ != who) {
        std::fprintf(stderr, "planner: warning: another planner on domain %d: '%s' (%s)\n",
                     o_.domain, who.c_str(), what.c_str());
      }
      other_planner_ = who;
      other_seen_ = Clock::now();
    };
    while (auto st = others_status_.TryPopReceived()) {
      bool ours = false;
      for (auto id : st->data.uav_ids()) ours = ours || IndexOf(static_cast<int>(id)) >= 0;
      if (ours) foreign(st->writer.guidPrefix, "its status names our UAVs");
    }
    for (auto& [id, q] : others_plans_) {
      while (auto p = q->TryPopReceived()) {
        foreign(p->writer.guidPrefix, "it sent a plan for UAV " + std::to_string(id));
      }
    }
  }

  bool OtherPlannerNow() const {
    return !other_planner_.empty() && Clock::now() - other_seen_ < 10s;
  }

  // A fresh state from every UAV, or an error naming the missing / stale ones.
  bool CollectStates(const Scenario& s, std::string& error) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(o_.state_timeout_s);
    const auto max_age = std::chrono::duration<double>(o_.state_max_age_s);
    for (;;) {
      Poll();
      const auto now = Clock::now();
      std::string missing, stale;
      for (const UavSpec& u : s.uavs) {
        auto it = last_rx_.find(u.id);
        if (it == last_rx_.end() || !tracker_.Has(IndexOf(u.id)))
          missing += (missing.empty() ? "" : ", ") + std::to_string(u.id);
        else if (now - it->second > max_age)
          stale += (stale.empty() ? "" : ", ") + std::to_string(u.id);
      }
      if (missing.empty() && stale.empty()) return true;
      if (now > deadline || *stop_) {
        error =
            (missing.empty()
                 ? ""
                 : "no state from UAV " + missing + " within " + Fmt(o_.state_timeout_s) + " s") +
            (!missing.empty() && !stale.empty() ? "; " : "") +
            (stale.empty()
                 ? ""
                 : "stale state (older than " + Fmt(o_.state_max_age_s) + " s) from UAV " + stale);
        return false;
      }
      std::this_thread::sleep_for(5ms);
    }
  }

  // Every UAV of `s` predicted to t_s (the tracker); "" or why not.
  // Rounded to 1 mm, 1 um/s and 1 nrad, far below any sensor: the same states give the same
  // problem bit for bit, whichever samples the estimate happened to use.
  std::string PredictAll(Scenario& s, double t_s) {
    auto round = [](double v, double q) { return std::round(v / q) * q; };
    try {
      for (UavSpec& u : s.uavs) {
        UavState p = tracker_.Predict(IndexOf(u.id), t_s);
        p.x = round(p.x, 1e-3);
        p.y = round(p.y, 1e-3);
        p.z = round(p.z, 1e-3);
        p.v = round(p.v, 1e-6);
        p.gamma = round(p.gamma, 1e-9);
        p.chi = round(p.chi, 1e-9);
        u.initial = p;
      }
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  }

  static std::string Fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }

  bool Fail(const std::string& why, std::uint8_t phase = kFailed) {
    std::fprintf(stderr, "planner: job %u failed: %s\n", job_id_, why.c_str());
    Status(phase, why);
    status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    watching_ = false;
    return false;
  }

  std::string ConflictMessage() const {
    return "another planner commands these UAVs: '" + other_planner_ +
           "'; this planner refuses to command them (one planner per formation: the one "
           "already flying a manoeuvre keeps it, two starting together both stop)";
  }

  // Publishes decision vector x of `problem` as revision `revision_` of the job, from
  // t_start: false (nothing sent) unless the messages are ready at least margin_s (wall)
  // before the start, so that they reach the agents before it.
  bool Publish(const FormationProblem& problem, const Eigen::VectorXd& x, double t_start,
               const Certificate& cert, double margin_s) {
    const Scenario& s = problem.scenario();
    const ControlPlan plan = problem.Decode(x);
    const Trajectory predicted = problem.Simulate(x, ReferenceSteps(s, plan.dt_p_s));
    const Trajectory planned = problem.Simulate(x, StepsPerSegment(plan.dt_p_s, s.cptd.max_step_s));
    PlanContext ctx;
    ctx.job_id = job_id_;
    ctx.plan_id = plan_id_ + 1;
    ctx.revision = revision_;
    ctx.start_sim_time_s = t_start;
    ctx.start_unix_time_s = o_.clock.UnixAt(t_start);
    ctx.time_scale = o_.clock.time_scale;
    ctx.certificate = &cert;
    for (int i = 0; i < s.num_uavs(); ++i) {
      const UavState& e = planned.states[i].back();
      const UavState& m = planned.states[s.centre_index].back();
      const auto& off = s.uavs[i].target_offset_m;
      ctx.planned_terminal_error_m.push_back(
          std::hypot(e.x - m.x - off[0], e.y - m.y - off[1], e.z - m.z - off[2]));
    }
    std::vector<msg::ControlPlan_> msgs;
    for (int i = 0; i < s.num_uavs(); ++i) msgs.push_back(PlanToMsg(problem, x, i, predicted, ctx));
    if (UnixNow() > o_.clock.UnixAt(t_start) - margin_s) return false;
    ++plan_id_;
    for (int i = 0; i < s.num_uavs(); ++i) {
      if (!CheckedWrite(plan_writers_[s.uavs[i].id], &msgs[i], "a plan", throttle_)) {
        log::Error("the plan of UAV " + std::to_string(s.uavs[i].id) + " was not sent");
      }
      TimedPlan tp{ctx.plan_id, t_start, plan.dt_p_s, plan.controls[i]};
      tracker_.AddPlan(IndexOf(s.uavs[i].id), tp);
      if (static_cast<int>(current_.size()) <= i) current_.resize(i + 1);
      current_[i] = tp;
    }
    end_s_ = t_start + plan.duration_s();
    return true;
  }

  bool Job(Scenario s, std::uint64_t seed, const std::string& optimizer,
           std::optional<Budget> budget_override) {
    ++job_id_;
    revision_ = 0;
    revision_wall_s_ = 0;
    end_s_ = 0;
    following_ = false;
    last_certificate_.reset();
    watching_ = true;
    watch_since_ = Clock::now();
    Poll();
    if (OtherPlannerNow()) return Fail(ConflictMessage(), kConflict);
    Status(kWaitingForStates,
           "waiting for the states of " + std::to_string(s.num_uavs()) + " UAVs");
    std::string error;
    if (!CollectStates(s, error)) return Fail(error);
    // The plan starts --deadline-s from now (or at --start-at-s); the UAVs are planned from
    // where they will be then.
    const double t_start =
        o_.start_at_s ? *o_.start_at_s : o_.clock.Now() + o_.deadline_s * o_.clock.time_scale;
    const double deadline_s = (t_start - o_.clock.Now()) / o_.clock.time_scale;
    if (deadline_s < 0.05) {
      return Fail("--start-at-s = " + Fmt(t_start) + ": only " + Fmt(deadline_s) +
                  " wall s ahead when the states were in: too late to plan");
    }
    const auto wall_deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(deadline_s));
    if (const std::string why = PredictAll(s, t_start); !why.empty()) {
      // A UAV flying a plan this planner did not send: usually another planner's, whose
      // status may be a moment behind its plans.
      for (int k = 0; k < 100 && !OtherPlannerNow(); ++k) {
        Poll();
        std::this_thread::sleep_for(10ms);
      }
      if (OtherPlannerNow()) return Fail(ConflictMessage() + " (" + why + ")", kConflict);
      return Fail("cannot predict the UAVs to the plan's start: " + why);
    }
    std::unique_ptr<FormationProblem> problem;
    try {
      problem = std::make_unique<FormationProblem>(s, o_.run.ResolveKernel());
    } catch (const std::exception& e) {
      return Fail(std::string("the agents' states do not make a valid problem: ") + e.what());
    }
    farm_->SetProblem(*problem, job_id_);
    if (o_.min_workers > 0) {
      const int have = farm_->WaitForWorkers(
          o_.min_workers, std::chrono::milliseconds(static_cast<long>(o_.worker_wait_s * 1000)));
      if (have < o_.min_workers) {
        std::fprintf(stderr, "planner: only %d of --min-workers %d ready after %.1f s; going on\n",
                     have, o_.min_workers, o_.worker_wait_s);
      }
    }
    OptimizerPreset preset = Preset();
    Budget budget = budget_override.value_or(o_.run.ResolveBudget(preset));
    app::FitGaHorizon(preset.settings, budget);
    // Anytime: the search stops at 45% of the time left to the deadline and the refinement
    // at 85%, leaving the rest for the certificate and the publication (docs/closed-loop.md).
    const auto left = wall_deadline - Clock::now();
    budget.stop_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(0.45 * left);
    const auto refine_stop =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(0.85 * left);
    std::fprintf(stderr,
                 "planner: job %u: %s on %s (D = %d), seed %llu, %d worker(s) ready; the plan "
                 "starts at t = %.3f s (in %.1f s)\n",
                 job_id_, optimizer.c_str(), s.name.c_str(), problem->dimension(),
                 static_cast<unsigned long long>(seed), farm_->ready_workers(), t_start,
                 deadline_s);
    const auto t0 = Clock::now();
    auto last_status = t0 - 1s;
    int search_cycle = 0;
    long long search_evals = 0;
    std::mutex stage_mutex;
    // Global searches through the farm, then each start refined (on this host's cores: the
    // workers are idle by then) and certified; the plan is the best certified start.
    app::PipelineResult pr;
    try {
      const app::ConstructMode construct = o_.run.ResolveConstruct(s.num_uavs());
      pr = app::PlanWithStarts(
          *problem, optimizer, preset.settings, *farm_, budget, seed,
          o_.run.ResolveStarts(construct), o_.refine,
          static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
          [&](const TracePoint& p) {
            const auto now = Clock::now();
            search_cycle = p.cycle;
            search_evals = p.evaluations;
            if (now - last_status < 100ms) return;
            last_status = now;
            Poll();
            const double el = std::chrono::duration<double>(now - t0).count();
            Status(kOptimising, "optimising: search", nullptr, p.cycle, p.evaluations, &p.best,
                   el > 0 ? static_cast<double>(p.evaluations) / el : 0);
          },
          refine_stop, construct,
          [&](const app::StageEvent& e) {
            // The stages on the status topic too (from the refinement's threads: the
            // writer is thread-safe and this thread waits for them meanwhile).
            if (e.stage == app::StageEvent::Stage::kDone ||
                e.stage == app::StageEvent::Stage::kSearch)
              return;
            std::lock_guard<std::mutex> lock(stage_mutex);
            Status(kOptimising,
                   std::string("optimising: ") + (e.fallback ? "second try, " : "") +
                       app::StageName(e.stage) + ", " + std::to_string(e.done) + " of " +
                       std::to_string(e.total) + " starts done",
                   nullptr, search_cycle, search_evals);
          });
    } catch (const std::exception& e) {
      return Fail(e.what());
    }
    const double planning_s = std::chrono::duration<double>(Clock::now() - t0).count();
    RunResult r = pr.run;
    const app::FinishedPlan& fin = pr.plan;
    const Certificate& cert = fin.certificate;
    const Eigen::VectorXd& x = fin.x;
    Poll();
    if (OtherPlannerNow()) return Fail(ConflictMessage(), kConflict);
    revision_ = 1;
    if (!Publish(*problem, x, t_start, cert, 0.05)) {
      const double late = UnixNow() - o_.clock.UnixAt(t_start);
      return Fail("missed its deadline: the plan was ready " + Fmt(late + deadline_s) +
                  " s after the states, its start was " + Fmt(deadline_s) +
                  " s after them (raise --deadline-s or lower the budget)");
    }
    std::printf("planner: %s\n", app::VerdictLine(s, cert).c_str());
    if (!cert.passed())
      std::printf("%s", app::FailureHints(s, cert, x, pr.constructed > 0).c_str());
    std::printf("%s", app::DescribeFinishedPlan(s, fin).c_str());
    if (r.cut) {
      std::printf(
          "planner: the search was cut by the deadline after %lld evaluations (%d starts)\n",
          r.evaluations, pr.starts_run);
    }
    std::printf("planner: planned in %.2f s: search %.2f s, refinement and certificates %.2f s\n",
                planning_s, r.wall_s, planning_s - r.wall_s);
    r.best = cert.objective;  // what the status and the summary report: the certified plan
    r.best_x = x;
    last_certificate_ = cert;
    search_t_ = fin.search.T;
    const double eps = r.wall_s > 0 ? static_cast<double>(r.evaluations) / r.wall_s : 0;
    const FarmStats& fs = farm_->stats();
    std::string used;
    for (const auto& w : fs.workers_used) used += (used.empty() ? "" : ",") + w;
    if (cert.passed()) {
      Status(kDone,
             "plan " + std::to_string(plan_id_) +
                 " published, certificate passed; workers used: " + (used.empty() ? "none" : used),
             &r, 0, 0, nullptr, eps);
    } else {
      // Published so that every station sees it, marked failed: agents refuse it.
      Status(kFailed,
             "plan " + std::to_string(plan_id_) + " FAILED its certificate: " + cert.failure(s), &r,
             0, 0, nullptr, eps);
    }
    std::printf(
        "planner: job %u done: T = %.3f s, J = %.6g (J1 %.6g, J2 %.6g, J3 %.6g), certificate %s, "
        "formation error %.4g m (%s)\n",
        job_id_, r.best.T, r.best.J, r.best.J1, r.best.J2, r.best.J3,
        cert.passed() ? "passed" : "FAILED", cert.max_terminal_error_m,
        cert.passed() ? "certified" : "NOT CERTIFIED");
    std::printf(
        "planner: %lld evaluations in %.2f s (%.0f/s); chunks %llu to workers, %llu local, %llu "
        "by the planner, %llu re-sent, %llu duplicate; rejected samples %llu (forged results "
        "%llu); worker restarts %llu; workers used: %s\n",
        r.evaluations, r.wall_s, eps, static_cast<unsigned long long>(fs.chunks_sent),
        static_cast<unsigned long long>(fs.chunks_local),
        static_cast<unsigned long long>(fs.chunks_helped),
        static_cast<unsigned long long>(fs.chunks_resent),
        static_cast<unsigned long long>(fs.duplicates),
        static_cast<unsigned long long>(rejected_ + fs.rejected),
        static_cast<unsigned long long>(fs.forged), static_cast<unsigned long long>(fs.restarts),
        used.empty() ? "none" : used.c_str());
    std::fflush(stdout);
    if (!cert.passed()) {
      std::fprintf(stderr, "planner: job %u: plan NOT CERTIFIED: %s\n", job_id_,
                   cert.failure(s).c_str());
      not_certified_ = true;
      watching_ = false;
      return false;
    }
    if (!o_.output.empty()) {
      app::PlanMetadata meta{o_.scenario, budget, farm_->ready_workers()};
      meta.optimizer = optimizer;
      meta.preset = o_.run.preset;
      meta.seed = seed;
      meta.construct = o_.run.construct;
      meta.pipeline = &pr;
      app::WriteJsonFile(o_.output, app::PlanToJson(*problem, r, meta, &fin));
    }
    if (!o_.follow) {
      for (auto& [id, w] : plan_writers_)
        w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
      status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
      watching_ = false;
      return true;
    }
    const bool ok = Follow(s);
    watching_ = false;
    return ok;
  }

  // The receding horizon: revisions at segment boundaries, the first at least
  // --replan-period-s after the previous one, until the manoeuvre ends; then the arrivals.
  // Liveness reported throughout.
  bool Follow(const Scenario& s) {
    following_ = true;
    const double period = o_.replan_period_s, lead = o_.revision_deadline_s * o_.clock.time_scale;
    double last_rev = current_.front().start_s;
    int skipped = 0;
    double worst_rev_wall = 0;
    std::optional<double> next;  // the boundary of the next revision
    while (!*stop_) {
      Poll();
      const double now = o_.clock.Now();
      if (now >= end_s_) break;
      if (period > 0 && !next) {
        // The current revision's segment boundaries ahead: the first that is far enough
        // from the last revision, from now (the planning lead) and from the end.
        const TimedPlan& p = current_.front();
        for (std::size_t k = 1; k < p.controls.size(); ++k) {
          const double b = p.start_s + p.dt_p_s * static_cast<double>(k);
          if (b >= last_rev + period - 1e-9 && b - now >= lead &&
              end_s_ - b >= o_.min_remaining_s) {
            next = b;
            break;
          }
        }
        if (!next) next = std::numeric_limits<double>::infinity();  // none left
      }
      if (next && std::isfinite(*next) && now >= *next - lead) {
        const std::string why = Revise(s, *next);
        if (!why.empty()) {
          ++skipped;
          std::fprintf(stderr, "planner: revision at t = %.3f s skipped: %s\n", *next, why.c_str());
          Status(kRevised, "revision at t = " + Fmt(*next) + " s skipped: " + why);
        } else {
          worst_rev_wall = std::max(worst_rev_wall, revision_wall_s_);
        }
        last_rev = *next;
        next.reset();
      }
      std::this_thread::sleep_for(2ms);
    }
    if (*stop_) return true;
    // Arrivals: every live UAV's "arrived" state, within 5 s.
    const auto give_up = Clock::now() + 5s;
    for (;;) {
      Poll();
      std::string waiting;
      for (const UavSpec& u : s.uavs) {
        if (lost_.count(u.id)) continue;
        if (phase_[u.id] != kArrivedPhase)
          waiting += (waiting.empty() ? "" : ", ") + std::to_string(u.id);
      }
      if (waiting.empty() || Clock::now() > give_up || *stop_) break;
      std::this_thread::sleep_for(5ms);
    }
    std::string lost;
    for (int id : lost_) lost += (lost.empty() ? "" : ", ") + std::to_string(id);
    const std::string msg = "manoeuvre of job " + std::to_string(job_id_) +
                            " complete at t = " + Fmt(end_s_) + " s: " + std::to_string(revision_) +
                            " revision" + (revision_ == 1 ? "" : "s") + " (" +
                            std::to_string(skipped) + " skipped), slowest " + Fmt(worst_rev_wall) +
                            " s" + (lost.empty() ? "" : "; lost UAVs: " + lost);
    std::printf("planner: %s\n", msg.c_str());
    std::fflush(stdout);
    Status(kComplete, msg);
    status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    following_ = false;
    return true;
  }

  // One revision from the current revision's segment boundary t_r: the segments left (split
  // to use up to n_p), warm-started with the current controls (exactly the current plan from
  // there), repaired and shortened from the UAVs' states predicted to t_r. "" when
  // published, else why not.
  std::string Revise(const Scenario& job, double t_r) {
    const auto w0 = Clock::now();
    if (!lost_.empty()) return "a UAV is lost (revisions resume when it is back)";
    if (OtherPlannerNow()) {
      Status(kRevised, "another planner '" + other_planner_ +
                           "' sends plans for these UAVs; this planner keeps its manoeuvre");
    }
    Scenario s = job;
    if (const std::string why = PredictAll(s, t_r); !why.empty()) return why;
    const TimedPlan& p = current_.front();
    const auto k = static_cast<std::size_t>(std::llround((t_r - p.start_s) / p.dt_p_s));
    if (k < 1 || k >= p.controls.size()) return "t is not a boundary inside the current plan";
    // The m segments left, each split into q equal ones with the same control (q m <= n_p):
    // the same flight exactly, with more controls to correct it near the end.
    const int m = static_cast<int>(p.controls.size() - k);
    int q = std::max(1, job.cptd.segments / m);
    while (q > 1 && p.dt_p_s / q < job.cptd.dt_min_s) --q;
    s.cptd.segments = m * q;
    ControlPlan warm;
    warm.dt_p_s = p.dt_p_s / q;
    for (int i = 0; i < s.num_uavs(); ++i) {
      std::vector<Control> c;
      for (std::size_t j = k; j < current_[i].controls.size(); ++j)
        c.insert(c.end(), static_cast<std::size_t>(q), current_[i].controls[j]);
      warm.controls.push_back(std::move(c));
    }
    std::unique_ptr<FormationProblem> problem;
    try {
      problem = std::make_unique<FormationProblem>(s, o_.run.ResolveKernel());
    } catch (const std::exception& e) {
      return std::string("the predicted states do not make a valid problem: ") + e.what();
    }
    // A repair at the time left (no shortening: a least-time plan has its controls at their
    // bounds and no authority left to correct the next disturbance), bounded by the
    // revision's deadline. A repair that fails is retried with a little more time.
    RefineSettings rs = app::RefineSettingsFor(s);
    rs.max_steps = 0;
    rs.stop_at = w0 + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(0.6 * (o_.clock.UnixAt(t_r) - UnixNow())));
    RefineResult rr;
    Certificate cert;
    for (const double stretch : {1.0, 1.02, 1.05, 1.1}) {
      ControlPlan w = warm;
      w.dt_p_s *= stretch;
      if (w.dt_p_s > s.cptd.dt_max_s) break;
      rr = Refine(s, problem->Encode(w), rs);
      cert = Certify(s, rr.x);
      if (cert.passed() || Clock::now() >= *rs.stop_at) break;
    }
    revision_wall_s_ = std::chrono::duration<double>(Clock::now() - w0).count();
    if (!cert.passed()) {
      return "its certificate failed (" + cert.failure(s) + "; refinement: " + rr.status +
             ", start error " + Fmt(rr.start_formation_error_m) + " m, " +
             std::to_string(s.cptd.segments) + " segments); the swarm flies revision " +
             std::to_string(revision_);
    }
    ++revision_;
    if (!Publish(*problem, rr.x, t_r, cert, std::max(0.02, 0.1 * o_.revision_deadline_s))) {
      --revision_;
      const double late = UnixNow() - o_.clock.UnixAt(t_r);
      return (late >= 0 ? "missed its start by " + Fmt(late) + " s"
                        : "was ready only " + Fmt(-late) +
                              " s before its start, less than the lead its publication needs") +
             " (took " + Fmt(revision_wall_s_) + " s; raise --revision-deadline-s)";
    }
    last_certificate_ = cert;
    std::fprintf(stderr,
                 "planner: revision %u from t = %.3f s: %d segment%s, T = %.3f s left, start "
                 "error %.3g m -> certified %.3g m, %d LM iterations, %.3f s\n",
                 revision_, t_r, s.cptd.segments, s.cptd.segments == 1 ? "" : "s", end_s_ - t_r,
                 rr.start_formation_error_m, cert.max_terminal_error_m, rr.lm_iterations,
                 revision_wall_s_);
    Status(kRevised, "revision " + std::to_string(revision_) + " published from t = " + Fmt(t_r) +
                         " s, certificate passed");
    return "";
  }

  const std::atomic<bool>* stop_ = nullptr;
  PlannerOptions o_;
  Scenario base_;
  // Listeners first: they must outlive the readers that node_ owns.
  std::map<int, std::unique_ptr<SampleQueue<msg::UavState_>>> states_;
  std::map<int, std::unique_ptr<SampleQueue<msg::ControlPlan_>>> others_plans_;
  SampleQueue<msg::PlannerStatus_> others_status_;
  SampleQueue<msg::FormationRequest_> requests_;
  Node node_;
  SenderBinding state_senders_{node_};  // by UAV id: the agent publishing its state
  std::unique_ptr<FarmEvaluator> farm_;
  eprosima::fastdds::dds::DataWriter* status_writer_ = nullptr;
  std::map<int, eprosima::fastdds::dds::DataWriter*> plan_writers_;
  StateTracker tracker_;
  // Job ids are unique across planner restarts (a worker may still hold an older
  // planner's problem): they start from a value drawn from the clock and the pid.
  std::uint32_t job_id_ =
      static_cast<std::uint32_t>((static_cast<std::uint64_t>(UnixNow() * 1000.0) * 7919u +
                                  static_cast<std::uint64_t>(getpid())) %
                                 1000000000u * 2u);
  std::uint32_t plan_id_ = job_id_;
  std::uint32_t revision_ = 0;
  double revision_wall_s_ = 0, end_s_ = 0;
  std::vector<TimedPlan> current_;  // per UAV index: the plan of the latest revision
  std::uint64_t rejected_ = 0;
  apiary::log::Throttle throttle_;
  std::optional<Certificate> last_certificate_;  // of this job's plan, once finished
  bool not_certified_ = false;  // a job's plan failed its certificate (exit code 3 once)
  double search_t_ = 0;
  std::map<int, Clock::time_point> last_rx_;
  std::map<int, std::uint8_t> phase_;
  std::set<int> lost_;
  bool watching_ = false, following_ = false;
  Clock::time_point watch_since_;
  std::string other_planner_;
  Clock::time_point other_seen_;
};

Planner::Planner(const PlannerOptions& o, Scenario base)
    : impl_(std::make_unique<Impl>(o, std::move(base))) {}
Planner::~Planner() = default;
int Planner::Run(const std::atomic<bool>& stop) { return impl_->Run(stop); }

void RegisterPlannerOptions(CLI::App& app, PlannerOptions& o) {
  app.add_option("--scenario", o.scenario, "Scenario YAML (UAVs, target, constraints)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  apiary::dds::AddConnectionOptions(app, o.network, o.qos, o.security);
  o.run.Register(app);
  app.add_option("--workers", o.workers_mode, "With no live worker: local (evaluate here) or wait")
      ->check(CLI::IsMember({"local", "wait"}))
      ->capture_default_str();
  app.add_option("--min-workers", o.min_workers,
                 "Wait (up to --worker-wait-s) for this many workers before optimising")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  app.add_option("--worker-wait-s", o.worker_wait_s, "See --min-workers")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--state-timeout-s", o.state_timeout_s, "How long to wait for every UAV's state")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--state-max-age-s", o.state_max_age_s, "A state older than this is stale")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  apiary::dds::AddClockOptions(app, o.clock);
  app.add_option("--deadline-s", o.deadline_s,
                 "Wall seconds from having the states to the plan's start: the search stops "
                 "in time and the best certified plan is published before it")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  app.add_option("--replan-period-s", o.replan_period_s,
                 "Revise a flying manoeuvre at the first segment boundary this many simulated "
                 "seconds after the previous revision (0: open loop)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--revision-deadline-s", o.revision_deadline_s,
                 "Wall seconds a revision is planned ahead of its start")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  app.add_option("--min-remaining-s", o.min_remaining_s,
                 "No revision when less than this much simulated time of the manoeuvre is left")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--estimate-window-s", o.estimate_window_s,
                 "Simulated seconds of published states each UAV's estimate smooths over (0: "
                 "the latest only)")
      ->check(CLI::Range(0.0, 1e4))
      ->capture_default_str();
  app.add_option("--liveness-s", o.liveness_s,
                 "Wall seconds without a UAV's state before the planner reports it lost")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  app.add_option_function<double>(
         "--start-at-s", [&o](double t) { o.start_at_s = t; },
         "Start the first plan at this simulated time instead of --deadline-s from the states")
      ->check(CLI::Range(-1e12, 1e12));
  app.add_option("--follow", o.follow,
                 "After publishing, follow the manoeuvre to its end (revisions, liveness, "
                 "arrivals); false: exit (or serve) at once")
      ->capture_default_str();
  app.add_option("--max-request-evals", o.limits.max_evaluations,
                 "The largest evaluation budget a formation request may ask for")
      ->check(CLI::Range(1LL, 1000000000000LL))
      ->capture_default_str();
  app.add_option("--refine", o.refine,
                 "Local refinement (least time) on the accurate model after the global search")
      ->capture_default_str();
  app.add_flag("--serve", o.serve, "Keep running and plan on formation requests (no initial plan)");
  app.add_option("--output,-o", o.output, "Write the plan file (docs/plan-format.md)");
  app.add_option("--chunk-size", o.farm.chunk_size, "At most this many candidates per batch sample")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app.add_option("--planner-helps", o.farm.planner_helps,
                 "Evaluate chunks here while waiting for the workers' replies (self-balancing; "
                 "for a planner with cores the workers do not use, docs/dds.md)")
      ->capture_default_str();
  app.add_option("--chunk-timeout-s", o.farm.chunk_timeout_s,
                 "Re-send a chunk not answered in this time")
      ->check(CLI::Range(0.01, 3600.0))
      ->capture_default_str();
  app.add_option("--worker-timeout-s", o.farm.worker_timeout_s, "A worker silent this long is gone")
      ->check(CLI::Range(0.1, 3600.0))
      ->capture_default_str();
  app.add_option("--wait-for-workers-s", o.farm.wait_for_workers_s,
                 "--workers wait: give up after this long")
      ->check(CLI::Range(0.1, 36000.0))
      ->capture_default_str();
}

}  // namespace apiary::service
