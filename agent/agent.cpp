#include "agent.hpp"

#include "apiary/certificate.hpp"
#include "apiary/dds/binding.hpp"
#include "apiary/dds/cli.hpp"
#include "apiary/log.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/node.hpp"
#include "apiary/dds/sample_queue.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "flight.hpp"

namespace apiary::service {

using namespace apiary::dds;
using namespace std::chrono_literals;

namespace {

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

class Agent::Impl {
 public:
  Impl(const AgentOptions& o, const Scenario& s)
      : o_(o),
        s_(s),
        node_({o.domain, ParseNetwork(o.network), o.qos, AgentIdentity(o.uav), o.security}) {
    for (int i = 0; i < s_.num_uavs(); ++i) {
      if (s_.uavs[i].id == o_.uav) index_ = i;
    }
    if (index_ < 0)
      throw std::invalid_argument("--uav = " + std::to_string(o_.uav) +
                                  ": not a UAV of scenario '" + s_.name + "'");
    held_ = s_.uavs[index_].initial;
    state_writer_ = node_.Writer<msg::UavState_PubSubType>(StateTopic(o_.uav), kStateWriter);
    report_writer_ = node_.Writer<msg::AgentReport_PubSubType>(ReportTopic(o_.uav), kReportWriter);
    node_.Reader<msg::ControlPlan_PubSubType>(PlanTopic(o_.uav), kLatchedReader, &plans_);
    for (const UavSpec& u : s_.uavs) {
      if (u.id == o_.uav) continue;
      others_.push_back(std::make_unique<SampleQueue<msg::UavState_>>());
      node_.Reader<msg::UavState_PubSubType>(StateTopic(u.id), kStateReader, others_.back().get());
    }
  }

  int Run(const std::atomic<bool>& stop) {
    const auto t0 = std::chrono::steady_clock::now();
    std::fprintf(stderr, "agent %d: holding at (%.0f, %.0f, %.0f) m on domain %d\n", o_.uav,
                 held_.x, held_.y, held_.z, o_.domain);
    auto last_hold = std::chrono::steady_clock::now() - 1s;
    while (!stop) {
      if (o_.max_wall_s > 0 &&
          std::chrono::steady_clock::now() - t0 > std::chrono::duration<double>(o_.max_wall_s)) {
        std::fprintf(stderr, "agent %d: --max-wall-s reached\n", o_.uav);
        return 2;
      }
      while (auto p = plans_.TryPopReceived()) OnPlan(p->data, p->writer.guidPrefix);
      if (flight_) {
        Fly();
        if (arrived_ && reported_arrival_ && o_.exit_after_arrival) {
          // Let the final state and the reports reach every reader before leaving.
          Publish(sim_time_, held_, kArrivedPhase);
          state_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(3, 0));
          report_writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(3, 0));
          return 0;
        }
      }
      const bool waiting = flight_ && UnixNow() < plan_.start_unix_time_s();
      if (!flight_ || arrived_ || waiting) {
        if (std::chrono::steady_clock::now() - last_hold >
            std::chrono::duration<double>(1.0 / o_.hold_rate_hz)) {
          Publish(sim_time_, held_, arrived_ ? kArrivedPhase : kHolding);
          last_hold = std::chrono::steady_clock::now();
        }
        DrainOthers();
        std::this_thread::sleep_for(5ms);
      }
    }
    return 0;
  }

 private:
  void Publish(double t, const UavState& s, std::uint8_t phase) {
    msg::UavState_ m = StateToMsg(o_.uav, ++seq_, t, s, plan_id_, phase);
    state_writer_->write(&m);
  }

  void Report(std::uint8_t kind, double t, int other, double distance, double error,
              const std::string& detail) {
    msg::AgentReport_ r;
    r.uav_id(static_cast<std::uint32_t>(o_.uav));
    r.plan_id(plan_id_);
    r.sim_time_s(t);
    r.kind(kind);
    r.other_uav_id(static_cast<std::uint32_t>(other));
    r.distance_m(distance);
    r.formation_error_m(error);
    r.breaches(static_cast<std::uint32_t>(monitor_ ? monitor_->breaches() : 0));
    r.detail(detail);
    report_writer_->write(&r);
  }

