// What an agent needs around apiary::UavFlight (apiary/flight.hpp): the disturbances of its
// simulated world, the sensor that publishes its state, the history it checks breaches
// against, and the breaches themselves. No DDS here: tested on its own.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>

#include "apiary/flight.hpp"
#include "apiary/model.hpp"
#include "apiary/rng.hpp"

namespace apiary::agent {

// The agent's disturbances (docs/closed-loop.md); every one is off by default. The agent
// integrates its true, disturbed dynamics; the planner sees only what the sensor publishes.
struct Disturbances {
  double wind_mps = 0;          // constant wind speed (m/s), the same for every UAV
  double wind_towards_deg = 0;  // the direction it blows towards, from +x towards +y
  double gust_mps = 0;          // gusts: standard deviation per horizontal axis (m/s), per UAV
  double gust_tau_s = 10;       // gusts: correlation time (s, simulated)
  double drag_error = 0;        // true drag coefficient = nominal * (1 + drag_error)
  double thrust_error = 0;      // thrust produced = commanded * (1 + thrust_error)
  double location_error_m = 0;  // published x, y, z: + N(0, sigma^2) each, per sample
  double delay_s = 0;           // each state sample is published this long (simulated s) late
  double drop = 0;              // probability that a state sample is never published
  std::uint64_t seed = 1;       // with the UAV id: every random draw of this agent

  // "none", "moderate" or "strong" (the levels docs/results.md measures); throws
  // std::invalid_argument naming the value otherwise.
  static Disturbances Level(const std::string& name);
  bool any() const;
  // Throws std::invalid_argument naming the field, the value and the rule.
  void Validate() const;
  std::string Describe() const;  // one line, for the log
};

// The true conditions a UAV flies in: the constant wind plus its own gusts (a first-order
// Gauss-Markov process per horizontal axis, exact discretisation), drag and thrust off.
TrueConditions MakeTrueConditions(const Disturbances& d, int uav_id);

// The agent's sensor: location error and dropped samples, drawn from the agent's seed in the
// order samples are taken, and the publication delay.
class Sensor {
 public:
  Sensor(const Disturbances& d, int uav_id);
  // A sample of the true state at t: the state to publish (noisy), or nothing if dropped.
  std::optional<UavState> Measure(const UavState& truth);
  double delay_s() const { return delay_; }

 private:
  Rng rng_;
  double sigma_, drop_, delay_;
};

// The UAV's own true states of the last `keep_s` simulated seconds, by time.
class StateHistory {
 public:
  explicit StateHistory(double keep_s) : keep_(keep_s) {}
  void Add(double t, const UavState& s);
  // Linear interpolation at t, if t is inside the history.
  std::optional<UavState> At(double t) const;

 private:
  double keep_;
  std::deque<std::pair<double, UavState>> h_;
};

// The agent's rule for a plan that passed its sender and content checks: "" to fly it,
// else why not. Revisions only go forward ((job, revision) above the one the UAV has), and
// never back in time (its start not before the UAV's simulated time `now_s`).
std::string CheckRevision(std::uint32_t job, std::uint32_t revision, std::uint32_t plan_job,
                          std::uint32_t plan_revision, double plan_start_s, double now_s);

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
