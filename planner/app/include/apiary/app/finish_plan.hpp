// What happens to the global search's best plan before anyone sees it: the local
// refinement stage on the accurate model (the least time; apiary/refine.hpp), then the
// certificate on the accuracy reference (apiary/certificate.hpp). `apiary plan`,
// `apiary-planner` and `apiary reproduce` all finish their plans here.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "apiary/certificate.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"
#include "apiary/refine.hpp"

namespace apiary::app {

struct FinishedPlan {
  Eigen::VectorXd x;                   // the plan: refined when that improved it
  Objective search;                    // the global search's best, on the search model
  std::optional<RefineResult> refine;  // when the stage ran
  Certificate certificate;             // of x, on the reference grid
};

// The refinement settings a scenario implies: its accurate model (cptd.max_step_s) for the
// grid, half of it for the polish, its tolerance for the final check.
RefineSettings RefineSettingsFor(const Scenario& s);

// Refines (if `refine`) and certifies the search's best plan. Deterministic.
FinishedPlan FinishPlan(const FormationProblem& problem, const RunResult& run, bool refine);

nlohmann::json CertificateToJson(const Scenario& s, const Certificate& c);
nlohmann::json RefineToJson(const RefineResult& r);

// The lines `apiary plan` prints for a finished plan (search, refinement, certificate).
std::string DescribeFinishedPlan(const Scenario& s, const FinishedPlan& f);

}  // namespace apiary::app
