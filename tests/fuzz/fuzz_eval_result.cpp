// libFuzzer target: an EvalResult_ sample (CDR payload), as the planner's worker farm takes
// it from rt/apiary/eval/result (FarmEvaluator::Evaluate): CheckResult, then on success
// ResultAt for each of its candidates, as the farm copies them into its batch.
#include <cstddef>
#include <cstdint>
#include <string>

#include "apiary/dds/convert.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_support.hpp"

using namespace apiary;
namespace msg = apiary::dds::msg;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  msg::EvalResult_ r;
  if (!fuzz::Deserialize<msg::EvalResult_PubSubType>(data, size, r)) return 0;
  if (!fuzz::Check("CheckResult", [&] { return apiary::dds::CheckResult(r); })) return 0;
  // The farm checks first_index/count against its chunk (an int) before copying.
  const int count = static_cast<int>(r.count());
  fuzz::NoThrow("ResultAt", [&] {
    for (int k = 0; k < count; ++k) (void)apiary::dds::ResultAt(r, k);
  });
  return 0;
}
