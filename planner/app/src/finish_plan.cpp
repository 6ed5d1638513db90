#include "apiary/app/finish_plan.hpp"

#include <cstdio>

#include "apiary/app/result_json.hpp"

namespace apiary::app {

RefineSettings RefineSettingsFor(const Scenario& s) {
  RefineSettings r;
  r.h_max_s = s.cptd.max_step_s;
  r.polish_h_max_s = 0.5 * s.cptd.max_step_s;
  r.fine_check_tol_m = s.formation_tolerance_m;
  r.formation_tol_m = std::min(r.formation_tol_m, s.formation_tolerance_m);
  return r;
}

FinishedPlan FinishPlan(const FormationProblem& problem, const RunResult& run, bool refine) {
  FinishedPlan f;
  f.search = run.best;
  f.x = run.best_x;
  if (refine) {
    f.refine = Refine(problem.scenario(), run.best_x, RefineSettingsFor(problem.scenario()));
    if (f.refine->improved) f.x = f.refine->x;
  }
  f.certificate = Certify(problem.scenario(), f.x);
  return f;
}

nlohmann::json CertificateToJson(const Scenario& s, const Certificate& c) {
  nlohmann::json errors = nlohmann::json::array();
  for (std::size_t i = 0; i < c.terminal_error_m.size(); ++i) {
    errors.push_back({{"uav", s.uavs[i].id}, {"terminal_error_m", c.terminal_error_m[i]}});
  }
  return {{"passed", c.passed()},
          {"feasible", c.feasible()},
          {"failure", c.failure(s)},
          {"reference_step_s", c.step_s},
          {"steps_per_segment", c.steps_per_segment},
          {"max_terminal_error_m", c.max_terminal_error_m},
          {"tolerance_m", c.tolerance_m},
          {"terminal_errors", errors},
          {"min_pair_distance_m", c.min_pair_m},
          {"min_pair_uavs", {c.min_pair_uavs[0], c.min_pair_uavs[1]}},
          {"min_pair_time_s", c.min_pair_time_s},
          {"max_pair_distance_m", c.max_pair_m},
          {"in_model", c.in_model},
          {"controls_in_bounds", c.controls_in_bounds},
          {"objective", ObjectiveToJson(c.objective)}};
}

nlohmann::json RefineToJson(const RefineResult& r) {
  return {{"improved", r.improved},
          {"status", r.status},
          {"T_start_s", r.T_start},
          {"T_end_s", r.T_end},
          {"substeps_per_segment", r.substeps_per_segment},
          {"lm_iterations", r.lm_iterations},
          {"continuation_steps", r.continuation_steps},
          {"continuation_tries", r.continuation_tries},
          {"start_formation_error_m", r.start_formation_error_m},
          {"max_formation_error_m", r.max_formation_error_m},
          {"wall_s", r.wall_s}};
}

std::string DescribeFinishedPlan(const Scenario& s, const FinishedPlan& f) {
  char b[2048];
  std::string out;
  std::snprintf(b, sizeof b,
                "global search: T = %.3f s, J = %.6g, formation error %.3f m on its own model "
                "(%d RK4 steps per segment)\n",
                f.search.T, f.search.J, f.search.formation_error_m, s.cptd.substeps);
  out += b;
  if (f.refine) {
    const RefineResult& r = *f.refine;
    std::snprintf(b, sizeof b,
                  "refinement: %s, T %.3f -> %.3f s (%d LM iterations, %d continuation steps, "
                  "%d RK4 steps per segment, %.2f s)\n",
                  r.improved ? "improved" : "kept the search's plan", r.T_start,
                  r.improved ? r.T_end : r.T_start, r.lm_iterations, r.continuation_steps,
                  r.substeps_per_segment, r.wall_s);
    out += b;
  } else {
    out += "refinement: off\n";
  }
  const Certificate& c = f.certificate;
  std::snprintf(b, sizeof b,
                "certificate (%d steps per segment, h = %.4g s): %s; T = %.3f s, terminal error "
                "%.4g m (worst UAV, tolerance %.4g m), pair distances %.1f .. %.1f m (d_safe %g, "
                "d_comm %g)\n",
                c.steps_per_segment, c.step_s, c.passed() ? "PASSED" : "FAILED", c.objective.T,
                c.max_terminal_error_m, c.tolerance_m, c.min_pair_m, c.max_pair_m, s.d_safe_m,
                s.d_comm_m);
  out += b;
  if (!c.passed()) out += "certificate failure: " + c.failure(s) + "\n";
  return out;
}

}  // namespace apiary::app
