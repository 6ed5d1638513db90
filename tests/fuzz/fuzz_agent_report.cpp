// libFuzzer target: an AgentReport_ sample (CDR payload). Nothing validates reports: the
// ground station formats them (FormatReport, apiary-station watch), which must not throw.
#include <cstddef>
#include <cstdint>
#include <string>

#include "apiary_msgsPubSubTypes.h"
#include "fuzz_support.hpp"
#include "station.hpp"

using namespace apiary;
namespace msg = apiary_msgs::msg::dds_;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  msg::AgentReport_ r;
  if (!fuzz::Deserialize<msg::AgentReport_PubSubType>(data, size, r)) return 0;
  fuzz::NoThrow("FormatReport", [&] { (void)service::FormatReport(r); });
  return 0;
}
