// libFuzzer target: a WorkerAnnounce_ sample (CDR payload), as the planner's worker farm
// takes it from rt/apiary/workers/announce (FarmEvaluator::Poll): the worker-name rule, and
// for a valid name the batch topic the farm would create a writer on.
#include <cstddef>
#include <cstdint>
#include <string>

#include "apiary/dds/topics.hpp"
#include "apiary_msgsPubSubTypes.h"
#include "fuzz_support.hpp"

using namespace apiary;
namespace msg = apiary_msgs::msg::dds_;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  msg::WorkerAnnounce_ a;
  if (!fuzz::Deserialize<msg::WorkerAnnounce_PubSubType>(data, size, a)) return 0;
  bool valid = false;
  fuzz::NoThrow("IsValidWorkerName", [&] { valid = apiary::dds::IsValidWorkerName(a.worker()); });
  if (!valid) {
    fuzz::Rejected("IsValidWorkerName", "'" + a.worker() + "'");
    return 0;
  }
  const std::string topic = apiary::dds::BatchTopic(a.worker());
  if (topic.size() > 64 + 26)
    fuzz::Finding("IsValidWorkerName", "a valid name makes a batch topic of " +
                                           std::to_string(topic.size()) + " characters");
  return 0;
}
