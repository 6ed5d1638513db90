// The ground-station role: `Watch` prints the planner's status and every agent's reports;
// `Request` sends a formation request and waits for the planner's answer. Both use only the
// public topics and types (docs/dds.md), as any DDS tool could. The formatting of what it
// prints needs no network (FormatStatus, FormatReport: unit-tested). Recording and the live
// view are built on the domain tap (tap.hpp): recorder.hpp, live_server.hpp. Every
// subcommand that waits for samples explains a silence (SilenceWatch: what may be wrong when
// nothing has come for --silence-s seconds).
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "apiary_msgs.h"

namespace eprosima::fastdds::dds {
class DataReader;
}
namespace apiary::dds {
class Node;
}

namespace apiary::service {

namespace msg = apiary_msgs::msg::dds_;

struct StationOptions {
  int domain = 0;
  std::string network = "loopback", qos;
  std::string security;  // identity directory (docs/security.md); empty: plain mode
  double silence_s = 5;  // explain a silence after this long with no sample (0: never)
};

// What a station has found on its domain while it waits for samples.
struct DomainSight {
  std::vector<std::string> participants;  // the other participants discovered, by name
  long matched_writers = 0;               // remote writers matched to the station's readers
};

// What `node` has discovered (itself left out) and the writers matched to `readers`.
DomainSight SightOf(const dds::Node& node,
                    const std::vector<eprosima::fastdds::dds::DataReader*>& readers);

// The explanation of `silent_s` seconds without a sample, in words for a newcomer: what was
// found on the domain and what may be wrong (no swarm, another domain or network, DDS
// Security without the station's credentials, ...), with the options that fix each. Several
// lines; the first says what happened.
// `reads`: what this station reads, in words ("the planner's status and ..."); `again`: not
// the first hint of this silence.
std::string SilenceHint(const StationOptions& o, const std::string& reads, double silent_s,
                        const DomainSight& sight, bool again);

// When to explain a silence: once nothing has come for `o.silence_s` seconds, again at 4x and
// 16x ... that time (and sooner, but never within `silence_s` of the last one, when what the
// station finds changes: a participant appears, a writer matches), and once, as information,
// when samples start to come. Only the silence before the first sample is explained: a swarm
// may well be quiet later. Pure: the caller passes the time and the count.
class SilenceWatch {
 public:
  struct Said {
    bool warning;  // a hint (true) or the end of the silence (false)
    std::string text;
  };
  SilenceWatch(StationOptions o, std::string reads) : o_(std::move(o)), reads_(std::move(reads)) {}
  // `elapsed_s`: since the station started listening; `received`: samples so far. `look` is
  // called at most once a second, and only while silent. What to log now, if anything.
  std::optional<Said> Update(double elapsed_s, long received,
                             const std::function<DomainSight()>& look);
  // Logs it: a hint as a warning, the end as information.
  static void Log(const std::optional<Said>& said);
  bool silent() const { return silent_; }  // a hint is out and nothing has come since
  const std::string& hint() const { return hint_; }

 private:
  static int Kind(const DomainSight& s);
  StationOptions o_;
  std::string reads_;
  bool done_ = false, silent_ = false;
  int said_ = 0, kind_ = -1;
  double next_ = 0, last_said_ = 0, last_look_ = -1;
  std::string hint_;
};

const char* PhaseName(std::uint8_t phase);
std::string FormatStatus(const msg::PlannerStatus_& s);
std::string FormatReport(const msg::AgentReport_& r);
// "1, 2, 3" (for the words of a hint).
std::string IdList(const std::vector<int>& ids);

class Station {
 public:
  explicit Station(StationOptions o) : o_(std::move(o)) {}
  // Prints until `stop` or `seconds` (0: no limit); 0.
  // Explains a silence on stderr (SilenceWatch).
  int Watch(const std::vector<int>& uavs, double seconds, const std::atomic<bool>& stop);
  // Sends `request` once a planner listens (explaining a silence meanwhile); 0 when the
  // planner reports the new job done, 1 on its failure or after `timeout_s`.
  int Request(const msg::FormationRequest_& request, double timeout_s,
              const std::atomic<bool>& stop);

 private:
  StationOptions o_;
};

}  // namespace apiary::service
