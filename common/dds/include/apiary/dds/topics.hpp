// Apiary's topic names and the QoS profile of each (the public interface: docs/dds.md).
// "rt/" prefixed names are ROS 2's: rt/apiary/uav1/state is /apiary/uav1/state there.
#pragma once

#include <string>

namespace apiary::dds {

inline std::string StateTopic(int uav) { return "rt/apiary/uav" + std::to_string(uav) + "/state"; }
inline std::string PlanTopic(int uav) { return "rt/apiary/uav" + std::to_string(uav) + "/plan"; }
inline std::string ReportTopic(int uav) {
  return "rt/apiary/uav" + std::to_string(uav) + "/report";
}
inline const char* kStatusTopic = "rt/apiary/planner/status";
inline const char* kRequestTopic = "rt/apiary/formation/request";
inline const char* kProblemTopic = "rt/apiary/eval/problem";
inline const char* kResultTopic = "rt/apiary/eval/result";
inline const char* kAnnounceTopic = "rt/apiary/workers/announce";
inline std::string BatchTopic(const std::string& worker) {
  return "rt/apiary/workers/" + worker + "/batch";
}

// Profile names in config/dds/apiary_qos.xml.
inline const char* kStateWriter = "state_writer";
inline const char* kStateReader = "state_reader";
inline const char* kLatchedWriter = "latched_writer";
inline const char* kLatchedReader = "latched_reader";
inline const char* kReportWriter = "report_writer";
inline const char* kReportReader = "report_reader";
inline const char* kWorkWriter = "work_writer";
inline const char* kWorkReader = "work_reader";
inline const char* kProblemWriter = "problem_writer";
inline const char* kProblemReader = "problem_reader";

// The identity of UAV `uav`'s agent: its participant name and its certificate's CN
// (scripts/apiary-security.sh issues "agent<ID>").
inline std::string AgentIdentity(int uav) { return "agent" + std::to_string(uav); }
// The planner's identity (participant name and CN).
inline const char* kPlannerIdentity = "planner";

// A worker name is part of a topic name: 1-64 of [A-Za-z0-9_-].
bool IsValidWorkerName(const std::string& name);

}  // namespace apiary::dds
