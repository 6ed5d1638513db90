// What happens to the global search's best plan before anyone sees it: the local
// refinement stage on the accurate model (the least time; apiary/refine.hpp), then the
// certificate on the accuracy reference (apiary/certificate.hpp). `apiary plan`,
// `apiary-planner` and `apiary reproduce` all finish their plans here.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apiary/certificate.hpp"
#include "apiary/construct.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"
#include "apiary/refine.hpp"

namespace apiary::app {

struct FinishedPlan {
  Eigen::VectorXd x;                         // the plan: refined when that improved it
  Objective search;                          // the global search's best, on the search model
  std::optional<ConstructResult> construct;  // when the start was constructed, not searched
  std::optional<RefineResult> refine;        // when the stage ran
  Certificate certificate;                   // of x, on the reference grid
};

using apiary::RefineSettingsFor;  // the core's (apiary/refine.hpp)

// Refines (if `refine`) and certifies the search's best plan. Deterministic, unless
// `refine_stop_at` (anytime) cuts the refinement.
FinishedPlan FinishPlan(const FormationProblem& problem, const RunResult& run, bool refine,
                        std::optional<std::chrono::steady_clock::time_point> refine_stop_at = {},
                        int refine_threads = 1);

// Where the plan's starts come from (docs/optimizers.md, "Large swarms"):
//   kOff:  the global searches only (the paper's pipeline);
//   kJoin: the searches and one constructed start (apiary/construct.hpp) beside them;
//   kOnly: `starts` constructed starts, no search; the searches run (as kOff) only if no
//          constructed start passes its certificate;
//   kFallback: the searches; if no searched start passes, up to `starts` constructed starts
//              (each its own seed), one after the other until one passes.
enum class ConstructMode { kOff, kJoin, kOnly, kFallback };
// --construct auto: kOnly above this many UAVs (measured: the global search's 100,000
// evaluations never came near a feasible plan for 20 UAVs, docs/results.md), kFallback up
// to it: whichever comes first, the other is tried before the run fails.
constexpr int kConstructAbove = 10;
// A constructed start is built at dt_p = least dt_p x the first factor; if its refinement
// cannot repair it (the pairs need more room), it is rebuilt with the next.
constexpr double kConstructDtFactors[] = {1.5, 2.0, 3.0};

// The plan pipeline: `starts` global searches, each with an equal share of the budget
// (budget / starts, evaluations or cycles, at least 1) and its own seed (StartSeed), each
// start's best refined and certified (the refinements run on up to `threads` threads, one
// start each, the threads left over going to each refinement's rollouts); with
// `construct` (ConstructMode), constructed starts too, listed after the searched ones. The
// plan is the start that passed its certificate with the least J (a tie: the lower start). Several
// short searches give the local stage several basins to descend; measured in docs/results.md. The
// starts search side by side (MinimizeAll), one batch each in flight, which is what keeps a worker
// farm busy. Same seed, same plan, whatever `threads` and the evaluator, unless the budget's
// deadline (Budget::stop_at) cut the search: then every start is cut where it was, refined and
// certified, and the run says so.
// The pipeline's stages as they pass, for a progress display or a status topic: a stage
// begins (done = 0) and, for the starts' refinements, each start that is finished.
struct StageEvent {
  enum class Stage { kConstruct, kSearch, kRefine, kDone };
  Stage stage = Stage::kSearch;
  int done = 0;           // starts finished in this stage
  int total = 0;          // starts in this stage
  bool fallback = false;  // this stage runs because the first way found no certified plan
};
using StageFn = std::function<void(const StageEvent&)>;
const char* StageName(StageEvent::Stage s);

struct PipelineResult {
  FinishedPlan plan;  // the chosen start's
  RunResult run;      // the chosen start's search, with all starts' evaluations, and the
                      // wall time of the whole search
  int chosen = 0;     // its index
  std::vector<double> start_T_s;  // every start's certified T
  std::vector<bool> start_passed;
  std::vector<bool> start_constructed;  // constructed (after the searched ones), not searched
  int starts_run = 0;      // the starts searched (all of them: a deadline cuts each short)
  int constructed = 0;     // the constructed starts
  bool fell_back = false;  // the second way (construction or search) ran: the first failed
};
PipelineResult PlanWithStarts(
    const FormationProblem& problem, const std::string& optimizer,
    const OptimizerSettings& settings, BatchEvaluator& evaluator, const Budget& budget,
    std::uint64_t seed, int starts, bool refine, int threads, const ProgressFn& progress = {},
    std::optional<std::chrono::steady_clock::time_point> refine_stop_at = {},
    ConstructMode construct = ConstructMode::kOff, const StageFn& stage = {});
// The seed of start k (k = 0: `seed` itself, so one start is the plain run).
std::uint64_t StartSeed(std::uint64_t seed, int k);

nlohmann::json CertificateToJson(const Scenario& s, const Certificate& c);
nlohmann::json RefineToJson(const RefineResult& r);
nlohmann::json ConstructToJson(const ConstructResult& c);

// The lines `apiary plan` prints for a finished plan (search, refinement, certificate).
std::string DescribeFinishedPlan(const Scenario& s, const FinishedPlan& f);

// The first line of every report of a plan: "CERTIFIED: T = ..., worst UAV ... m from its
// place (tolerance ...)" or "NOT CERTIFIED: <the broken conditions>" (no newline).
std::string VerdictLine(const Scenario& s, const Certificate& c);
// For a plan that failed its certificate: what to try, one "  hint: ..." line each (with
// newlines); "" for a plan that passed. `x` is the plan's decision vector (its dt_p tells
// whether the scenario's dt_p_s range was the limit); `constructed` whether a constructed
// start was among those tried.
std::string FailureHints(const Scenario& s, const Certificate& c, const Eigen::VectorXd& x,
                         bool constructed);

}  // namespace apiary::app
