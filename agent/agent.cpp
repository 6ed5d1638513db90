#include "agent.hpp"

#include "apiary/certificate.hpp"
#include "apiary/check.hpp"
#include "apiary/dds/binding.hpp"
#include "apiary/dds/cli.hpp"
#include "apiary/log.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "flight.hpp"

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;

void AddDisturbanceOptions(CLI::App& app, agent::Disturbances& d) {
  auto* level = app.add_option_function<std::string>(
      "--disturbance",
      [&d](const std::string& name) {
        const std::uint64_t seed = d.seed;
        d = agent::Disturbances::Level(name);
        d.seed = seed;
      },
      "A disturbance level: none, moderate or strong (docs/closed-loop.md); the options below "
      "override its values");
  level->check(CLI::IsMember({"none", "moderate", "strong"}));
  app.add_option("--wind-mps", d.wind_mps, "Constant wind speed (m/s)");
  app.add_option("--wind-towards-deg", d.wind_towards_deg,
                 "Direction the wind blows towards (deg from +x towards +y)");
  app.add_option("--gust-mps", d.gust_mps, "Gusts: standard deviation per horizontal axis (m/s)");
  app.add_option("--gust-tau-s", d.gust_tau_s, "Gusts: correlation time (simulated s)");
  app.add_option("--drag-error", d.drag_error, "True drag = nominal x (1 + this)");
  app.add_option("--thrust-error", d.thrust_error, "True thrust = commanded x (1 + this)");
  app.add_option("--location-error-m", d.location_error_m,
                 "Noise on the published position: standard deviation per axis (m)");
  app.add_option("--delay-s", d.delay_s, "Publish each state sample this late (simulated s)");
  app.add_option("--drop", d.drop, "Probability that a state sample is not published");
  app.add_option("--disturbance-seed", d.seed, "Seed of the gusts, the noise and the drops")
      ->capture_default_str();
}

class Agent::Impl {
 public:
  Impl(const AgentOptions& o, const Scenario& s)
      : o_(o),
        s_(s),
        node_({o.domain, ParseNetwork(o.network), o.qos, AgentIdentity(o.uav), o.security}),
        sensor_(o.disturbances, o.uav) {
    o_.clock.Validate();
    o_.disturbances.Validate();
    for (int i = 0; i < s_.num_uavs(); ++i) {
      if (s_.uavs[i].id == o_.uav) index_ = i;
    }
    if (index_ < 0)
      throw std::invalid_argument("--uav = " + std::to_string(o_.uav) +
                                  ": not a UAV of scenario '" + s_.name + "'");
    if (!o_.truth_log.empty()) {
      truth_ = std::fopen(o_.truth_log.c_str(), "w");
      if (!truth_)
        throw std::invalid_argument("--truth-log = '" + o_.truth_log + "': cannot be written");
      std::fprintf(truth_, "t_s,x_m,y_m,z_m,v_mps,gamma_rad,chi_rad,plan_id\n");
    }
    state_writer_ = node_.Writer<msg::UavState_PubSubType>(StateTopic(o_.uav), kStateWriter);
    report_writer_ = node_.Writer<msg::AgentReport_PubSubType>(ReportTopic(o_.uav), kReportWriter);
    node_.Reader<msg::ControlPlan_PubSubType>(PlanTopic(o_.uav), kLatchedReader, &plans_);
    for (const UavSpec& u : s_.uavs) {
      if (u.id == o_.uav) continue;
      others_.push_back(std::make_unique<SampleQueue<msg::UavState_>>());
      node_.Reader<msg::UavState_PubSubType>(StateTopic(u.id), kStateReader, others_.back().get());
    }
  }
  ~Impl() {
    if (truth_) std::fclose(truth_);
  }

