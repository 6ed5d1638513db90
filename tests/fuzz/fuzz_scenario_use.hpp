// What a process does next with a scenario it accepted, bounded so that a valid but huge
// scenario (10000 segments x 100000 substeps is valid) costs no more than a few
// milliseconds per input: build the problem, then roll out a few candidates with the
// problem's kernel.
#pragma once

#include <memory>
#include <vector>

#include "apiary/formation_problem.hpp"
#include "apiary/rng.hpp"
#include "apiary/scenario.hpp"
#include "fuzz_support.hpp"

namespace apiary::fuzz {

// RK4 steps of one rollout (all UAVs), and the most a fuzz input may cost.
inline double RolloutSteps(const Scenario& s) {
  return static_cast<double>(s.num_uavs()) * s.cptd.segments * s.cptd.substeps;
}
constexpr double kMaxSteps = 50000;
constexpr int kMaxDimension = 100000;

// Rolls out the box's corners and centre and a candidate near trim, in one batch (the batch
// kernel if the problem has one). Skipped for a scenario too large to roll out per input.
inline void RollOutAFew(const char* surface, const FormationProblem& p) {
  const Scenario& s = p.scenario();
  if (RolloutSteps(s) * 4 > kMaxSteps || p.dimension() > kMaxDimension) return;
  CandidateBatch X(p.dimension(), 4);
  X.col(0) = p.lower();
  X.col(1) = p.upper();
  X.col(2) = 0.5 * (p.lower() + p.upper());
  Rng rng(1);
  Eigen::VectorXd trim(p.dimension());
  if (p.SampleNearTrim(rng, 0.2, trim)) {
    X.col(3) = trim;
  } else {
    X.col(3) = X.col(2);
  }
  std::vector<Objective> out(4);
  Guard(surface, [&] { p.EvaluateRange(X, 0, 4, out.data()); });
}

// A scenario that passed Validate() must make a problem (FormationProblem validates again).
inline std::unique_ptr<FormationProblem> MakeProblem(const char* surface, const Scenario& s,
                                                     Kernel kernel) {
  std::unique_ptr<FormationProblem> p;
  if (!Guard(surface, [&] { p = std::make_unique<FormationProblem>(s, kernel); })) {
    Finding(surface, "a scenario that passed Validate() was refused by FormationProblem");
  }
  return p;
}

}  // namespace apiary::fuzz
