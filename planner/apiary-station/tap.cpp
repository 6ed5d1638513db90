#include "tap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "apiary/dds/node.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"

namespace apiary::service {

using namespace apiary::dds;

std::int64_t UnixNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

namespace {

constexpr std::size_t kTrackPoints = 400;  // a planned track's points at most
// Topics a sample can make the tap open: at most this many UAVs and workers, so that a
// forged status naming a million UAVs cannot make it create three million readers.
constexpr std::size_t kMaxUavs = 256, kMaxWorkers = 64;

// Takes every valid sample of one reader and queues it as a record on the tap.
template <class T>
class JsonListener : public eprosima::fastdds::dds::DataReaderListener {
 public:
  JsonListener(DomainTap* tap, std::string topic, const Scenario* scenario)
      : tap_(tap), topic_(std::move(topic)), scenario_(scenario) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    T s;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      Json r;
      r["record"] = "sample";
      r["t_recv_ns"] = UnixNowNs();
      r["topic"] = topic_;
      r["type"] = TypeName<T>();
      r["sample"] = ToJson(s);
      std::vector<std::string> flags = Flags(s, scenario_);
      if (!flags.empty()) r["flags"] = flags;
      tap_->Push(std::move(r));
    }
  }

 private:
  DomainTap* tap_;
  std::string topic_;
  const Scenario* scenario_;
};

double Number(const Json& j, const char* key) {
  const Json& v = j.at(key);
  return v.is_number() ? v.get<double>() : std::nan("");
}

}  // namespace

Json ScenarioJson(const Scenario& s) {
  Json uavs = Json::array();
  for (const UavSpec& u : s.uavs) {
    uavs.push_back({{"id", u.id},
                    {"target_offset_m", u.target_offset_m},
                    {"initial",
                     {{"x_m", u.initial.x},
                      {"y_m", u.initial.y},
                      {"z_m", u.initial.z},
                      {"v_mps", u.initial.v},
                      {"gamma_rad", u.initial.gamma},
                      {"chi_rad", u.initial.chi}}}});
  }
  return {{"name", s.name},
          {"d_safe_m", s.d_safe_m},
          {"d_comm_m", s.d_comm_m},
          {"formation_tolerance_m", s.formation_tolerance_m},
          {"terminal_velocity", s.terminal_velocity == TerminalVelocity::kMatch ? "match" : "free"},
          {"velocity_tolerance_mps", s.velocity_tolerance_mps},
          {"centre_uav_id", s.uavs.at(static_cast<std::size_t>(s.centre_index)).id},
          {"uavs", uavs},
          {"bounds",
           {{"thrust_n", {s.bounds.lower.thrust_n, s.bounds.upper.thrust_n}},
            {"load_factor", {s.bounds.lower.load_factor, s.bounds.upper.load_factor}},
            {"roll_rad", {s.bounds.lower.roll_rad, s.bounds.upper.roll_rad}}}}};
}

DomainTap::DomainTap(TapOptions o) : o_(std::move(o)) {
  const StationOptions& c = o_.connection;
  node_ = std::make_unique<Node>(
      NodeOptions{c.domain, ParseNetwork(c.network), c.qos, "station", c.security});
  Subscribe<msg::PlannerStatus_PubSubType, msg::PlannerStatus_>(kStatusTopic, kLatchedReader);
  Subscribe<msg::FormationRequest_PubSubType, msg::FormationRequest_>(kRequestTopic, kWorkReader);
  Subscribe<msg::WorkerAnnounce_PubSubType, msg::WorkerAnnounce_>(kAnnounceTopic, kWorkReader);
  Subscribe<msg::EvalProblem_PubSubType, msg::EvalProblem_>(kProblemTopic, kProblemReader);
  if (o_.farm) Subscribe<msg::EvalResult_PubSubType, msg::EvalResult_>(kResultTopic, kWorkReader);
  for (int id : o_.uavs) AddUav(id);
}

DomainTap::~DomainTap() { node_.reset(); }

