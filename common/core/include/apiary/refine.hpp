// Local refinement ("the least time") of a plan from the global search: a deterministic
// minimum-T continuation with Levenberg-Marquardt repairs on an accurate RK4 grid.
//
//   1. Grid: RK4 with k = ceil(dt_p0 / h_max) steps per segment, fixed for the whole stage
//      (h = dt_p / k <= h_max while T only goes down).
//   2. Residuals: terminal formation (p_i(T) - p_m(T) - r_i) / L, i != m (with matched
//      terminal velocities also tau (V_i(T) - V_m(T)) / L, scenario.hpp), and hinge residuals
//      of the path constraints (with margins) at every grid point: pair distances in
//      [d_safe + m, d_comm - m], v >= v_min + m_v, |gamma| <= gamma_limit. Exact Jacobian by
//      forward-mode AD (Eigen::AutoDiffScalar) of apiary::dynamics, per UAV over its 3 n_p + 1
//      local variables.
//   3. Repair at fixed T: projected Levenberg-Marquardt on the controls scaled to [0, 1] by
//      their bounds (small damping: a near minimum-norm step, so the controls stay close to
//      the previous solution); a variable the step would carry past a bound is fixed there
//      and the step re-solved for the others. Until every residual is within tolerance.
//   4. Continuation: T' = T - delta (dt_p rescaled, controls moved along the minimum-norm
//      tangent dz/dT of the last accepted point), re-repair; success -> accept,
//      delta *= grow; failure -> delta *= shrink; stop when delta < min_delta or a count
//      runs out.
//   5. Polish: the least-T point re-repaired at its T on a finer grid (h <= polish_h_max_s).
//   6. Acceptance: the result is checked against every constraint (no margins) on its grid
//      and on a grid twice as fine (with matched terminal velocities, |V_i - V_m| too);
//      never worse than the start (else x0 unchanged).
// Every stop is by a count: the result is bit-identical run to run, whatever `threads`.
// No output.
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "apiary/scenario.hpp"

namespace apiary {

struct RefineSettings {
  double h_max_s = 0.1;           // largest RK4 step of the refinement grid (s)
  double formation_tol_m = 0.01;  // accepted terminal error per UAV, refinement grid (m)
  double repair_tol_m = 0.001;    // an LM repair aims at this formation error (m)
  double fine_check_tol_m = 1.0;  // accepted terminal error on the 2x finer grid (m)
  // With matched terminal velocities (Scenario::terminal_velocity): the same three levels
  // for |V_i - V_m| at T (m/s); the velocity residuals are tau (V_i - V_m) / 1 km.
  double velocity_tol_mps = 0.01;
  double repair_velocity_tol_mps = 0.001;
  double fine_velocity_tol_mps = 1.0;
  // Counts (the only stop criteria).
  int max_lm_per_repair = 25;     // LM iterations (Jacobians) per repair
  int max_lm_start_repair = 200;  // ... for the repair of the start at its own T
  int max_lm_total = 3000;
  // Fail fast (0: off): a continuation try (never the start's repair or the polish) is
  // abandoned at iteration >= fail_fast_after when its cost
  // 0.5 |r|^2 fell by less than 1/fail_fast_ratio over the last 3 iterations.
  double fail_fast_ratio = 0;
  int fail_fast_after = 6;    // LM iterations over the whole stage
  int max_steps = 400;        // continuation steps tried (accepted or not)
  double delta0_s = 1.0;      // first decrease of T (s)
  double delta_max_s = 8.0;   // largest decrease per step (s)
  double delta_min_s = 0.01;  // stop when delta falls below this (s)
  double grow = 1.5, shrink = 0.5;
  bool secant_predictor = false;    // true: secant of the last two accepted points; false: the
                                    // minimum-norm tangent dz/dT at the last one (default)
  bool retry_with_tangent = false;  // a failed secant try is retried with the tangent
  // Endgame after the continuation stops (0 rounds: off): LM with dt_p free and the residual
  // endgame_weight * (T - (T_cur - endgame_span_s)) / 1 s, endgame_iterations iterations,
  // then a fixed-T repair and a short continuation from there.
  int endgame_rounds = 0;
  double endgame_span_s = 2.0;
  double endgame_weight = 1e-3;
  int endgame_iterations = 30;
  // Polish: the final point re-repaired at its T with RK4 steps <= polish_h_max_s (0: off);
  // the result then reports k_f = ceil(dt_p / polish_h_max_s) as substeps_per_segment.
  double polish_h_max_s = 0.05;
  int polish_lm_iterations = 50;
  // Margins of the path constraints used by the repairs (the final check uses none).
  double pair_margin_m = 20;     // d_safe + m <= d_ij <= d_comm - m
  double speed_margin_mps = 10;  // v >= v_min + m
  double gamma_limit_rad = 1.3;  // |gamma| <= min(gamma_limit, gamma_max - 0.01)
  // A repair succeeds when the formation error <= repair_tol_m and every hinge (in its own
  // unit) is below these slacks (fractions of the margins, so the true limits hold).
  double hinge_slack = 0.5;  // fraction of each margin a converged repair may use
  double lm_lambda0 = 1e-6;  // initial damping (relative to max diag of J^T J)
  // Anytime use (the planner's deadline): every repair (the start's too), the continuation,
  // the endgame and the polish stop at the first iteration after this instant; the result
  // is the best point accepted by then (checked as always), or the start. Only a stage cut
  // by it depends on the machine's speed.
  std::optional<std::chrono::steady_clock::time_point> stop_at;
  // Threads for the UAVs' rollouts (used from 8 UAVs up; the result does not depend on it).
  int threads = 1;
};

struct RefineResult {
  Eigen::VectorXd x;  // the refined plan, or x0 unchanged when !improved
  bool improved = false;
  std::string status;
  int lm_iterations = 0;       // Jacobian evaluations (LM iterations), all repairs
  int continuation_steps = 0;  // accepted decreases of T
  int continuation_tries = 0;  // tried decreases
  double T_start = 0, T_end = 0;
  double max_formation_error_m = 0;       // of x, on the refinement grid
  double max_velocity_error_mps = 0;      // of x, worst |V_i - V_m| at T, refinement grid
  double fine_formation_error_m = 0;      // of x, on the grid twice as fine
  double start_formation_error_m = 0;     // of x0, on the refinement grid
  double min_pair_m = 0, max_pair_m = 0;  // of x, all pairs, all grid points
  double min_speed_mps = 0, max_abs_gamma_rad = 0;
  int substeps_per_segment = 0;  // k
  double wall_s = 0;             // informational only (never used to stop)
};

RefineResult Refine(const Scenario& scenario, const Eigen::VectorXd& x0,
                    const RefineSettings& settings);

// The refinement settings a scenario implies (apiary plan and apiary-planner use them): its
// accurate model (cptd.max_step_s) for the grid, half of it for the polish, its tolerance
// for the final check, and a repair abandoned once it stops converging fast.
RefineSettings RefineSettingsFor(const Scenario& s);

}  // namespace apiary