  void OnPlan(const msg::ControlPlan_& p, const eprosima::fastrtps::rtps::GuidPrefix_t& from) {
    std::string why = planner_.Check(0, from, o_.planner);
    if (!why.empty()) why = "plan " + std::to_string(p.plan_id()) + ": " + why + " (--planner)";
    if (why.empty()) why = CheckPlan(p, s_, o_.uav);
    std::unique_ptr<agent::Flight> f;
    if (why.empty()) {
      std::vector<Control> controls;
      for (std::size_t k = 0; k < p.thrust_n().size(); ++k) {
        controls.push_back({p.thrust_n()[k], p.load_factor()[k], p.roll_rad()[k]});
      }
      f = std::make_unique<agent::Flight>(held_, p.dt_p_s(), controls, s_.airframe,
                                          s_.objective.limits, ReferenceSteps(s_, p.dt_p_s()));
      if (f->left_model_at()) {
        why = "plan " + std::to_string(p.plan_id()) +
              " leaves the model (speed or flight-path limit) at t = " +
              std::to_string(*f->left_model_at()) + " s";
      }
    }
    if (!why.empty()) {
      ++rejected_;
      throttle_.Warning("", "rejected " + why);
      const std::uint32_t keep = plan_id_;
      plan_id_ = p.plan_id();
      Report(kPlanRejected, sim_time_, 0, 0, 0, why);
      plan_id_ = keep;
      return;
    }
    plan_ = p;
    plan_id_ = p.plan_id();
    flight_ = std::move(f);
    monitor_ = std::make_unique<agent::BreachMonitor>(p.d_safe_m(), p.d_comm_m());
    arrived_ = false;
    reported_arrival_ = false;
    centre_final_.reset();
    next_publish_ = p.start_sim_time_s();
    Report(kPlanAccepted, p.start_sim_time_s(), 0, 0, 0, "");
    std::fprintf(stderr, "agent %d: accepted plan %u (T = %.2f s, starts in %.2f s)\n", o_.uav,
                 p.plan_id(), flight_->duration_s(), p.start_unix_time_s() - UnixNow());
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
    if (!flight_ || m.plan_id() != plan_id_ || m.phase() == kHolding) return;
    const double t = m.sim_time_s() - plan_.start_sim_time_s();
    if (t < 0 || t > flight_->duration_s() + 1e-9) return;
    const UavState me = flight_->At(t);
    const double d = std::hypot(me.x - m.x_m(), me.y - m.y_m(), me.z - m.z_m());
    if (auto e = monitor_->Observe(static_cast<int>(m.uav_id()), d)) {
      const bool safe = e->kind == agent::BreachMonitor::Kind::kSafe;
      std::fprintf(stderr, "agent %d: BREACH of %s with UAV %u at t = %.2f s: %.1f m\n", o_.uav,
                   safe ? "d_safe" : "d_comm", m.uav_id(), t, d);
      Report(safe ? kSafeBreach : kCommBreach, m.sim_time_s(), static_cast<int>(m.uav_id()), d, 0,
             std::string(safe ? "closer than d_safe" : "further than d_comm"));
    }
    if (static_cast<int>(m.uav_id()) == static_cast<int>(plan_.centre_uav_id()) &&
        m.phase() == kArrivedPhase) {
      centre_final_ = StateFromMsg(m);
    }
  }

  void Fly() {
    const double now = UnixNow();
    if (now < plan_.start_unix_time_s()) {
      DrainOthers();
      std::this_thread::sleep_for(2ms);
      return;
    }
    const double T = flight_->duration_s();
    const double t_sim =
        plan_.start_sim_time_s() + (now - plan_.start_unix_time_s()) * plan_.time_scale();
    if (!arrived_) {
      while (next_publish_ <= std::min(t_sim, plan_.start_sim_time_s() + T)) {
        const double t = next_publish_ - plan_.start_sim_time_s();
        Publish(next_publish_, flight_->At(t), kFlying);
        next_publish_ += 1.0 / o_.rate_hz;
      }
      if (t_sim >= plan_.start_sim_time_s() + T) {
        held_ = flight_->At(T);
        sim_time_ = plan_.start_sim_time_s() + T;
        arrived_ = true;
        arrived_wall_ = std::chrono::steady_clock::now();
        Publish(sim_time_, held_, kArrivedPhase);
      }
    }
    DrainOthers();
    if (arrived_ && !reported_arrival_) {
      if (o_.uav == static_cast<int>(plan_.centre_uav_id())) centre_final_ = held_;
      const bool timed_out = std::chrono::steady_clock::now() - arrived_wall_ > 5s;
      if (centre_final_ || timed_out) {
        double err = -1;
        std::string detail;
        if (centre_final_) {
          err = std::hypot(held_.x - centre_final_->x - plan_.target_offset_x_m(),
                           held_.y - centre_final_->y - plan_.target_offset_y_m(),
                           held_.z - centre_final_->z - plan_.target_offset_z_m());
        } else {
          detail = "no final state from the centre UAV within 5 s";
        }
        Report(kArrived, sim_time_, 0, 0, err, detail);
        reported_arrival_ = true;
        std::fprintf(
            stderr, "agent %d: arrived at t = %.2f s, formation error %.1f m, %d breach%s\n",
            o_.uav, sim_time_, err, monitor_->breaches(), monitor_->breaches() == 1 ? "" : "es");
      }
    }
    std::this_thread::sleep_for(1ms);
  }

  AgentOptions o_;
  Scenario s_;
  // Listeners first: they must outlive the readers that node_ owns.
  SampleQueue<msg::ControlPlan_> plans_;
  std::vector<std::unique_ptr<SampleQueue<msg::UavState_>>> others_;
  Node node_;
  SenderBinding planner_{node_};  // key 0: the planner this agent flies for
  SenderBinding senders_{node_};  // by UAV id: the agent publishing its state
  int index_ = -1;
  UavState held_;
  double sim_time_ = 0;
  std::uint64_t seq_ = 0;
  std::uint32_t plan_id_ = 0;
  std::uint64_t rejected_ = 0;
  apiary::log::Throttle throttle_;
  eprosima::fastdds::dds::DataWriter* state_writer_ = nullptr;
  eprosima::fastdds::dds::DataWriter* report_writer_ = nullptr;
  msg::ControlPlan_ plan_;
  std::unique_ptr<agent::Flight> flight_;
  std::unique_ptr<agent::BreachMonitor> monitor_;
  double next_publish_ = 0;
  bool arrived_ = false, reported_arrival_ = false;
  std::chrono::steady_clock::time_point arrived_wall_;
  std::optional<UavState> centre_final_;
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
  app.add_option("--rate-hz", o.rate_hz, "State samples per simulated second while flying")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  app.add_option("--hold-rate-hz", o.hold_rate_hz, "State samples per wall second while holding")
      ->check(CLI::Range(0.1, 1000.0))
      ->capture_default_str();
  app.add_flag("--exit-after-arrival", o.exit_after_arrival, "Exit once the arrival is reported");
  app.add_option("--max-wall-s", o.max_wall_s,
                 "Exit with status 2 after this many wall seconds (0: never)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
}

}  // namespace apiary::service
