// Candidates for timing the kernel: near trim (thrust near drag, n near 1, small roll),
// so that rollouts stay inside the model for the whole manoeuvre, as good plans do.
#pragma once

#include <cstdint>

#include "apiary/formation_problem.hpp"

namespace apiary::app {

CandidateBatch NearTrim(const FormationProblem& p, int count, std::uint64_t seed);

}  // namespace apiary::app
