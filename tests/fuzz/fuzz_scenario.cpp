// libFuzzer target: a scenario YAML (LoadScenarioString), then what `apiary plan` and the
// planner do with a scenario it accepted: the problem, a few rollouts, and the DDS problem
// message the workers get (which must carry a valid scenario back unchanged).
#include <cstddef>
#include <cstdint>
#include <string>

#include "apiary/config.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_scenario_use.hpp"
#include "fuzz_support.hpp"

using namespace apiary;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  Scenario s;
  if (!fuzz::GuardLoader<ConfigError>("LoadScenarioString", "fuzz/scenario.yaml", [&] {
        s = LoadScenarioString(yaml, "fuzz/scenario.yaml");
      })) {
    return 0;
  }
  auto p = fuzz::MakeProblem("FormationProblem(loaded scenario)", s, Kernel::kScalar);
  fuzz::RollOutAFew("rollout of a loaded scenario", *p);

  // The planner sends the scenario to its workers as EvalProblem_: a valid scenario must
  // survive the message and its CDR round trip, or every worker would refuse the job.
  apiary::dds::msg::EvalProblem_ m = apiary::dds::ProblemToMsg(s, 1, Kernel::kScalar);
  const std::string cdr = fuzz::Serialize<apiary::dds::msg::EvalProblem_PubSubType>(m);
  apiary::dds::msg::EvalProblem_ back;
  if (!fuzz::Deserialize<apiary::dds::msg::EvalProblem_PubSubType>(
          reinterpret_cast<const std::uint8_t*>(cdr.data()), cdr.size(), back) ||
      !(back == m)) {
    fuzz::Finding("EvalProblem_ CDR round trip", "a valid scenario's problem message changed");
  }
  if (!fuzz::Guard("ProblemFromMsg(ProblemToMsg(valid))",
                   [&] { apiary::dds::ProblemFromMsg(back); })) {
    fuzz::Finding("ProblemFromMsg(ProblemToMsg(valid))",
                  "a valid scenario's problem message is refused: workers would reject the job");
  }
  return 0;
}
