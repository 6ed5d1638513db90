// An agent's own flight of a plan, and the breaches it sees.
//
// The agent integrates its plan with its own RK4 (steps_per_segment steps per segment, finer
// than the planner's) before it starts flying, then reads its state at any simulated time
// by linear interpolation between those steps. No DDS here: tested on its own.
#pragma once

#include <map>
#include <optional>
#include <vector>

#include "apiary/model.hpp"
#include "apiary/scenario.hpp"

namespace apiary::agent {

class Flight {
 public:
  Flight(const UavState& initial, double dt_p_s, const std::vector<Control>& controls,
         const Airframe& airframe, const ModelLimits& limits, int steps_per_segment);
  double duration_s() const { return duration_; }
  // Time (s from the start) at which the flight left the model, if it did.
  std::optional<double> left_model_at() const { return left_at_; }
  // State at time t after the start, t clamped to [0, duration].
  UavState At(double t) const;

 private:
  std::vector<UavState> samples_;
  double h_ = 0, duration_ = 0;
  std::optional<double> left_at_;
};

// Tracks every pair (this UAV, other) and reports a breach when it begins: a pair that
// stays inside d_safe for many samples is one breach, not many.
class BreachMonitor {
 public:
  enum class Kind { kSafe, kComm };
  struct Event {
    Kind kind;
    int other;
    double distance_m;
  };
  BreachMonitor(double d_safe_m, double d_comm_m) : d_safe_(d_safe_m), d_comm_(d_comm_m) {}
  std::optional<Event> Observe(int other, double distance_m);
  int breaches() const { return breaches_; }

 private:
  struct PairState {
    bool safe = false, comm = false;
  };
  double d_safe_, d_comm_;
  std::map<int, PairState> pairs_;
  int breaches_ = 0;
};

}  // namespace apiary::agent
