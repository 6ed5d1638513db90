// The demo launcher role: the main job. Starts, on loopback and a domain of its own, one
// agent per UAV of the scenario, the workers and the planner, all on one simulated clock;
// the planner plans from the agents' states through the worker farm and revises the plan
// while the agents fly it (closed loop, docs/closed-loop.md), in accelerated time, with the
// agents' disturbances if asked. Prints a summary, with the simulation's ground truth, and
// succeeds only if the planner succeeded, every agent arrived within the tolerance, and no
// breach was seen or happened. Every process it started is stopped before Run returns.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "apiary_msgs.h"

namespace apiary::service {

namespace msg = apiary_msgs::msg::dds_;

struct DemoOptions {
  std::string scenario_file;
  int workers = 2, domain = 42, worker_threads = 1;
  double time_scale = 10, timeout_s = 600;
  std::string logs = "out/demo-logs", output = "out/demo_plan.json";
  std::vector<std::string> planner_args, agent_args;
  std::string disturbance = "none";  // the agents' level (docs/closed-loop.md)
  std::uint64_t seed = 1;            // the disturbances' seed
  double replan_period_s = 10;       // the planner's; 0: open loop
  double deadline_s = 20;            // the planner's: its first plan starts this long after
                                     // the states (wall s): the default budget fits, uncut
  // auto: a fresh deployment (scripts/apiary-security.sh) for this run, removed after it;
  // off: plain mode; else a deployment directory holding one identity per process.
  std::string security = "auto";
  bool time_scale_given = false, deadline_given = false;  // on the command line

  // Swarms above kLargeSwarm UAVs (docs/scenarios.md, "The demo at scale"), unless the
  // command line says otherwise: time scale 2 and 100 / N samples per simulated second
  // (every agent reads every other's states, N^2 samples), agents at nice 10, a deadline
  // of 60 s (150 s above 30 UAVs) for the construction and its refinement, a longer
  // wait for the states, and above 30 UAVs --security auto in plain mode (50 secured
  // agents did not keep their states fresh here). Returns what it changed, for the log.
  static constexpr int kLargeSwarm = 10;
  std::string FitToSwarm(int num_uavs);
};

void RegisterDemoOptions(CLI::App& app, DemoOptions& o);

// What the demo saw, and the verdict on it (no network: unit-tested).
struct DemoOutcome {
  std::string scenario_name;
  int num_uavs = 0;
  std::optional<msg::PlannerStatus_> done;   // the planner's final status
  std::map<int, msg::AgentReport_> arrived;  // by UAV id
  std::vector<msg::AgentReport_> breaches, rejections;
  std::map<int, msg::ControlPlan_> plans;  // the plan each UAV was sent, by UAV id
  double tolerance_m = 1;                  // the scenario's formation tolerance
  double d_safe_m = 0, d_comm_m = 0;       // the scenario's
  // The simulation's ground truth (the agents' --truth-log): per UAV the true terminal
  // formation error, and the true pair distances over the manoeuvre. Empty if not read.
  std::map<int, double> true_error_m;
  double true_min_pair_m = 0, true_max_pair_m = 0;
  // ... and per UAV |V_i - V_centre| at the end (m/s): how fast the formation drifts apart
  // while it holds. With matched terminal velocities it must be within the tolerance.
  std::map<int, double> true_velocity_error_mps;
  bool velocity_match = false;
  double velocity_tolerance_mps = 1;
  std::optional<msg::PlannerStatus_> last;  // the planner's last status (revisions)
  bool failed = false;
  std::string why;

  // UAVs whose flown terminal error exceeds the tolerance, as "id (error m)": the true
  // error where the ground truth was read, else the agents' own.
  std::vector<std::string> OutOfTolerance() const;
  // Reads the agents' truth logs; "" or why not.
  std::string ReadTruth(const std::string& logs, int centre_id,
                        const std::map<int, std::array<double, 3>>& offsets);
  // The planner succeeded, every agent arrived within the tolerance, no breach, no rejection.
  bool ok() const;
  void Print(std::FILE* out) const;
};

class Demo {
 public:
  explicit Demo(DemoOptions o) : o_(std::move(o)) {}
  // Runs the swarm until the outcome is known, `stop` or the timeout; stops every process.
  DemoOutcome Run(const std::atomic<bool>& stop);

 private:
  DemoOptions o_;
};

}  // namespace apiary::service
