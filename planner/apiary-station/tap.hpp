// The domain tap: a ground station's ear on the whole Apiary domain (docs/recording.md).
//
// It reads every Apiary topic - the planner's status, the formation requests, the workers'
// announcements and problem, and per UAV its state, plan and report (for the UAV ids given,
// and for any more a planner status names, up to 256 UAVs) - and hands each sample to a
// sink as one JSON record with its receive time (UNIX ns): {"record": "sample", "t_recv_ns",
// "topic", "type", "sample", "flags"?}. A sample that is not valid (NaN, a sequence of the wrong
// size, an enumeration out of range) is passed on with "flags" naming what is wrong, never dropped
// and never fatal. With a scenario, each plan also gives a "planned_track" record: the plan flown
// in the nominal model, on the accuracy reference's grid (apiary::UavFlight, as the agents
// fly it undisturbed), from the latest state of its UAV; positions in m, times in simulated
// s. The DDS threads only convert and queue (bounded: the oldest are dropped and counted);
// Drain, on the caller's thread, hands the records on.
#pragma once

#include <cstdint>
#include <deque>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "apiary/flight.hpp"
#include "apiary/scenario.hpp"
#include "sample_json.hpp"
#include "station.hpp"

namespace apiary::dds {
class Node;
}

namespace apiary::service {

struct TapOptions {
  StationOptions connection;
  std::vector<int> uavs;             // per-UAV topics to read from the start
  std::optional<Scenario> scenario;  // for the plans' checks and their planned tracks
  bool farm = false;                 // also the evaluation batches and results (large)
  std::size_t capacity = 200000;     // records queued between two Drain calls at most
};

// Nanoseconds since the UNIX epoch, from the system clock.
std::int64_t UnixNowNs();

// The scenario as the header records it (name, limits, centre, every UAV's target offset).
Json ScenarioJson(const Scenario& s);

class DomainTap {
 public:
  using Sink = std::function<void(const Json& record)>;

  explicit DomainTap(TapOptions o);
  ~DomainTap();
  DomainTap(const DomainTap&) = delete;
  DomainTap& operator=(const DomainTap&) = delete;

  // The recording's first record (docs/recording.md).
  Json Header() const;
  // Hands every record queued since the last call to `sink` in arrival order (a plan's
  // planned track right after it); opens the topics of UAVs and workers seen meanwhile.
  // Returns the number of records handed on.
  std::size_t Drain(const Sink& sink);

  long samples() const { return samples_; }
  long flagged() const { return flagged_; }
  long dropped() const;
  const std::vector<std::string>& topics() const { return topics_; }
  const std::set<int>& uavs() const { return uav_set_; }
  // What the tap's participant has found on the domain, and what it reads in words (for
  // SilenceWatch).
  DomainSight Sight() const;
  static std::string Reads(const TapOptions& o);

  // For the listeners (DDS threads).
  void Push(Json record);

 private:
  template <class PubSubType, class T>
  void Subscribe(const std::string& topic, const char* profile);
  void AddUav(int id);
  void Note(const std::string& message, const Sink* sink);
  // The planned track of a valid plan record, or a note saying why there is none.
  void Derive(const Json& plan, const Sink& sink);

  TapOptions o_;
  // The listeners outlive the readers: declared before the node, destroyed after it.
  std::vector<std::unique_ptr<eprosima::fastdds::dds::DataReaderListener>> listeners_;
  std::unique_ptr<dds::Node> node_;
  std::vector<std::string> topics_;
  std::vector<eprosima::fastdds::dds::DataReader*> readers_;
  std::set<int> uav_set_;
  std::set<std::string> workers_;
  bool uav_cap_noted_ = false;
  std::deque<Json> notes_;  // notes made outside Drain

  mutable std::mutex mutex_;
  std::deque<Json> queue_;
  long dropped_ = 0;
  long samples_ = 0, flagged_ = 0;

  // For the planned tracks: each UAV's latest valid state and its recent plans.
  struct Latest {
    double t_s = 0;
    UavState state;
  };
  std::map<int, Latest> latest_;
  std::map<int, std::vector<TimedPlan>> plans_;
  std::map<int, std::vector<Json>> waiting_;  // plans that came before any state of their UAV
  std::set<std::pair<int, std::uint64_t>> seen_plans_;
};

}  // namespace apiary::service
