// libFuzzer target: a PlannerStatus_ sample (CDR payload). Nothing validates statuses: the
// ground station formats them (FormatStatus, PhaseName), which must not throw.
#include <cstddef>
#include <cstdint>
#include <string>

#include "apiary_msgsPubSubTypes.h"
#include "fuzz_support.hpp"
#include "station.hpp"

using namespace apiary;
namespace msg = apiary_msgs::msg::dds_;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  msg::PlannerStatus_ s;
  if (!fuzz::Deserialize<msg::PlannerStatus_PubSubType>(data, size, s)) return 0;
  fuzz::NoThrow("FormatStatus", [&] {
    (void)service::FormatStatus(s);
    (void)service::PhaseName(s.phase());
  });
  return 0;
}
