// The planner role: plans a reconfiguration from the agents' live states over DDS, and
// keeps replanning while the swarm flies it (docs/closed-loop.md).
//
// Waits (bounded) for a fresh state from every UAV of the scenario, predicts each UAV to the
// plan's start (now + --deadline-s), builds the problem from those states and the
// scenario's target formation, runs the optimiser through the DDS worker farm (anytime: cut
// at the deadline), publishes progress on rt/apiary/planner/status and the plan on
// rt/apiary/uav<ID>/plan. Every --replan-period-s it re-plans the rest of the manoeuvre
// from the latest states (warm-started refinement) and publishes a revision. It reports
// UAVs that fall silent and other planners commanding the same UAVs. With --serve it then
// takes formation requests from rt/apiary/formation/request. A missing or stale state is
// an error on the status topic and the console, never a plan built on guessed states.
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <optional>
#include <string>

#include "apiary/app/run_options.hpp"
#include "apiary/dds/farm_evaluator.hpp"
#include "apiary/flight.hpp"
#include "apiary/scenario.hpp"
#include "apiary_msgs.h"

namespace apiary::service {

namespace msg = apiary_msgs::msg::dds_;

// The planner's own bounds on what a formation request may ask (docs/security.md): a
// request comes from the network, so the planner, not the sender, decides how much work it
// is worth and how loose the separation may be.
struct RequestLimits {
  long long max_evaluations = 5'000'000;  // the largest budget a request may ask for
};

struct PlannerOptions {
  std::string scenario;
  int domain = 0;
  std::string network = "loopback", qos;
  std::string security;  // identity directory (docs/security.md); empty: plain mode
  app::RunOptions run;
  std::string workers_mode = "local";
  int min_workers = 0;
  double worker_wait_s = 10;
  double state_timeout_s = 10;
  double state_max_age_s = 2;
  SimClock clock;
  // The closed loop (docs/closed-loop.md). A job's first plan starts deadline_s (wall)
  // after the states are in: the search stops in time for refinement and certificate, the
  // best certified plan is published before its start, or none (the job fails).
  double deadline_s = 10;
  // Revisions start at the current revision's segment boundaries: the first at least
  // replan_period_s (simulated) after the previous one; 0: open loop.
  double replan_period_s = 10;
  double revision_deadline_s = 0.5;  // wall s between a revision's planning and its start
  double min_remaining_s = 0;        // simulated s: no revision when less than this is left
  double estimate_window_s = 10;     // simulated s of states the estimate smooths over
  double liveness_s = 2;             // wall s without a UAV's state: reported lost
  // The first plan's start (simulated s on the swarm clock) instead of now + deadline_s:
  // the same states at the same instant make the same problem, bit for bit (tests).
  std::optional<double> start_at_s;
  bool follow = true;  // after publishing: revisions, liveness and arrivals to the end
  bool serve = false;
  std::string output;
  dds::FarmOptions farm;
  bool refine = true;  // the local refinement stage after the global search
  RequestLimits limits;
};

// Registers every option of apiary-planner on `app`, bound to `o`.
void RegisterPlannerOptions(CLI::App& app, PlannerOptions& o);

// Applies a ground station's formation request to `s` (a copy of the planner's scenario):
// "" if it is valid, else why not (field, value and rule). A request may tighten d_safe
// and d_comm, never loosen them below / above the scenario's. No network.
std::string ApplyFormationRequest(const msg::FormationRequest_& r, Scenario& s,
                                  const RequestLimits& limits = {});

class Planner {
 public:
  Planner(const PlannerOptions& o, Scenario base);
  ~Planner();
  // Once: plan the scenario file's target; 0 on success. Serve: answer requests until `stop`.
  int Run(const std::atomic<bool>& stop);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace apiary::service
