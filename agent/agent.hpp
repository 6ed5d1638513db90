// The agent role: one simulated UAV in simulated time that never stops (docs/closed-loop.md).
//
// From --start-sim-s on (default: its own start) the UAV flies: holding (trimmed straight
// flight) until a plan's start, each plan's revision from its start time and from where the
// UAV really is, holding again after the last one ends. It integrates its true dynamics
// (with the seeded disturbances of --disturbance / --wind-mps etc.) on the accuracy
// reference's grid and publishes what its sensor measures on rt/apiary/uav<ID>/state, at
// --rate-hz of simulated time. It takes plans from rt/apiary/uav<ID>/plan only from its
// planner, refuses older revisions and plans whose start time has passed, watches every
// other UAV's state (breaches, liveness) and reports on rt/apiary/uav<ID>/report.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <limits>
#include <memory>
#include <string>

#include "apiary/flight.hpp"
#include "apiary/scenario.hpp"
#include "flight.hpp"

namespace apiary::service {

struct AgentOptions {
  std::string scenario;
  int uav = 0;
  int domain = 0;
  std::string network = "loopback", qos;
  std::string security;  // identity directory (docs/security.md); empty: plain mode
  SimClock clock;
  // Simulated time at which the UAV is at its scenario start state (NaN: the agent's own
  // start). Started later, it begins where holding from there has brought it.
  double start_sim_s = std::numeric_limits<double>::quiet_NaN();
  double rate_hz = 10.0;    // state samples per simulated second
  double liveness_s = 2.0;  // wall seconds without a UAV's state before it is reported lost
  agent::Disturbances disturbances;
  std::string truth_log;  // CSV of the true state at every integration step ("": none)
  bool exit_after_arrival = false;
  double max_wall_s = 0;  // 0: run until stopped
  int nice = 0;           // CPU priority decrease, applied in main before any thread
  // The planner this agent flies for: its participant name, and with security on its
  // certificate's CN. Plans from any other participant are refused and reported.
  std::string planner = "planner";
};

// Registers every option of apiary-agent on `app`, bound to `o`.
void RegisterAgentOptions(CLI::App& app, AgentOptions& o);
// --disturbance LEVEL and the options that override its values (--wind-mps, ...).
void AddDisturbanceOptions(CLI::App& app, agent::Disturbances& d);

class Agent {
 public:
  // Throws std::invalid_argument if --uav is not a UAV of the scenario.
  Agent(const AgentOptions& o, const Scenario& s);
  ~Agent();
  // Holds, flies the plans it gets, reports; until `stop` (or arrival / --max-wall-s).
  int Run(const std::atomic<bool>& stop);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace apiary::service
