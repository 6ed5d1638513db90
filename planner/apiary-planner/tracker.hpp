// What the planner knows of each UAV: the states its agent published, the plans this
// planner sent it, and from those the UAV's state predicted to any later time
// (docs/closed-loop.md). No DDS: tested on its own.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "apiary/flight.hpp"
#include "apiary/scenario.hpp"

namespace apiary::service {

struct StateSample {
  double t_s = 0;  // simulated time of the measurement
  UavState state;
  std::uint32_t plan_id = 0;
  bool flying = false;  // phase 1: flying plan_id
};

class StateTracker {
 public:
  // `window_s`: simulated seconds of samples the estimate uses (0: the latest only).
  StateTracker(const Scenario& s, double window_s) : s_(s), window_(window_s) {}

  // A published state of UAV index i; samples older than the newest are ignored.
  void Add(int i, const StateSample& m);
  // A plan this planner sent UAV index i (in the order they were published; the last 64
  // are kept, more than a manoeuvre's revisions).
  void AddPlan(int i, const TimedPlan& p);

  bool Has(int i) const;
  const StateSample* Latest(int i) const;

  // UAV i's state at t_s (>= its latest sample): the latest sample, its position smoothed
  // over the window (every sample flown to the latest one's time, a least-squares line
  // through them against their age, taken at age 0), flown on to t_s along the plans the
  // UAV flies (holding where none) in the nominal model.
  // Throws std::runtime_error if the UAV flies a plan this planner did not send.
  UavState Predict(int i, double t_s) const;
  int samples_used(int i) const;  // in the last Predict window (for the log)

 private:
  UavState FlyFrom(int i, const StateSample& m, double t_s) const;
  Scenario s_;
  double window_;
  std::map<int, std::deque<StateSample>> samples_;
  std::map<int, std::vector<TimedPlan>> plans_;
};

}  // namespace apiary::service