template <class PubSubType, class T>
void DomainTap::Subscribe(const std::string& topic, const char* profile) {
  auto l = std::make_unique<JsonListener<T>>(this, topic, o_.scenario ? &*o_.scenario : nullptr);
  try {
    readers_.push_back(node_->Reader<PubSubType>(topic, profile, l.get()));
  } catch (const DdsError& e) {
    // With DDS Security on, a station may not read every topic (docs/security.md).
    Note("cannot read " + topic + ": " + e.what(), nullptr);
    return;
  }
  listeners_.push_back(std::move(l));
  topics_.push_back(topic);
}

void DomainTap::AddUav(int id) {
  if (id < 1 || uav_set_.count(id)) return;
  if (uav_set_.size() >= kMaxUavs) {
    if (!uav_cap_noted_)
      Note("not reading UAV " + std::to_string(id) + " nor any further one: already " +
               std::to_string(kMaxUavs) + " UAVs",
           nullptr);
    uav_cap_noted_ = true;
    return;
  }
  uav_set_.insert(id);
  Subscribe<msg::UavState_PubSubType, msg::UavState_>(StateTopic(id), kStateReader);
  Subscribe<msg::ControlPlan_PubSubType, msg::ControlPlan_>(PlanTopic(id), kLatchedReader);
  Subscribe<msg::AgentReport_PubSubType, msg::AgentReport_>(ReportTopic(id), kReportReader);
}

void DomainTap::Push(Json record) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (queue_.size() >= o_.capacity) {
    queue_.pop_front();  // never grow without bound; counted
    ++dropped_;
  }
  queue_.push_back(std::move(record));
}

DomainSight DomainTap::Sight() const { return SightOf(*node_, readers_); }

std::string DomainTap::Reads(const TapOptions& o) {
  return "the Apiary topics: the planner's status, the requests, the workers' announcements, "
         "the problem, and the states, plans and reports of UAVs " +
         IdList(o.uavs) + " and of any UAV a status names";
}

long DomainTap::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

void DomainTap::Note(const std::string& message, const Sink* sink) {
  log::Warning(message);
  Json n;
  n["record"] = "note";
  n["t_recv_ns"] = UnixNowNs();
  n["message"] = message;
  if (sink) {
    (*sink)(n);
  } else {
    notes_.push_back(std::move(n));
  }
}

Json DomainTap::Header() const {
  Json h;
  h["record"] = "header";
  h["t_recv_ns"] = UnixNowNs();
  h["format"] = "apiary-recording";
  h["version"] = 1;
  h["domain"] = o_.connection.domain;
  h["uav_ids"] = std::vector<int>(uav_set_.begin(), uav_set_.end());
  h["topics"] = topics_;
  h["scenario"] = o_.scenario ? ScenarioJson(*o_.scenario) : Json(nullptr);
  h["schema"] = RecordingSchema();
  return h;
}

std::size_t DomainTap::Drain(const Sink& sink) {
  std::deque<Json> batch;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    batch.swap(queue_);
  }
  std::size_t n = 0;
  while (!notes_.empty()) {
    sink(notes_.front());
    notes_.pop_front();
    ++n;
  }
  for (const Json& r : batch) {
    ++samples_;
    if (r.contains("flags")) ++flagged_;
    sink(r);
    ++n;
    if (r.contains("flags")) continue;
    const std::string& type = r["type"].get_ref<const std::string&>();
    const Json& s = r["sample"];
    try {
      if (type == "UavState_") {
        const int id = s["uav_id"].get<int>();
        latest_[id] = {Number(s, "sim_time_s"),
                       UavState{Number(s, "x_m"), Number(s, "y_m"), Number(s, "z_m"),
                                Number(s, "v_mps"), Number(s, "gamma_rad"), Number(s, "chi_rad")}};
        if (auto w = waiting_.find(id); w != waiting_.end()) {
          std::vector<Json> plans = std::move(w->second);
          waiting_.erase(w);
          for (const Json& p : plans) Derive(p, sink);
        }
      } else if (type == "ControlPlan_") {
        Derive(r, sink);
      } else if (type == "PlannerStatus_") {
        for (const Json& id : s["uav_ids"]) {
          const auto v = id.get<std::int64_t>();
          if (v >= 1 && v <= 1000000) AddUav(static_cast<int>(v));
        }
      } else if (type == "WorkerAnnounce_" && o_.farm) {
        const std::string w = s["worker"].get<std::string>();
        if (workers_.size() < kMaxWorkers && IsValidWorkerName(w) && workers_.insert(w).second) {
          Subscribe<msg::EvalBatch_PubSubType, msg::EvalBatch_>(BatchTopic(w), kWorkReader);
        }
      }
    } catch (const std::exception& e) {
      Note(std::string("cannot follow a ") + type + " sample: " + e.what(), &sink);
    }
  }
  return n;
}

