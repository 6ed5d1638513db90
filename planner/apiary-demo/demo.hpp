// The demo launcher role: the main job. Starts, on loopback and a domain of its own, one
// agent per UAV of the scenario, the workers and the planner; the planner plans from the
// agents' states through the worker farm; the agents fly the plan in accelerated time and
// report. Prints a summary and succeeds only if the planner succeeded, every agent arrived,
// and no agent saw a breach. Every process it started is stopped before Run returns.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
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
  double time_scale = 40, timeout_s = 600;
  std::string logs = "out/demo-logs", output = "out/demo_plan.json";
  std::vector<std::string> planner_args;
  // auto: a fresh deployment (scripts/apiary-security.sh) for this run, removed after it;
  // off: plain mode; else a deployment directory holding one identity per process.
  std::string security = "auto";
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
  bool failed = false;
  std::string why;

  // UAVs whose flown terminal error exceeds the tolerance, as "id (error m)".
  std::vector<std::string> OutOfTolerance() const;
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