  int Run(const std::atomic<bool>& stop) {
    const auto t0 = std::chrono::steady_clock::now();
    auto out_of_time = [&] {
      return o_.max_wall_s > 0 &&
             std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(o_.max_wall_s);
    };
    const double now0 = o_.clock.Now();
    const double start = std::isnan(o_.start_sim_s) ? now0 : o_.start_sim_s;
    const double behind = now0 - start;
    if (behind / s_.cptd.reference_step_s > 1e7) {
      throw std::invalid_argument("--start-sim-s = " + FormatNumber(start) + ": " +
                                  FormatNumber(behind) +
                                  " simulated s in the past (more than 1e7 integration steps)");
    }
    // Before the swarm's start: wait, silent (there is no flight yet).
    while (!stop && o_.clock.Now() < start) {
      if (out_of_time()) return 2;
      std::this_thread::sleep_for(2ms);
    }
    flight_ = std::make_unique<UavFlight>(s_, index_, s_.uavs[index_].initial, start);
    flight_->SetConditions(MakeTrueConditions(o_.disturbances, o_.uav));
    next_sample_ = start;
    monitor_ = std::make_unique<agent::BreachMonitor>(s_.d_safe_m, s_.d_comm_m);
    std::fprintf(
        stderr,
        "agent %d: flying from t = %.3f s (holding) at (%.0f, %.0f, %.0f) m on domain %d; %s\n",
        o_.uav, start, s_.uavs[index_].initial.x, s_.uavs[index_].initial.y,
        s_.uavs[index_].initial.z, o_.domain, o_.disturbances.Describe().c_str());
    started_wall_ = std::chrono::steady_clock::now();
    while (!stop) {
      if (out_of_time()) {
        std::fprintf(stderr, "agent %d: --max-wall-s reached\n", o_.uav);
        return 2;
      }
      while (auto p = plans_.TryPopReceived()) OnPlan(p->data, p->writer.guidPrefix);
      flight_->AdvanceTo(o_.clock.Now(), [this](double t, const UavState& x) { OnStep(t, x); });
      FlushSamples();
      DrainOthers();
      CheckLiveness();
      if (arrived_ && !reported_arrival_) ReportArrival();
      if (arrived_ && reported_arrival_ && o_.exit_after_arrival) {
        // Let the last states and the reports reach every reader before leaving.
        while (!delayed_.empty() && !stop) {
          FlushSamples();
          std::this_thread::sleep_for(1ms);
        }
        state_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(3, 0));
        report_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(3, 0));
        return 0;
      }
      SleepUntilDue();
    }
    return 0;
  }

  // Sleeps until the next state sample is due (to be integrated, or published after its
  // delay), at least 1 ms and at most 5 ms (plans, reports and liveness are served at
  // least that often). A fixed 1 ms sleep woke every agent 1000 times a second, which is
  // what loaded 2 cores at 50 agents (docs/scenarios.md).
  void SleepUntilDue() {
    double due = next_sample_;
    if (!delayed_.empty()) due = std::min(due, delayed_.front().first);
    const double wall_s = (due - o_.clock.Now()) / o_.clock.time_scale;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::clamp(wall_s, 1e-3, 5e-3)));
  }

 private:
  struct Meta {  // what the agent keeps of an accepted plan
    std::uint32_t job = 0, revision = 0, plan_id = 0, centre = 0;
    double offset[3] = {0, 0, 0};
    double d_safe = 0, d_comm = 0;
  };

  std::uint8_t Phase() const {
    if (flight_->active()) return kFlying;
    return ever_flew_ ? kArrivedPhase : kHolding;
  }

  void Report(std::uint8_t kind, double t, int other, double distance, double error,
              const std::string& detail, std::uint32_t plan_id) {
    msg::AgentReport_ r;
    r.uav_id(static_cast<std::uint32_t>(o_.uav));
    r.plan_id(plan_id);
    r.sim_time_s(t);
    r.kind(kind);
    r.other_uav_id(static_cast<std::uint32_t>(other));
    r.distance_m(distance);
    r.formation_error_m(error);
    r.breaches(static_cast<std::uint32_t>(monitor_ ? monitor_->breaches() : 0));
    r.detail(detail);
    CheckedWrite(report_writer_, &r, "a report", throttle_);
  }

  void Reject(const msg::ControlPlan_& p, const std::string& why) {
    ++rejected_;
    throttle_.Warning("", "rejected " + why);
    Report(kPlanRejected, flight_->time(), 0, 0, 0, why, p.plan_id());
  }

  void OnPlan(const msg::ControlPlan_& p, const eprosima::fastrtps::rtps::GuidPrefix_t& from) {
    const std::string at = "plan " + std::to_string(p.plan_id());
    if (std::string why = planner_.Check(0, from, o_.planner); !why.empty()) {
      return Reject(p, at + ": " + why + " (--planner)");
    }
    if (std::string why = CheckPlan(p, s_, o_.uav); !why.empty()) return Reject(p, why);
    if (std::fabs(p.time_scale() - o_.clock.time_scale) > 1e-9 * o_.clock.time_scale ||
        std::fabs(p.start_unix_time_s() - o_.clock.UnixAt(p.start_sim_time_s())) > 0.01) {
      return Reject(p, at + ": its clock (time scale " + FormatNumber(p.time_scale()) +
                           ", starts at " + FormatNumber(p.start_sim_time_s()) + " s = UNIX " +
                           FormatNumber(p.start_unix_time_s()) +
                           ") is not this agent's (time scale " +
                           FormatNumber(o_.clock.time_scale) + ", epoch " +
                           FormatNumber(o_.clock.epoch_unix_s) +
                           "): give every process the same --sim-epoch and --time-scale");
    }
    if (current_.plan_id == p.plan_id() && current_.job == p.job_id()) return;  // a repeat
    if (std::string why = agent::CheckRevision(current_.job, current_.revision, p.job_id(),
                                               p.revision(), p.start_sim_time_s(), flight_->time());
        !why.empty()) {
      return Reject(p, at + " (" + why + ")");
    }
    TimedPlan plan;
    plan.key = p.plan_id();
    plan.start_s = p.start_sim_time_s();
    plan.dt_p_s = p.dt_p_s();
    for (std::size_t k = 0; k < p.thrust_n().size(); ++k) {
      plan.controls.push_back({p.thrust_n()[k], p.load_factor()[k], p.roll_rad()[k]});
    }
    {  // The plan from where this UAV will be at its start: what it flies until then (the
       // current revision, or holding), then the plan, in the nominal model.
      UavFlight check = *flight_;
      check.SetConditions({});
      check.ForgetLeftModel();
      check.Schedule(plan);
      check.AdvanceTo(plan.end_s());
      if (check.left_model_at()) {
        return Reject(p, at + " leaves the model (speed or flight-path limit) at t = " +
                             FormatNumber(*check.left_model_at() - plan.start_s) +
                             " s into it, flown from where this UAV will be");
      }
    }
    flight_->Schedule(plan);
    if (p.job_id() != current_.job) {
      monitor_ = std::make_unique<agent::BreachMonitor>(p.d_safe_m(), p.d_comm_m());
    }
    current_.job = p.job_id();
    current_.revision = p.revision();
    current_.plan_id = p.plan_id();
    current_.centre = p.centre_uav_id();
    current_.offset[0] = p.target_offset_x_m();
    current_.offset[1] = p.target_offset_y_m();
    current_.offset[2] = p.target_offset_z_m();
    current_.d_safe = p.d_safe_m();
    current_.d_comm = p.d_comm_m();
    arrived_ = reported_arrival_ = false;
    centre_final_.reset();
    centre_arrival_.reset();
    Report(kPlanAccepted, p.start_sim_time_s(), 0, 0, 0,
           "revision " + std::to_string(p.revision()) + " of job " + std::to_string(p.job_id()),
           p.plan_id());
    std::fprintf(stderr,
                 "agent %d: accepted plan %u (job %u, revision %u; T = %.2f s, starts at t = "
                 "%.3f s, in %.2f s wall)\n",
                 o_.uav, p.plan_id(), p.job_id(), p.revision(), plan.end_s() - plan.start_s,
                 plan.start_s, p.start_unix_time_s() - UnixNow());
  }

  // After every integration step: the history, the truth log, the phase, the sensor.
  void OnStep(double t, const UavState& x) {
    history_.Add(t, x);
    const TimedPlan* a = flight_->active();
    const std::uint64_t key = a ? a->key : 0;
    if (truth_) {
      std::fprintf(truth_, "%.6f,%.4f,%.4f,%.4f,%.6f,%.9f,%.9f,%llu\n", t, x.x, x.y, x.z, x.v,
                   x.gamma, x.chi, static_cast<unsigned long long>(key));
    }
    if (key != active_key_) {
      if (key != 0) {
        ever_flew_ = true;
        last_plan_id_ = static_cast<std::uint32_t>(key);
        std::fprintf(stderr, "agent %d: flying plan %llu from t = %.3f s at (%.1f, %.1f, %.1f) m\n",
                     o_.uav, static_cast<unsigned long long>(key), t, x.x, x.y, x.z);
        Report(kPlanStarted, t, 0, 0, 0, "", static_cast<std::uint32_t>(key));
      } else if (active_key_ != 0) {  // the last plan ended: arrival
        arrived_ = true;
        arrived_at_ = t;
        arrived_state_ = x;
        arrived_wall_ = std::chrono::steady_clock::now();
        Sample(t, x, /*reliable=*/true);
      }
      active_key_ = key;
    }
    while (next_sample_ <= t + 1e-9) {
      Sample(t, x, false);
      next_sample_ += 1.0 / o_.rate_hz;
    }
  }

  // A sensor reading of the true state at t, queued for publication after the delay. The
  // arrival state is never dropped (the others need it for their formation error).
  void Sample(double t, const UavState& x, bool reliable) {
    std::optional<UavState> m = sensor_.Measure(x);
    if (!m && !reliable) return;
    if (!m) m = x;
    const std::uint32_t plan =
        flight_->active() ? static_cast<std::uint32_t>(flight_->active()->key) : last_plan_id_;
    delayed_.push_back({t + sensor_.delay_s(), StateToMsg(o_.uav, ++seq_, t, *m, plan, Phase())});
  }

  void FlushSamples() {
    const double now = o_.clock.Now();
    while (!delayed_.empty() && delayed_.front().first <= now) {
      CheckedWrite(state_writer_, &delayed_.front().second, "a state sample", throttle_);
      delayed_.pop_front();
    }
  }

  void DrainOthers() {
    for (auto& q : others_) {
      while (auto m = q->TryPopReceived()) {
        const int id = static_cast<int>(m->data.uav_id());
        if (const std::string bad = CheckState(m->data); !bad.empty()) {
          ++rejected_;
          throttle_.Warning("", "rejected " + bad);
          continue;
        }
        if (const std::string why = senders_.Check(id, m->writer.guidPrefix, AgentIdentity(id));
            !why.empty()) {
          ++rejected_;
          throttle_.Warning("", "rejected a state for UAV " + std::to_string(id) + ": " + why);
          continue;
        }
        OnOther(m->data);
      }
    }
  }

  void OnOther(const msg::UavState_& m) {  // m passed CheckState and the sender check
    const int id = static_cast<int>(m.uav_id());
    last_rx_[id] = std::chrono::steady_clock::now();
    if (lost_.erase(id)) {
      std::fprintf(stderr, "agent %d: UAV %d is back\n", o_.uav, id);
      Report(kUavBack, m.sim_time_s(), id, 0, 0, "its state arrives again", last_plan_id_);
    }
    if (const std::optional<UavState> me = history_.At(m.sim_time_s())) {
      const double d = std::hypot(me->x - m.x_m(), me->y - m.y_m(), me->z - m.z_m());
      if (auto e = monitor_->Observe(id, d)) {
        const bool safe = e->kind == agent::BreachMonitor::Kind::kSafe;
        std::fprintf(stderr, "agent %d: BREACH of %s with UAV %d at t = %.2f s: %.1f m\n", o_.uav,
                     safe ? "d_safe" : "d_comm", id, m.sim_time_s(), d);
        Report(safe ? kSafeBreach : kCommBreach, m.sim_time_s(), id, d, 0,
               std::string(safe ? "closer than d_safe" : "further than d_comm"), last_plan_id_);
      }
    }
    // The centre's arrival state (its first of phase arrived for the plan this UAV flies) is
    // kept even when it comes before this UAV's own arrival: on a loaded host the agents
    // reach the same simulated instant at different wall times.
    if (id == static_cast<int>(current_.centre) && m.phase() == kArrivedPhase &&
        m.plan_id() == current_.plan_id && !centre_arrival_) {
      centre_arrival_ = std::make_pair(m.sim_time_s(), StateFromMsg(m));
    }
  }

  void CheckLiveness() {
    const auto now = std::chrono::steady_clock::now();
    const auto deadline = std::chrono::duration<double>(o_.liveness_s);
    for (const UavSpec& u : s_.uavs) {
      if (u.id == o_.uav || lost_.count(u.id)) continue;
      auto it = last_rx_.find(u.id);
      const auto since = it == last_rx_.end() ? started_wall_ : it->second;
      if (now - since > deadline) {
        lost_.insert(u.id);
        const double silent = std::chrono::duration<double>(now - since).count();
        const std::string what = it == last_rx_.end() ? "no state from it yet" : "no state";
        std::fprintf(stderr, "agent %d: UAV %d LOST: %s for %.1f s (liveness deadline %.1f s)\n",
                     o_.uav, u.id, what.c_str(), silent, o_.liveness_s);
        Report(kUavLost, flight_->time(), u.id, 0, 0,
               what + " for " + FormatNumber(silent) + " s (deadline " +
                   FormatNumber(o_.liveness_s) + " s)",
               last_plan_id_);
      }
    }
  }

  void ReportArrival() {
    const int centre = static_cast<int>(current_.centre);
    if (centre == o_.uav) centre_final_ = arrived_state_;
    if (!centre_final_ && centre_arrival_ &&
        std::fabs(centre_arrival_->first - arrived_at_) < 1e-6) {
      centre_final_ = centre_arrival_->second;
    }
    const bool centre_lost = lost_.count(centre) != 0;
    const bool timed_out = std::chrono::steady_clock::now() - arrived_wall_ > 5s;
    if (!centre_final_ && !centre_lost && !timed_out) return;
    double err = -1;
    std::string detail;
    if (centre_final_) {
      err = std::hypot(arrived_state_.x - centre_final_->x - current_.offset[0],
                       arrived_state_.y - centre_final_->y - current_.offset[1],
                       arrived_state_.z - centre_final_->z - current_.offset[2]);
    } else if (centre_lost) {
      detail = "the centre UAV " + std::to_string(centre) + " is lost: no formation error";
    } else {
      detail = "no final state from the centre UAV " + std::to_string(centre) + " within 5 s";
    }
    if (!lost_.empty()) {
      std::string l;
      for (int id : lost_) l += (l.empty() ? "" : ", ") + std::to_string(id);
      detail += (detail.empty() ? "" : "; ") + std::string("lost UAVs: ") + l;
    }
    Report(kArrived, arrived_at_, 0, 0, err, detail, last_plan_id_);
    reported_arrival_ = true;
    planner_.Release(0);  // the next manoeuvre may come from another planner
    std::fprintf(stderr,
                 "agent %d: arrived at t = %.3f s, formation error %.3f m (from the published "
                 "states), %d breach%s%s%s\n",
                 o_.uav, arrived_at_, err, monitor_->breaches(),
                 monitor_->breaches() == 1 ? "" : "es", detail.empty() ? "" : "; ", detail.c_str());
  }

  AgentOptions o_;
  Scenario s_;
  // Listeners first: they must outlive the readers that node_ owns.
  SampleQueue<msg::ControlPlan_> plans_;
  std::vector<std::unique_ptr<SampleQueue<msg::UavState_>>> others_;
  Node node_;
  SenderBinding planner_{node_};  // key 0: the planner this agent flies for (per manoeuvre)
  SenderBinding senders_{node_};  // by UAV id: the agent publishing its state
  agent::Sensor sensor_;
  agent::StateHistory history_{60.0};
  int index_ = -1;
  std::FILE* truth_ = nullptr;
  std::unique_ptr<UavFlight> flight_;
  std::unique_ptr<agent::BreachMonitor> monitor_;
  std::deque<std::pair<double, msg::UavState_>> delayed_;  // (publish at, sample)
  double next_sample_ = 0;
  std::uint64_t seq_ = 0;
  std::uint64_t active_key_ = 0;
  std::uint32_t last_plan_id_ = 0;
  bool ever_flew_ = false;
  Meta current_;
  std::uint64_t rejected_ = 0;
  apiary::log::Throttle throttle_;
  eprosima::fastdds::dds::DataWriter* state_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* report_writer_ = nullptr;
  bool arrived_ = false, reported_arrival_ = false;
  double arrived_at_ = 0;
  UavState arrived_state_;
  std::chrono::steady_clock::time_point arrived_wall_, started_wall_;
  std::optional<UavState> centre_final_;
  std::optional<std::pair<double, UavState>> centre_arrival_;  // (sim time, state)
  std::map<int, std::chrono::steady_clock::time_point> last_rx_;
  std::set<int> lost_;
};

