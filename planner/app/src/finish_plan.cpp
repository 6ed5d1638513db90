#include "apiary/app/finish_plan.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <thread>

#include "apiary/app/result_json.hpp"
#include "apiary/app/run_options.hpp"

namespace apiary::app {

FinishedPlan FinishPlan(const FormationProblem& problem, const RunResult& run, bool refine,
                        std::optional<std::chrono::steady_clock::time_point> refine_stop_at) {
  FinishedPlan f;
  f.search = run.best;
  f.x = run.best_x;
  if (refine) {
    RefineSettings rs = RefineSettingsFor(problem.scenario());
    rs.stop_at = refine_stop_at;
    f.refine = Refine(problem.scenario(), run.best_x, rs);
    if (f.refine->improved) f.x = f.refine->x;
  }
  f.certificate = Certify(problem.scenario(), f.x);
  return f;
}

std::uint64_t StartSeed(std::uint64_t seed, int k) {
  if (k == 0) return seed;
  // SplitMix64 of (seed, k): starts of nearby seeds do not share streams.
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(k);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

PipelineResult PlanWithStarts(const FormationProblem& problem, const std::string& optimizer,
                              const OptimizerSettings& settings, BatchEvaluator& evaluator,
                              const Budget& budget, std::uint64_t seed, int starts, bool refine,
                              int threads, const ProgressFn& progress,
                              std::optional<std::chrono::steady_clock::time_point> refine_stop_at) {
  if (starts < 1) {
    throw std::invalid_argument("starts = " + std::to_string(starts) + ": must be >= 1");
  }
  Budget share = budget;
  share.amount = std::max(1LL, budget.amount / starts);
  OptimizerSettings fitted = settings;
  FitGaHorizon(fitted, share);  // the GA's mutation decays over its own start's budget
  // The starts search side by side, each with a batch in flight, so that the farm has
  // `starts` batches to spread over its workers at any time (docs/dds.md). Each start's
  // result is the one it would reach alone; a deadline cuts them all at once.
  std::vector<std::unique_ptr<Optimizer>> owned;
  std::vector<Optimizer*> opts;
  std::vector<std::uint64_t> seeds;
  for (int k = 0; k < starts; ++k) {
    seeds.push_back(StartSeed(seed, k));
    owned.push_back(MakeOptimizer(optimizer, fitted, problem, seeds.back()));
    opts.push_back(owned.back().get());
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RunResult> runs = MinimizeAll(opts, problem, evaluator, share, seeds, progress);
  const double search_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  starts = static_cast<int>(runs.size());
  // Refine and certify every start; each result depends on its start only.
  std::vector<FinishedPlan> done(starts);
  const int n_threads = std::max(1, std::min(threads, starts));
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(n_threads);
  for (int t = 0; t < n_threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        for (int k = t; k < starts; k += n_threads)
          done[k] = FinishPlan(problem, runs[k], refine, refine_stop_at);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  PipelineResult r;
  for (int k = 0; k < starts; ++k) {
    const Certificate& c = done[k].certificate;
    r.start_T_s.push_back(c.objective.T);
    r.start_passed.push_back(c.passed());
    const Certificate& best = done[r.chosen].certificate;
    const bool better = c.passed() != best.passed() ? c.passed() : c.objective.J < best.objective.J;
    if (k > 0 && better) r.chosen = k;
  }
  r.plan = done[r.chosen];
  r.run = runs[r.chosen];
  r.run.evaluations = 0;
  r.run.wall_s = search_wall_s;
  for (const RunResult& run : runs) {
    r.run.evaluations += run.evaluations;
    r.run.cut = r.run.cut || run.cut;
  }
  r.starts_run = starts;
  return r;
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