void DomainTap::Derive(const Json& r, const Sink& sink) {
  if (!o_.scenario) return;
  const Scenario& sc = *o_.scenario;
  const Json& p = r["sample"];
  const int id = p["uav_id"].get<int>();
  const std::uint64_t plan_id = p["plan_id"].get<std::uint64_t>();
  if (!seen_plans_.insert({id, plan_id}).second) return;  // a repeat
  auto spec =
      std::find_if(sc.uavs.begin(), sc.uavs.end(), [&](const UavSpec& u) { return u.id == id; });
  if (spec == sc.uavs.end()) {
    Note("no planned track for UAV " + std::to_string(id) + ": not in the scenario", &sink);
    return;
  }
  auto latest = latest_.find(id);
  if (latest == latest_.end()) {  // flown from the UAV's first state, once it comes
    seen_plans_.erase({id, plan_id});
    waiting_[id].push_back(r);
    return;
  }
  TimedPlan plan;
  plan.key = plan_id;
  plan.start_s = Number(p, "start_sim_time_s");
  plan.dt_p_s = Number(p, "dt_p_s");
  for (std::size_t k = 0; k < p["thrust_n"].size(); ++k) {
    plan.controls.push_back({p["thrust_n"][k].get<double>(), p["load_factor"][k].get<double>(),
                             p["roll_rad"][k].get<double>()});
  }
  std::vector<double> t, x, y, z;
  try {
    UavFlight flight(sc, static_cast<int>(spec - sc.uavs.begin()), latest->second.state,
                     latest->second.t_s);
    // What the UAV flies until this plan starts: the plans before it that are still on.
    for (const TimedPlan& before : plans_[id]) {
      if (before.end_s() > flight.time() && before.start_s < plan.start_s) flight.Schedule(before);
    }
    flight.Schedule(plan);
    flight.AdvanceTo(plan.end_s(), [&](double ts, const UavState& s) {
      if (ts + 1e-9 < plan.start_s) return;
      t.push_back(ts);
      x.push_back(s.x);
      y.push_back(s.y);
      z.push_back(s.z);
    });
  } catch (const std::exception& e) {
    Note("no planned track for plan " + std::to_string(plan_id) + " of UAV " + std::to_string(id) +
             ": " + e.what(),
         &sink);
    return;
  }
  auto& recent = plans_[id];
  recent.push_back(plan);
  if (recent.size() > 4) recent.erase(recent.begin());
  // Every k-th point, and the last.
  const std::size_t k = std::max<std::size_t>(1, (t.size() + kTrackPoints - 1) / kTrackPoints);
  Json track;
  track["record"] = "planned_track";
  track["t_recv_ns"] = UnixNowNs();
  track["uav_id"] = id;
  track["job_id"] = p["job_id"];
  track["plan_id"] = plan_id;
  track["revision"] = p["revision"];
  track["from_sim_time_s"] = latest->second.t_s;
  track["start_sim_time_s"] = plan.start_s;
  track["end_sim_time_s"] = plan.end_s();
  Json jt = Json::array(), jx = Json::array(), jy = Json::array(), jz = Json::array();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i % k != 0 && i + 1 != t.size()) continue;
    jt.push_back(t[i]);
    jx.push_back(x[i]);
    jy.push_back(y[i]);
    jz.push_back(z[i]);
  }
  track["t_s"] = jt;
  track["x_m"] = jx;
  track["y_m"] = jy;
  track["z_m"] = jz;
  sink(track);
}

}  // namespace apiary::service
