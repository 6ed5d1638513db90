// JSON forms of the core's results: the plan file `apiary plan` writes and
// `apiary evaluate` reads (format "apiary.plan/1", docs/plan-format.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"

namespace apiary::app {

nlohmann::json ObjectiveToJson(const Objective& o);
nlohmann::json TraceToJson(const std::vector<TracePoint>& trace);

struct FinishedPlan;
struct PipelineResult;

struct PlanMetadata {
  PlanMetadata(std::string file, Budget b, int n_threads)
      : scenario_file(std::move(file)), budget(b), threads(n_threads) {}
  std::string scenario_file;
  Budget budget;
  int threads = 1;
  // The run as asked (recorded under "run"; empty or null: not recorded).
  std::string optimizer;  // e.g. "best" (the file's "optimizer" is then the chosen start's)
  std::string preset;     // the preset file, or "" for the built-in one
  std::optional<std::uint64_t> seed;         // the run's seed (each start's seed derives from it)
  std::string construct;                     // --construct as given
  const PipelineResult* pipeline = nullptr;  // the starts and the one chosen
  // The trajectories' sample step (s): the reference grid's step multiple nearest to it
  // (at least one step), always with t = 0 and T; 0: every step of the grid.
  double trajectory_step_s = kDefaultTrajectoryStepS;
  static constexpr double kDefaultTrajectoryStepS = 1.0;
};

// A digest of everything in a scenario that changes what a plan means (the airframe,
// bounds, constraints, UAVs, targets, CPTD and objective; not its name or description):
// 16 hex digits. A plan records the digest of the scenario it was made for.
std::string ScenarioDigest(const Scenario& s);

// The whole plan: decision vector, objective, per-UAV controls and trajectory samples
// (of the rollout on the reference grid, every meta.trajectory_step_s), convergence trace,
// seed, the run's options and the scenario (its digest and constraints). With `finished`
// (app/finish_plan.hpp) the plan is the finished one: its decision vector, the certified
// objective, and the search's objective, the refinement and the certificate beside it.
nlohmann::json PlanToJson(const FormationProblem& problem, const RunResult& run,
                          const PlanMetadata& meta, const FinishedPlan* finished = nullptr);

// The text of a regular file of at most 1 GiB (a FIFO, device or directory is refused, so
// nothing blocks); throws std::runtime_error naming the file and the rule.
std::string ReadTextFile(const std::string& path);
// Reads `decision_vector` from a JSON file and checks it against the problem: the
// length, every value a finite number inside its bound. Throws std::runtime_error with
// the file, the index, the value and the rule.
Eigen::VectorXd ReadDecisionVector(const std::string& path, const Problem& problem);
// The same from the file's text; `source` names it in errors.
Eigen::VectorXd ParseDecisionVector(const std::string& text, const std::string& source,
                                    const Problem& problem);
// Parses a plan file's JSON: duplicate keys and nesting deeper than 64 levels are refused;
// errors name `source` and never echo more than a few dozen characters of the input.
nlohmann::json ParsePlanJson(const std::string& text, const std::string& source);
Eigen::VectorXd DecisionVectorFromJson(const nlohmann::json& doc, const Problem& problem,
                                       const std::string& source);

// Checks, before any work, that `path` can take an output file: its directory exists and is
// writable; it is not a directory, a device, a symlink or another non-regular file; and it is
// none of `inputs` (the files the run reads). Throws std::runtime_error naming the rule.
void CheckOutputPath(const std::string& path, const std::vector<std::string>& inputs = {});
// Writes via a fresh temporary file in the same directory and a rename, so that a failed
// write never leaves half a file or a temporary behind; the same checks as CheckOutputPath.
void WriteJsonFile(const std::string& path, const nlohmann::json& doc);

}  // namespace apiary::app
