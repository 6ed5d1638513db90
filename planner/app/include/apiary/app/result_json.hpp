// JSON forms of the core's results: the plan file `apiary plan` writes and
// `apiary evaluate` reads (format "apiary.plan/1", docs/plan-format.md).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"

namespace apiary::app {

nlohmann::json ObjectiveToJson(const Objective& o);
nlohmann::json TraceToJson(const std::vector<TracePoint>& trace);

struct PlanMetadata {
  std::string scenario_file;
  Budget budget;
  int threads = 1;
};

struct FinishedPlan;

// The whole plan: decision vector, objective, per-UAV controls and trajectory samples
// (on the accurate planning grid), convergence trace, seed and scenario. With `finished`
// (app/finish_plan.hpp) the plan is the finished one: its decision vector, the certified
// objective, and the search's objective, the refinement and the certificate beside it.
nlohmann::json PlanToJson(const FormationProblem& problem, const RunResult& run,
                          const PlanMetadata& meta, const FinishedPlan* finished = nullptr);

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
