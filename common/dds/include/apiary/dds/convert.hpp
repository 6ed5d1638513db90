// IDL <-> core conversions and the validation of every sample that comes from outside.
//
// Check* functions return an empty string for a valid sample, else one line naming the
// field, the value and the rule. They never throw.
#pragma once

#include <string>
#include <vector>

#include "apiary/certificate.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/problem.hpp"
#include "apiary/scenario.hpp"
#include "apiary_msgs.h"

namespace apiary::dds {

namespace msg = apiary_msgs::msg::dds_;

// ---- Problem ----
msg::EvalProblem_ ProblemToMsg(const Scenario& s, std::uint32_t job_id, Kernel kernel);
// Rebuilds the scenario; throws ValidationError / std::invalid_argument if it is not valid.
Scenario ProblemFromMsg(const msg::EvalProblem_& m);
// The problem with the kernel the planner chose; throws std::invalid_argument if this CPU
// cannot run it (a worker must not evaluate with another kernel: costs would differ in
// their last bits, and so could the plan).
FormationProblem FormationProblemFromMsg(const msg::EvalProblem_& m);

// ---- Batches and results ----
std::string CheckBatch(const msg::EvalBatch_& b, std::uint32_t job_id, int dimension);
void FillResult(msg::EvalResult_& r, const std::vector<Objective>& objectives);
std::string CheckResult(const msg::EvalResult_& r);
Objective ResultAt(const msg::EvalResult_& r, int k);

// ---- States ----
msg::UavState_ StateToMsg(int uav_id, std::uint64_t seq, double sim_time_s, const UavState& s,
                          std::uint32_t plan_id, std::uint8_t phase);
UavState StateFromMsg(const msg::UavState_& m);
std::string CheckState(const msg::UavState_& m);

// ---- Plans ----
struct PlanContext {
  std::uint32_t job_id = 0, plan_id = 0, revision = 1;
  double start_sim_time_s = 0, start_unix_time_s = 0, time_scale = 1;
  const Certificate* certificate = nullptr;      // of the plan; required
  std::vector<double> planned_terminal_error_m;  // per UAV, the planner's accurate model
};
// The plan message for UAV index `uav` of a decision vector; `predicted` is the plan's
// rollout on the reference grid (its terminal states).
msg::ControlPlan_ PlanToMsg(const FormationProblem& p, const Eigen::VectorXd& x, int uav,
                            const Trajectory& predicted, const PlanContext& ctx);
// Checks a plan against the agent's own scenario (segment count, bounds, finiteness, and
// d_safe / d_comm no looser than the scenario's).
std::string CheckPlan(const msg::ControlPlan_& m, const Scenario& s, int uav_id);

// Report kinds (AgentReport_.kind).
enum ReportKind : std::uint8_t {
  kPlanAccepted = 0,
  kPlanRejected = 1,
  kSafeBreach = 2,
  kCommBreach = 3,
  kArrived = 4,
  kPlanStarted = 5,  // the agent switched to the plan (at its start time)
  kUavLost = 6,      // no state from other_uav_id within the liveness deadline
  kUavBack = 7,      // a lost UAV's state arrived again
};
// Planner phases (PlannerStatus_.phase).
enum PlannerPhase : std::uint8_t {
  kIdle = 0,
  kWaitingForStates = 1,
  kOptimising = 2,
  kDone = 3,  // planned: the first plan of the job is published
  kFailed = 4,
  kRevised = 5,
  kComplete = 6,
  kConflict = 7,
};
// Agent phases (UavState_.phase).
enum AgentPhase : std::uint8_t { kHolding = 0, kFlying = 1, kArrivedPhase = 2 };

}  // namespace apiary::dds
