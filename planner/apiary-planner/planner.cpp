#include "planner.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <thread>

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
#include "apiary_msgsPubSubTypes.h"

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {
double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
}  // namespace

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
        node_({o.domain, ParseNetwork(o.network), o.qos, kPlannerIdentity, o.security}) {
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
    node_.Reader<msg::FormationRequest_PubSubType>(kRequestTopic, kWorkReader, &requests_);
    for (const UavSpec& u : base_.uavs) {
      auto q = std::make_unique<SampleQueue<msg::UavState_>>();
      node_.Reader<msg::UavState_PubSubType>(StateTopic(u.id), kStateReader, q.get());
      states_[u.id] = std::move(q);
      plan_writers_[u.id] =
          node_.Writer<msg::ControlPlan_PubSubType>(PlanTopic(u.id), kLatchedWriter);
    }
  }

  // Once: plan the scenario file's target and return 0 on success. Serve: also answer requests.
  int Run(const std::atomic<bool>& stop) {
    stop_ = &stop;
    // A bad --output fails now, not after the first plan.
    if (!o_.output.empty()) app::CheckOutputPath(o_.output, {o_.scenario, o_.run.preset});
    if (!o_.serve)
      return Job(base_, o_.run.seed, o_.run.ResolveOptimizer(Preset()), std::nullopt) ? 0 : 1;
    Status(kIdle, "serving: waiting for a formation request on " + std::string(kRequestTopic));
    std::fprintf(stderr, "planner: serving formation requests on domain %d\n", o_.domain);
    while (!*stop_) {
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
    if (last_certificate_ && (phase == kDone || phase == kFailed) && r) {
      m.certificate_passed(last_certificate_->passed());
      m.certified_error_m(last_certificate_->max_terminal_error_m);
      m.certified_min_pair_m(last_certificate_->min_pair_m);
      m.certified_max_pair_m(last_certificate_->max_pair_m);
      m.search_t_s(search_t_);
    }
    m.rejected_samples(rejected_ + farm_->stats().rejected);
    m.resent_chunks(farm_->stats().chunks_resent);
    m.message(message);
    status_writer_->write(&m);
  }

  // Fresh states from every UAV, or an error naming the missing / stale ones.
  bool CollectStates(Scenario& s, std::string& error) {
    struct Last {
      msg::UavState_ m;
      Clock::time_point at;
    };
    std::map<int, Last> last;
    std::map<int, std::uint32_t> flying;  // UAVs seen flying a plan, and which
    const auto deadline = Clock::now() + std::chrono::duration<double>(o_.state_timeout_s);
    const auto max_age = std::chrono::duration<double>(o_.state_max_age_s);
    for (;;) {
      for (auto& [id, q] : states_) {
        while (auto received = q->TryPopReceived()) {
          const msg::UavState_* m = &received->data;
          if (const std::string why = CheckState(*m);
              !why.empty() || static_cast<int>(m->uav_id()) != id) {
            ++rejected_;
            throttle_.Warning(
                "", "rejected " +
                        (why.empty() ? "state on UAV " + std::to_string(id) +
                                           "'s topic carries uav_id " + std::to_string(m->uav_id())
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
          if (m->phase() == kFlying) {
            flying[id] = m->plan_id();
            continue;  // a moving UAV's state is no start for a new plan
          }
          flying.erase(id);
          last[id] = {*m, Clock::now()};
        }
      }
      const auto now = Clock::now();
      std::string missing, stale;
      for (const UavSpec& u : s.uavs) {
        auto it = last.find(u.id);
        if (it == last.end() && flying.count(u.id)) {
          missing += (missing.empty() ? "" : ", ") + std::to_string(u.id) + " (still flying plan " +
                     std::to_string(flying[u.id]) + ")";
        } else if (it == last.end()) {
          missing += (missing.empty() ? "" : ", ") + std::to_string(u.id);
        } else if (now - it->second.at > max_age)
          stale += (stale.empty() ? "" : ", ") + std::to_string(u.id);
      }
      if (missing.empty() && stale.empty()) break;
      if (now > deadline || *stop_) {
        error = (missing.empty() ? ""
                                 : "no holding state from UAV " + missing + " within " +
                                       Fmt(o_.state_timeout_s) + " s") +
                (!missing.empty() && !stale.empty() ? "; " : "") +
                (stale.empty() ? ""
                               : "stale state (older than " + Fmt(o_.state_max_age_s) +
                                     " s) from UAV " + stale);
        return false;
      }
      std::this_thread::sleep_for(10ms);
    }
    for (UavSpec& u : s.uavs) u.initial = StateFromMsg(last[u.id].m);
    return true;
  }

  static std::string Fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }

  bool Fail(const std::string& why) {
    std::fprintf(stderr, "planner: job %u failed: %s\n", job_id_, why.c_str());
    Status(kFailed, why);
    status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    return false;
  }

  bool Job(Scenario s, std::uint64_t seed, const std::string& optimizer,
           std::optional<Budget> budget_override) {
    ++job_id_;
    last_certificate_.reset();
    Status(kWaitingForStates,
           "waiting for the states of " + std::to_string(s.num_uavs()) + " UAVs");
    std::string error;
    if (!CollectStates(s, error)) return Fail(error);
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
    const Budget budget = budget_override.value_or(o_.run.ResolveBudget(preset));
    app::FitGaHorizon(preset.settings, budget);
    // A bad optimiser name or setting fails the job from PlanWithStarts (MakeOptimizer).
    std::fprintf(stderr, "planner: job %u: %s on %s (D = %d), seed %llu, %d worker(s) ready\n",
                 job_id_, optimizer.c_str(), s.name.c_str(), problem->dimension(),
                 static_cast<unsigned long long>(seed), farm_->ready_workers());
    const auto t0 = Clock::now();
    auto last_status = t0 - 1s;
    // Global searches through the farm, then each start refined (on this host's cores: the
    // workers are idle by then) and certified; the plan is the best certified start.
    app::PipelineResult pr;
    try {
      pr = app::PlanWithStarts(
          *problem, optimizer, preset.settings, *farm_, budget, seed, o_.run.starts, o_.refine,
          static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
          [&](const TracePoint& p) {
            const auto now = Clock::now();
            if (now - last_status < 100ms) return;
            last_status = now;
            const double el = std::chrono::duration<double>(now - t0).count();
            Status(kOptimising, "optimising", nullptr, p.cycle, p.evaluations, &p.best,
                   el > 0 ? static_cast<double>(p.evaluations) / el : 0);
          });
    } catch (const std::exception& e) {
      return Fail(e.what());
    }
    RunResult r = pr.run;
    const app::FinishedPlan& fin = pr.plan;
    const Certificate& cert = fin.certificate;
    const Eigen::VectorXd& x = fin.x;
    const Trajectory predicted = problem->Simulate(x, ReferenceSteps(s, problem->Decode(x).dt_p_s));
    const Trajectory planned =
        problem->Simulate(x, StepsPerSegment(problem->Decode(x).dt_p_s, s.cptd.max_step_s));
    PlanContext ctx;
    ctx.job_id = job_id_;
    ctx.plan_id = job_id_;
    ctx.start_sim_time_s = 0;
    ctx.start_unix_time_s = UnixNow() + o_.start_delay_s;
    ctx.time_scale = o_.time_scale;
    ctx.certificate = &cert;
    for (int i = 0; i < s.num_uavs(); ++i) {
      const UavState& e = planned.states[i].back();
      const UavState& m = planned.states[s.centre_index].back();
      const auto& off = s.uavs[i].target_offset_m;
      ctx.planned_terminal_error_m.push_back(
          std::hypot(e.x - m.x - off[0], e.y - m.y - off[1], e.z - m.z - off[2]));
    }
    for (int i = 0; i < s.num_uavs(); ++i) {
      msg::ControlPlan_ m = PlanToMsg(*problem, x, i, predicted, ctx);
      plan_writers_[s.uavs[i].id]->write(&m);
    }
    std::printf("%s", app::DescribeFinishedPlan(s, fin).c_str());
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
             "plan " + std::to_string(job_id_) +
                 " published, certificate passed; workers used: " + (used.empty() ? "none" : used),
             &r, 0, 0, nullptr, eps);
    } else {
      // Published so that every station sees it, marked failed: agents refuse it.
      Status(kFailed,
             "plan " + std::to_string(job_id_) + " FAILED its certificate: " + cert.failure(s), &r,
             0, 0, nullptr, eps);
    }
    std::printf(
        "planner: job %u done: T = %.3f s, J = %.6g (J1 %.6g, J2 %.6g, J3 %.6g), certificate %s, "
        "formation error %.4g m (certified)\n",
        job_id_, r.best.T, r.best.J, r.best.J1, r.best.J2, r.best.J3,
        cert.passed() ? "passed" : "FAILED", cert.max_terminal_error_m);
    std::printf(
        "planner: %lld evaluations in %.2f s (%.0f/s); chunks %llu to workers, %llu local, %llu "
        "re-sent, %llu duplicate; rejected samples %llu (forged results %llu); worker restarts "
        "%llu; workers used: %s\n",
        r.evaluations, r.wall_s, eps, static_cast<unsigned long long>(fs.chunks_sent),
        static_cast<unsigned long long>(fs.chunks_local),
        static_cast<unsigned long long>(fs.chunks_resent),
        static_cast<unsigned long long>(fs.duplicates),
        static_cast<unsigned long long>(rejected_ + fs.rejected),
        static_cast<unsigned long long>(fs.forged), static_cast<unsigned long long>(fs.restarts),
        used.empty() ? "none" : used.c_str());
    std::fflush(stdout);
    if (!cert.passed())
      std::fprintf(stderr, "planner: job %u: plan FAILED its certificate: %s\n", job_id_,
                   cert.failure(s).c_str());
    if (!o_.output.empty()) {
      app::WriteJsonFile(
          o_.output,
          app::PlanToJson(*problem, r, {o_.scenario, budget, farm_->ready_workers()}, &fin));
    }
    for (auto& [id, w] : plan_writers_)
      w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    status_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    return cert.passed();
  }

  const std::atomic<bool>* stop_ = nullptr;
  PlannerOptions o_;
  Scenario base_;
  // Listeners first: they must outlive the readers that node_ owns.
  std::map<int, std::unique_ptr<SampleQueue<msg::UavState_>>> states_;
  SampleQueue<msg::FormationRequest_> requests_;
  Node node_;
  SenderBinding state_senders_{node_};  // by UAV id: the agent publishing its state
  std::unique_ptr<FarmEvaluator> farm_;
  eprosima::fastdds::dds::DataWriter* status_writer_ = nullptr;
  std::map<int, eprosima::fastdds::dds::DataWriter*> plan_writers_;
  // Job ids are unique across planner restarts (a worker may still hold an older
  // planner's problem): they start from a value drawn from the clock and the pid.
  std::uint32_t job_id_ =
      static_cast<std::uint32_t>((static_cast<std::uint64_t>(UnixNow() * 1000.0) * 7919u +
                                  static_cast<std::uint64_t>(getpid())) %
                                 1000000000u * 2u);
  std::uint64_t rejected_ = 0;
  apiary::log::Throttle throttle_;
  std::optional<Certificate> last_certificate_;  // of this job's plan, once finished
  double search_t_ = 0;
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
  app.add_option("--time-scale", o.time_scale, "Simulated seconds per wall second for the agents")
      ->check(CLI::Range(0.01, 10000.0))
      ->capture_default_str();
  app.add_option("--start-delay-s", o.start_delay_s,
                 "Wall seconds between publishing the plan and its start")
      ->check(CLI::Range(0.0, 3600.0))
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
