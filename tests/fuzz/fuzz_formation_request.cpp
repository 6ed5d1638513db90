// libFuzzer target: a FormationRequest_ sample (CDR payload), as `apiary-planner --serve`
// takes it from rt/apiary/formation/request (Planner::Impl::Run): ApplyFormationRequest on
// a copy of the planner's scenario (the V5), which must never throw (no handler around
// it), then on success what Job does before its search: the problem from the request's
// scenario (a few rollouts), the request's budget and the optimiser it names, built with
// the default preset's settings fitted to that budget.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "apiary/app/run_options.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary/optimizer.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_scenario_use.hpp"
#include "fuzz_support.hpp"
#include "fuzz_v5.hpp"
#include "planner.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  msg::FormationRequest_ r;
  if (!fuzz::Deserialize<msg::FormationRequest_PubSubType>(data, size, r)) return 0;
  Scenario s = fuzz::V5Scenario();
  if (!fuzz::Check("ApplyFormationRequest", [&] { return service::ApplyFormationRequest(r, s); }))
    return 0;

  auto p = fuzz::MakeProblem("FormationProblem(accepted request)", s, Kernel::kScalar);
  fuzz::RollOutAFew("rollout of an accepted request", *p);

  // Job(): the budget as Run builds it, the preset fitted to it, the optimiser's settings
  // validated and the optimiser built (PlanWithStarts, 4 starts).
  OptimizerPreset preset = app::DefaultPreset();
  Budget budget = Budget::Evaluations(*preset.evaluations);
  if (r.budget_evaluations() > 0)
    budget = Budget::Evaluations(static_cast<long long>(r.budget_evaluations()));
  const std::string optimizer = r.optimizer().empty() ? preset.default_optimizer : r.optimizer();
  fuzz::Guard("the job of an accepted request", [&] {
    app::FitGaHorizon(preset.settings, budget);
    Budget share = budget;
    share.amount = std::max(1LL, budget.amount / 4);
    OptimizerSettings fitted = preset.settings;
    app::FitGaHorizon(fitted, share);
    MakeOptimizer(optimizer, fitted, *p, r.seed() ? r.seed() : 1);
  });
  return 0;
}
