// The constructive start: a plan built without a global search, for swarms too large for
// one (docs/optimizers.md, "Large swarms").
//
// Once the formation's end place is fixed, the UAVs are independent: every UAV's terminal
// error depends on its own controls only; only the pair constraints couple them. So, for
// one common segment length dt_p: every UAV's trim (steady flight at its initial speed and
// flight-path angle, wings level) is flown to the end, and the formation is placed where it
// needs the least squared displacement (its centre at the mean of trim end point - target
// offset; the seed moves it); then every UAV, the centre too, is solved alone for its place
// (3 residuals, its 3 n_p controls: projected, damped minimum-norm Levenberg-Marquardt from
// its trim, with its speed and flight-path hinges and a homotopy on the goal; with matched
// terminal velocities 3 more, for one common velocity). dt_p is the
// least (to a factor) at which every UAV converges, times `dt_factor` for room. The pair
// constraints are left to the refinement stage (refine.hpp), which repairs the start at its
// T and then lowers T: Construct is its start.
// Deterministic: fixed counts, the UAVs solved in any order on any number of threads.
// Implemented in refine.cpp, beside the refinement's rollouts and hinges it reuses.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "apiary/scenario.hpp"

namespace apiary {

struct ConstructSettings {
  double h_max_s = 0.5;      // largest RK4 step of the construction grid (s); RK4 on
                             // the speed equation is unstable above ~2 s at 200 m/s
  double tol_m = 1.0;        // a UAV converged within this of its place (m)
  int max_iterations = 40;   // LM iterations per UAV solve and homotopy step
  int homotopy_steps = 8;    // the goal moved from the trim's end point in this many steps
  double stage_tol_m = 100;  // an intermediate homotopy step converged within this (m)
  // With matched terminal velocities (Scenario::terminal_velocity), each UAV is also solved
  // for the common velocity (ConstructResult::velocity_goal_mps) within these (m/s).
  double velocity_tol_mps = 0.1;
  double stage_velocity_tol_mps = 10;
  double dt_start_s = 4;         // the least dt_p is searched up from here ...
  double grow = 1.5;             // ... by this factor to the first success, then
  int bisections = 4;            // bisected this many times
  double dt_factor = 1.5;        // the start's dt_p = least dt_p * this (the first rung
                                 // of the planner's ladder, app::kConstructDtFactors)
  double speed_margin_mps = 10;  // hinge v >= v_min + margin
  double gamma_limit_rad = 1.3;  // hinge |gamma| <= min(limit, gamma_max - 0.01)
  int threads = 1;               // UAV solves in parallel (the result does not depend on it)
  // 0: the construction as described. Otherwise its seed perturbs the formation's
  // placement by up to +-placement_jitter times the rms displacement, per axis (a start of
  // its own for the refinement; perturbing the controls instead sent long rollouts out of
  // the model).
  std::uint64_t seed = 0;
  double placement_jitter = 0.1;
};

struct ConstructResult {
  bool found = false;     // every UAV converged at the returned dt_p
  Eigen::VectorXd x;      // the decision vector (3 N n_p controls, dt_p); always set (no_dt:
                          // every UAV on its trim at the largest dt_p)
  std::string status;     // found, failed_at_margin, no_dt
  double dt_min_s = 0;    // the least dt_p found at which every UAV converged
  int tries = 0;          // dt_p values tried
  int lm_iterations = 0;  // of the solves at the returned dt_p
  // With matched terminal velocities: the velocity every UAV was solved for (the mean
  // initial heading at the mean initial speed); zero otherwise.
  std::array<double, 3> velocity_goal_mps{0, 0, 0};
  double wall_s = 0;  // informational only
};

ConstructResult Construct(const Scenario& scenario, const ConstructSettings& settings);

}  // namespace apiary
