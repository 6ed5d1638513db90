// libFuzzer target: an EvalProblem_ sample (CDR payload), as a worker takes it from
// rt/apiary/eval/problem: Worker::OnProblem (which must never throw: Worker::Run has no
// handler), FormationProblemFromMsg itself (for its error types), then on success a few
// rollouts of the problem with the kernel the message names, as the worker's batches
// would run them (skipped for a problem too large to roll out per input).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "apiary/dds/convert.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_scenario_use.hpp"
#include "fuzz_support.hpp"
#include "fuzz_worker.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static service::Worker worker(fuzz::Options("fuzz-worker"));
  msg::EvalProblem_ m;
  if (!fuzz::Deserialize<msg::EvalProblem_PubSubType>(data, size, m)) return 0;
  fuzz::NoThrow("Worker::OnProblem", [&] { worker.OnProblem(m); });

  std::unique_ptr<FormationProblem> p;
  if (!fuzz::Guard("FormationProblemFromMsg", [&] {
        p = std::make_unique<FormationProblem>(apiary::dds::FormationProblemFromMsg(m));
      })) {
    return 0;
  }
  if (p->dimension() != 3LL * static_cast<long long>(m.uav_ids().size()) * m.segments() + 1)
    fuzz::Finding("FormationProblemFromMsg", "the problem's dimension is not 3 N n_p + 1");
  fuzz::RollOutAFew("rollout of a received problem", *p);
  return 0;
}
