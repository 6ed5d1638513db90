// The agent role: one simulated UAV.
//
// Holds its scenario start state (simulation paused) and publishes it on
// rt/apiary/uav<ID>/state; on a valid plan from rt/apiary/uav<ID>/plan it integrates the
// plan with its own finer RK4, waits for the plan's start time, and flies it in
// accelerated simulated time, publishing its state at --rate-hz of simulated time. It
// watches every other UAV's state and reports on rt/apiary/uav<ID>/report: the plan
// accepted or rejected (malformed plans are never flown), each d_safe / d_comm breach as
// it begins, and on arrival its terminal formation error relative to the centre UAV.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <string>

#include "apiary/scenario.hpp"

namespace apiary::service {

struct AgentOptions {
  std::string scenario;
  int uav = 0;
  int domain = 0;
  std::string network = "loopback", qos;
  std::string security;       // identity directory (docs/security.md); empty: plain mode
  double rate_hz = 2.0;       // state samples per simulated second while flying
  double hold_rate_hz = 5.0;  // state samples per wall second while holding
  bool exit_after_arrival = false;
  double max_wall_s = 0;  // 0: run until stopped
  // The planner this agent flies for: its participant name, and with security on its
  // certificate's CN. Plans from any other participant are refused and reported.
  std::string planner = "planner";
};

// Registers every option of apiary-agent on `app`, bound to `o`.
void RegisterAgentOptions(CLI::App& app, AgentOptions& o);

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
