// What the scalar rollout and the batch kernels share: the end of a rollout, from its
// running sums to the Objective, so both score a rollout the same way (including the
// penalty of one that left the model).
#pragma once

#include <algorithm>
#include <cmath>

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
  // For a rollout that left the model: the fraction (0..1) of the last, failing step
  // before the first limit was crossed, by linear interpolation of the crossing.
  double exit_fraction = 0;
};

// The fraction of a step from (v0, g0) to (v1, g1) before the first of the limits
// v > v_min, |gamma| < gamma_max is crossed: 0 for a non-finite end state.
inline double ExitFraction(double v0, double g0, double v1, double g1, const ModelLimits& lim) {
  double f = 1.0;
  if (!(v1 == v1) || !(g1 == g1)) return 0.0;  // NaN
  if (!(v1 > lim.v_min_mps)) f = std::min(f, (v0 - lim.v_min_mps) / (v0 - v1));
  const double a0 = std::abs(g0), a1 = std::abs(g1);
  if (!(a1 < lim.gamma_max_rad)) f = std::min(f, (lim.gamma_max_rad - a0) / (a1 - a0));
  return std::min(1.0, std::max(0.0, f));
}

// x, y, z: the UAVs' final positions (m).
Objective FinishObjective(const Scenario& sc, const RolloutTotals& t, const double* x,
                          const double* y, const double* z);

}  // namespace apiary::detail