Agent::Agent(const AgentOptions& o, const Scenario& s) : impl_(std::make_unique<Impl>(o, s)) {}
Agent::~Agent() = default;
int Agent::Run(const std::atomic<bool>& stop) { return impl_->Run(stop); }

void RegisterAgentOptions(CLI::App& app, AgentOptions& o) {
  app.add_option("--scenario", o.scenario, "Scenario YAML (the start state and limits)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--uav", o.uav, "This agent's UAV id")->required()->check(CLI::Range(1, 1000000));
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  apiary::dds::AddConnectionOptions(app, o.network, o.qos, o.security);
  app.add_option("--planner", o.planner,
                 "The planner to fly for: its participant name, or with --security its "
                 "certificate CN")
      ->capture_default_str();
  apiary::dds::AddClockOptions(app, o.clock);
  app.add_option("--start-sim-s", o.start_sim_s,
                 "Simulated time at which the UAV is at its scenario start state (default: "
                 "this agent's start; started later, it begins where holding has brought it)")
      ->check(CLI::Range(-1e12, 1e12));
  app.add_option("--rate-hz", o.rate_hz, "State samples per simulated second")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  app.add_option("--liveness-s", o.liveness_s,
                 "Wall seconds without a UAV's state before this agent reports it lost")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  app.add_option("--truth-log", o.truth_log,
                 "Write the true state at every integration step to this CSV (for measurement)");
  AddDisturbanceOptions(app, o.disturbances);
  app.add_flag("--exit-after-arrival", o.exit_after_arrival, "Exit once the arrival is reported");
  app.add_option("--max-wall-s", o.max_wall_s,
                 "Exit with status 2 after this many wall seconds (0: never)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_option("--nice", o.nice,
                 "Lower this process's CPU priority by this much before it starts (a "
                 "simulated UAV yields to the planner on a shared host; apiary-demo above 10 "
                 "UAVs)")
      ->check(CLI::Range(0, 19))
      ->capture_default_str();
}

}  // namespace apiary::service
