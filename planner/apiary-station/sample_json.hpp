// Apiary's DDS samples as JSON, and what is wrong with them (the domain tap's vocabulary:
// docs/recording.md).
//
// ToJson gives every field of the IDL type under its IDL name (units are in the names: m, s,
// rad, N, mps); a non-finite double is kept as JSON null (JSON has no NaN). Flags lists what
// is wrong with a sample, one line each naming the field, the value and the rule (NaN, a
// sequence of the wrong size, an enumeration out of range); empty for a valid sample. Neither
// throws on any sample. No DDS entities, no I/O.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apiary/scenario.hpp"
#include "apiary_msgs.h"

namespace apiary::service {

namespace msg = apiary_msgs::msg::dds_;
using Json = nlohmann::ordered_json;

Json ToJson(const msg::UavState_& m);
Json ToJson(const msg::ControlPlan_& m);
Json ToJson(const msg::AgentReport_& m);
Json ToJson(const msg::PlannerStatus_& m);
Json ToJson(const msg::FormationRequest_& m);
Json ToJson(const msg::EvalProblem_& m);
Json ToJson(const msg::EvalBatch_& m);
Json ToJson(const msg::EvalResult_& m);
Json ToJson(const msg::WorkerAnnounce_& m);

// `scenario` (may be null) adds the checks that need one: a plan's segment count and bounds
// (apiary::dds::CheckPlan), a request's offsets count.
std::vector<std::string> Flags(const msg::UavState_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::ControlPlan_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::AgentReport_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::PlannerStatus_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::FormationRequest_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::EvalProblem_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::EvalBatch_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::EvalResult_& m, const Scenario* scenario);
std::vector<std::string> Flags(const msg::WorkerAnnounce_& m, const Scenario* scenario);

// The IDL type name of each ("UavState_", ...), as recorded in a record's "type".
template <class T>
const char* TypeName();

// The header's "schema" object of the recording format (docs/recording.md): every record
// kind with its fields and units.
Json RecordingSchema();

}  // namespace apiary::service
