// Batch rollout kernels: many candidates at once, SIMD across candidates.
//
// Each kernel evaluates `count` candidates exactly as the scalar rollout does (same
// operations in the same order per candidate), W candidates per vector register, with
// SLEEF's vectorised sincos. Results agree with the scalar reference to rounding
// (tests/test_batch_kernel.cpp). Each ISA variant lives in its own translation unit,
// compiled for that ISA only; FastestKernel() (formation_problem.hpp) picks one the running CPU
// supports. The rollout itself is common/core/src/rollout.hpp.
#pragma once

#include <string>

#include "apiary/problem.hpp"
#include "apiary/scenario.hpp"

namespace apiary::detail {

// candidates: `count` decision vectors of sc.dimension() values, one after another
// (an Eigen column-major batch's data); out: `count` objectives.
using BatchKernelFn = void (*)(const Scenario& sc, const double* candidates, int count,
                               Objective* out);

void BatchRolloutAvx512(const Scenario& sc, const double* candidates, int count, Objective* out);
void BatchRolloutAvx2(const Scenario& sc, const double* candidates, int count, Objective* out);
void BatchRolloutSse2(const Scenario& sc, const double* candidates, int count, Objective* out);

}  // namespace apiary::detail
