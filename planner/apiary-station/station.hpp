// The ground-station role: `Watch` prints the planner's status and every agent's reports;
// `Request` sends a formation request and waits for the planner's answer. Both use only the
// public topics and types (docs/dds.md), as any DDS tool could. The formatting of what it
// prints needs no network (FormatStatus, FormatReport: unit-tested). Recording and the live
// view are built on the domain tap (tap.hpp): recorder.hpp, live_server.hpp.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "apiary_msgs.h"

namespace apiary::service {

namespace msg = apiary_msgs::msg::dds_;

struct StationOptions {
  int domain = 0;
  std::string network = "loopback", qos;
  std::string security;  // identity directory (docs/security.md); empty: plain mode
};

const char* PhaseName(std::uint8_t phase);
std::string FormatStatus(const msg::PlannerStatus_& s);
std::string FormatReport(const msg::AgentReport_& r);

class Station {
 public:
  explicit Station(StationOptions o) : o_(std::move(o)) {}
  // Prints until `stop` or `seconds` (0: no limit); 0.
  int Watch(const std::vector<int>& uavs, double seconds, const std::atomic<bool>& stop);
  // Sends `request` once a planner listens; 0 when the planner reports the new job done,
  // 1 on its failure or after `timeout_s`.
  int Request(const msg::FormationRequest_& request, double timeout_s,
              const std::atomic<bool>& stop);

 private:
  StationOptions o_;
};

}  // namespace apiary::service
