// The paper's V5 (config/scenarios/paper_v5.yaml), loaded once: the scenario the agents,
// the planner and the worker of the DDS targets hold, and a plan near trim for it.
#pragma once

#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/rng.hpp"
#include "fuzz_support.hpp"

namespace apiary::fuzz {

inline const Scenario& V5Scenario() {
  static const Scenario s =
      LoadScenarioString(ReadSourceFile("config/scenarios/paper_v5.yaml"), "paper_v5.yaml");
  return s;
}

inline const FormationProblem& V5Problem() {
  static const FormationProblem p(V5Scenario(), Kernel::kScalar);
  return p;
}

// Trim controls (level flight at the start state) in every segment, dt_p drawn in its bounds.
inline Eigen::VectorXd V5Trim(std::uint64_t seed = 1, double spread = 0) {
  Rng rng(seed);
  Eigen::VectorXd x(V5Problem().dimension());
  V5Problem().SampleNearTrim(rng, spread, x);
  return x;
}

}  // namespace apiary::fuzz
