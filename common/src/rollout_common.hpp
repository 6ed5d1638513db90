// What the scalar rollout and the batch kernels share: the end of a rollout, from its
// running sums to the Objective, so both score a rollout the same way (including the
// penalty of one that left the model).
#pragma once

#include "apiary/problem.hpp"
#include "apiary/scenario.hpp"

namespace apiary::detail {

struct RolloutTotals {
  double dt_p;           // segment length (s)
  double h;              // RK4 step (s)
  int steps_done;        // steps completed inside the model
  bool in_model;         // never left it
  double sum_collision;  // sum over grid points of the pair terms, first point at half weight
  double sum_comm;
  double last_collision;  // the terms at the last grid point (to halve its weight)
  double last_comm;
};

// x, y, z: the UAVs' final positions (m).
Objective FinishObjective(const Scenario& sc, const RolloutTotals& t, const double* x,
                          const double* y, const double* z);

}  // namespace apiary::detail
