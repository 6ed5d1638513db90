#include "apiary/app/finish_plan.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <iterator>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "apiary/app/result_json.hpp"
#include "apiary/app/run_options.hpp"
#include "apiary/check.hpp"

namespace apiary::app {

FinishedPlan FinishPlan(const FormationProblem& problem, const RunResult& run, bool refine,
                        std::optional<std::chrono::steady_clock::time_point> refine_stop_at,
                        int refine_threads) {
  FinishedPlan f;
  f.search = run.best;
  f.x = run.best_x;
  if (refine) {
    RefineSettings rs = RefineSettingsFor(problem.scenario());
    rs.stop_at = refine_stop_at;
    rs.threads = refine_threads;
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

const char* StageName(StageEvent::Stage s) {
  switch (s) {
    case StageEvent::Stage::kConstruct:
      return "construction";
    case StageEvent::Stage::kSearch:
      return "search";
    case StageEvent::Stage::kRefine:
      return "refinement and certificates";
    case StageEvent::Stage::kDone:
      return "done";
  }
  return "?";
}

namespace {

// FinishPlan of every run, on up to `threads` threads (one run each; the rest of the
// threads go to each refinement's rollouts). Each result depends on its run only.
std::vector<FinishedPlan> FinishAll(
    const FormationProblem& problem, const std::vector<RunResult>& runs, bool refine, int threads,
    std::optional<std::chrono::steady_clock::time_point> refine_stop_at, const StageFn& stage,
    bool fallback) {
  const int n = static_cast<int>(runs.size());
  std::vector<FinishedPlan> done(n);
  if (n == 0) return done;
  const int n_threads = std::max(1, std::min(threads, n));
  const int inner = std::max(1, threads / n_threads);
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(n_threads);
  std::mutex m;
  int finished = 0;
  if (stage) stage({StageEvent::Stage::kRefine, 0, n, fallback});
  for (int t = 0; t < n_threads; ++t) {
    pool.emplace_back([&, t] {
      try {
        for (int k = t; k < n; k += n_threads) {
          done[k] = FinishPlan(problem, runs[k], refine, refine_stop_at, inner);
          std::lock_guard<std::mutex> lock(m);
          ++finished;
          if (stage) stage({StageEvent::Stage::kRefine, finished, n, fallback});
        }
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& th : pool) th.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return done;
}

// `count` constructed starts (apiary/construct.hpp), one after the other, each on all the
// threads, refined and certified; with `until_passed`, only until one passes (each start's
// seed is its own, so the result does not depend on the machine, only on the deadline).
void ConstructStarts(const FormationProblem& problem, std::uint64_t seed, int count, bool refine,
                     int threads,
                     std::optional<std::chrono::steady_clock::time_point> refine_stop_at,
                     const StageFn& stage, bool fallback, bool until_passed,
                     std::vector<RunResult>& built, std::vector<FinishedPlan>& built_done) {
  if (stage) stage({StageEvent::Stage::kConstruct, 0, count, fallback});
  for (int k = 0; k < count; ++k) {
    ConstructSettings cs;
    cs.threads = threads;
    cs.seed = StartSeed(seed, k);
    // The construction ignores the pairs; the refinement repairs them at the start's T,
    // which may need more room than the least dt_p gives: a failed start is rebuilt
    // with more (measured on the 20-UAV grid: 1.15 x failed where 1.5 x passed).
    const int attempts = static_cast<int>(std::size(kConstructDtFactors));
    for (int a = 0; a < attempts; ++a) {
      cs.dt_factor = kConstructDtFactors[a];
      const ConstructResult c = Construct(problem.scenario(), cs);
      RunResult run;
      run.best_x = c.x;
      run.best = problem.Evaluate(run.best_x.data());
      run.wall_s = c.wall_s;
      FinishedPlan f = FinishPlan(problem, run, refine, refine_stop_at, threads);
      f.construct = c;
      const bool out_of_time =
          refine_stop_at && std::chrono::steady_clock::now() >= *refine_stop_at;
      if (f.certificate.passed() || !c.found || !refine || out_of_time || a + 1 == attempts) {
        built.push_back(std::move(run));
        built_done.push_back(std::move(f));
        break;
      }
    }
    if (stage) stage({StageEvent::Stage::kConstruct, k + 1, count, fallback});
    if (until_passed && built_done.back().certificate.passed()) break;
    if (refine_stop_at && std::chrono::steady_clock::now() >= *refine_stop_at) break;
  }
}

bool AnyPassed(const std::vector<FinishedPlan>& done) {
  return std::any_of(done.begin(), done.end(),
                     [](const FinishedPlan& f) { return f.certificate.passed(); });
}

}  // namespace

PipelineResult PlanWithStarts(const FormationProblem& problem, const std::string& optimizer,
                              const OptimizerSettings& settings, BatchEvaluator& evaluator,
                              const Budget& budget, std::uint64_t seed, int starts, bool refine,
                              int threads, const ProgressFn& progress,
                              std::optional<std::chrono::steady_clock::time_point> refine_stop_at,
                              ConstructMode construct, const StageFn& stage) {
  if (starts < 1) {
    throw std::invalid_argument("starts = " + std::to_string(starts) + ": must be >= 1");
  }
  PipelineResult r;
  // Constructed starts first where they come first (they decide whether kOnly needs the
  // search at all).
  std::vector<RunResult> built;
  std::vector<FinishedPlan> built_done;
  if (construct == ConstructMode::kOnly || construct == ConstructMode::kJoin) {
    ConstructStarts(problem, seed, construct == ConstructMode::kOnly ? starts : 1, refine, threads,
                    refine_stop_at, stage, false, false, built, built_done);
  }
  const bool search = construct != ConstructMode::kOnly || !AnyPassed(built_done);
  if (construct == ConstructMode::kOnly && search) r.fell_back = true;

  std::vector<RunResult> runs;
  std::vector<FinishedPlan> done;
  double search_wall_s = 0;
  if (search) {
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
    if (stage) stage({StageEvent::Stage::kSearch, 0, starts, r.fell_back});
    const auto t0 = std::chrono::steady_clock::now();
    runs = MinimizeAll(opts, problem, evaluator, share, seeds, progress);
    search_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // Refine and certify every searched start; each result depends on its start only.
    done = FinishAll(problem, runs, refine, threads, refine_stop_at, stage, r.fell_back);
  }
  const int searched = static_cast<int>(runs.size());
  // kFallback: constructed starts only when no searched start passed (and time is left),
  // up to `starts` of them (each with its own seed), until one passes. Measured on
  // tests/formations (docs/results.md): one constructed start failed where its next passed.
  const bool out_of_time = refine_stop_at && std::chrono::steady_clock::now() >= *refine_stop_at;
  if (construct == ConstructMode::kFallback && !AnyPassed(done) && !out_of_time) {
    r.fell_back = true;
    ConstructStarts(problem, seed, starts, refine, threads, refine_stop_at, stage, true, true,
                    built, built_done);
  }
  for (std::size_t k = 0; k < built.size(); ++k) {
    runs.push_back(built[k]);
    done.push_back(built_done[k]);
  }
  const int all = static_cast<int>(done.size());
  for (int k = 0; k < all; ++k) {
    const Certificate& c = done[k].certificate;
    r.start_T_s.push_back(c.objective.T);
    r.start_passed.push_back(c.passed());
    r.start_constructed.push_back(k >= searched);
    const Certificate& best = done[r.chosen].certificate;
    const bool better = c.passed() != best.passed() ? c.passed() : c.objective.J < best.objective.J;
    if (k > 0 && better) r.chosen = k;
  }
  r.plan = done[r.chosen];
  r.run = runs[r.chosen];
  r.run.evaluations = 0;
  r.run.wall_s = search_wall_s;
  for (int k = 0; k < searched; ++k) {
    r.run.evaluations += runs[k].evaluations;
    r.run.cut = r.run.cut || runs[k].cut;
  }
  r.starts_run = searched;
  r.constructed = static_cast<int>(built.size());
  if (stage) stage({StageEvent::Stage::kDone, all, all, r.fell_back});
  return r;
}

nlohmann::json CertificateToJson(const Scenario& s, const Certificate& c) {
  nlohmann::json errors = nlohmann::json::array();
  for (std::size_t i = 0; i < c.terminal_error_m.size(); ++i) {
    nlohmann::json e = {{"uav", s.uavs[i].id}, {"terminal_error_m", c.terminal_error_m[i]}};
    if (i < c.terminal_velocity_error_mps.size())
      e["terminal_velocity_error_mps"] = c.terminal_velocity_error_mps[i];
    errors.push_back(e);
  }
  return {{"passed", c.passed()},
          {"feasible", c.feasible()},
          {"failure", c.failure(s)},
          {"reference_step_s", c.step_s},
          {"steps_per_segment", c.steps_per_segment},
          {"max_terminal_error_m", c.max_terminal_error_m},
          {"tolerance_m", c.tolerance_m},
          {"terminal_velocity", c.velocity_match ? "match" : "free"},
          {"max_terminal_velocity_error_mps", c.max_terminal_velocity_error_mps},
          {"velocity_tolerance_mps", c.velocity_tolerance_mps},
          {"terminal_errors", errors},
          {"min_pair_distance_m", c.min_pair_m},
          {"min_pair_uavs", {c.min_pair_uavs[0], c.min_pair_uavs[1]}},
          {"min_pair_time_s", c.min_pair_time_s},
          {"max_pair_distance_m", c.max_pair_m},
          {"in_model", c.in_model},
          {"controls_in_bounds", c.controls_in_bounds},
          {"objective", ObjectiveToJson(c.objective)}};
}

nlohmann::json ConstructToJson(const ConstructResult& c) {
  return {{"found", c.found},
          {"status", c.status},
          {"least_dt_p_s", c.dt_min_s},
          {"dt_p_tried", c.tries},
          {"lm_iterations", c.lm_iterations},
          {"wall_s", c.wall_s}};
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
          {"max_velocity_error_mps", r.max_velocity_error_mps},
          {"wall_s", r.wall_s}};
}

std::string DescribeFinishedPlan(const Scenario& s, const FinishedPlan& f) {
  char b[2048];
  std::string out;
  if (f.construct) {
    const ConstructResult& c = *f.construct;
    std::snprintf(b, sizeof b,
                  "constructed start: %s, T = %.3f s (least dt_p %.3f s, %d tried, %d LM "
                  "iterations, %.2f s); formation error %.3f m on the search model\n",
                  c.status.c_str(), f.search.T, c.dt_min_s, c.tries, c.lm_iterations, c.wall_s,
                  f.search.formation_error_m);
  } else {
    std::snprintf(b, sizeof b,
                  "global search: T = %.3f s, J = %.6g, formation error %.3f m on its own model "
                  "(%d RK4 steps per segment)\n",
                  f.search.T, f.search.J, f.search.formation_error_m, s.cptd.substeps);
  }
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
  if (c.velocity_match) {
    std::snprintf(b, sizeof b,
                  "terminal velocities matched: worst |V_i - V_centre| %.4g m/s (tolerance %.4g "
                  "m/s): the formation flies on as one after arrival\n",
                  c.max_terminal_velocity_error_mps, c.velocity_tolerance_mps);
    out += b;
  }
  if (!c.passed()) out += "certificate failure: " + c.failure(s) + "\n";
  return out;
}

std::string VerdictLine(const Scenario& s, const Certificate& c) {
  char b[512];
  if (!c.passed()) return "NOT CERTIFIED: " + c.failure(s);
  std::snprintf(b, sizeof b,
                "CERTIFIED: T = %.3f s, every UAV within %.3g m of its place (tolerance %.3g m), "
                "pairs %.1f .. %.1f m (d_safe %g m, d_comm %g m) on the accuracy reference",
                c.objective.T, c.max_terminal_error_m, c.tolerance_m, c.min_pair_m, c.max_pair_m,
                s.d_safe_m, s.d_comm_m);
  return b;
}

std::string FailureHints(const Scenario& s, const Certificate& c, const Eigen::VectorXd& x,
                         bool constructed) {
  if (c.passed()) return "";
  std::string out;
  auto hint = [&](const std::string& h) { out += "  hint: " + h + "\n"; };
  const double dt = x.size() > 0 ? x[x.size() - 1] : 0;
  if (dt >= s.cptd.dt_max_s * (1 - 1e-9)) {
    hint("the plan's dt_p is at the top of cptd.dt_p_s (" + FormatNumber(s.cptd.dt_max_s) +
         " s per segment, T <= " + FormatNumber(s.cptd.dt_max_s * s.cptd.segments) +
         " s): the formation may need more time than the scenario allows; raise cptd.dt_p_s[1]");
  }
  if (!c.in_model)
    hint(
        "the rollout leaves the model (speed below objective.model_limits.v_min_mps or the "
        "flight-path angle past gamma_max_deg): more evaluations, or a constructed start");
  if (!c.controls_in_bounds)
    hint("a control lies outside control_bounds: was the plan made for another scenario?");
  if (c.min_pair_m < s.d_safe_m || c.max_pair_m > s.d_comm_m)
    hint(
        "a pair distance breaks [d_safe, d_comm]: check that the start and target "
        "formations themselves keep every pair inside it (apiary validate warns when not)");
  if (c.max_terminal_error_m > c.tolerance_m) {
    hint(std::string("no start reached the formation: give the search more evaluations "
                     "(--evals) or more starts (--starts)") +
         (constructed ? "" : ", or build the start (--construct join or only)"));
  }
  hint(
      "`apiary validate SCENARIO` checks the scenario; docs/optimizers.md says what each "
      "stage does");
  return out;
}

}  // namespace apiary::app
