// apiary-cyclone-station: a ground station written against Cyclone DDS 0.10's C API, with the
// types idlc generates from idl/apiary_msgs.idl. The cross-vendor test (ctest interop_cyclone,
// tests/interop/cyclone_test.sh) runs it against a Fast DDS swarm: it sends a formation
// request to a planner started with --serve, watches the planner's status, every UAV's
// states, reports and plan, and checks what came over DDS against the plan file the planner
// wrote (--output). docs/ground-station.md explains the topics, QoS and set-up it uses.
//
// Exit status: 0 when every check passed, 1 when one failed (each failure is printed with
// "FAIL:"), 2 on bad arguments or DDS errors.
#include <dds/dds.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "apiary/process/parse_command_line.hpp"
#include "apiary_msgs.h"

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

// Phase and report-kind values (docs/dds.md, docs/ground-station.md).
enum StatusPhase : std::uint8_t {
  kIdle = 0,
  kWaiting = 1,
  kOptimising = 2,
  kDone = 3,
  kFailed = 4,
  kRevised = 5,
  kComplete = 6,
  kConflict = 7
};
enum ReportKind : std::uint8_t {
  kAccepted = 0,
  kRejected = 1,
  kSafeBreach = 2,
  kCommBreach = 3,
  kArrived = 4,
  kStarted = 5
};

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A DDS call's result: an entity or a return code; negative is an error naming `what`.
dds_entity_t Check(dds_entity_t rc, const std::string& what) {
  if (rc < 0) throw Error(what + ": " + dds_strretcode(rc));
  return rc;
}

// The C++ copies of the samples this station keeps (the loans go back to DDS at once).
struct Status {
  std::uint32_t job_id = 0;
  std::uint8_t phase = 0;
  std::uint32_t revision = 0;
  double manoeuvre_end_sim_time_s = 0, best_t_s = 0, certified_error_m = 0;
  double certified_min_pair_m = 0, certified_max_pair_m = 0;
  bool certificate_passed = false;
  unsigned long long evaluations = 0;
  std::vector<std::uint32_t> uav_ids;
  std::string message;
};

struct Plan {
  std::uint32_t uav_id = 0, job_id = 0, plan_id = 0, revision = 0, centre_uav_id = 0;
  double start_sim_time_s = 0, dt_p_s = 0;
  std::vector<double> thrust_n, load_factor, roll_rad;
  double offset_m[3] = {0, 0, 0};
  bool certificate_passed = false;
  double certified_terminal_error_m = 0, certified_min_pair_m = 0, formation_tolerance_m = 0;
  double end_sim_time_s() const {
    return start_sim_time_s + dt_p_s * static_cast<double>(thrust_n.size());
  }
};

std::vector<double> Vec(const dds_sequence_double& s) {
  return std::vector<double>(s._buffer, s._buffer + s._length);
}

Status Copy(const apiary_msgs_msg_dds__PlannerStatus_& m) {
  Status s;
  s.job_id = m.job_id;
  s.phase = m.phase;
  s.revision = m.revision;
  s.manoeuvre_end_sim_time_s = m.manoeuvre_end_sim_time_s;
  s.best_t_s = m.best_t_s;
  s.certified_error_m = m.certified_error_m;
  s.certified_min_pair_m = m.certified_min_pair_m;
  s.certified_max_pair_m = m.certified_max_pair_m;
  s.certificate_passed = m.certificate_passed;
  s.evaluations = static_cast<unsigned long long>(m.evaluations);
  s.uav_ids.assign(m.uav_ids._buffer, m.uav_ids._buffer + m.uav_ids._length);
  s.message = m.message ? m.message : "";
  return s;
}

Plan Copy(const apiary_msgs_msg_dds__ControlPlan_& m) {
  Plan p;
  p.uav_id = m.uav_id;
  p.job_id = m.job_id;
  p.plan_id = m.plan_id;
  p.revision = m.revision;
  p.centre_uav_id = m.centre_uav_id;
  p.start_sim_time_s = m.start_sim_time_s;
  p.dt_p_s = m.dt_p_s;
  p.thrust_n = Vec(m.thrust_n);
  p.load_factor = Vec(m.load_factor);
  p.roll_rad = Vec(m.roll_rad);
  p.offset_m[0] = m.target_offset_x_m;
  p.offset_m[1] = m.target_offset_y_m;
  p.offset_m[2] = m.target_offset_z_m;
  p.certificate_passed = m.certificate_passed;
  p.certified_terminal_error_m = m.certified_terminal_error_m;
  p.certified_min_pair_m = m.certified_min_pair_m;
  p.formation_tolerance_m = m.formation_tolerance_m;
  return p;
}

// Takes every sample the reader holds, handing each valid one to `fn`.
template <typename T, typename F>
void TakeAll(dds_entity_t reader, F&& fn) {
  constexpr int kMax = 64;
  for (;;) {
    void* buf[kMax] = {nullptr};
    dds_sample_info_t info[kMax];
    const dds_return_t n = dds_take(reader, buf, info, kMax, kMax);
    if (n < 0) throw Error(std::string("dds_take: ") + dds_strretcode(n));
    for (int i = 0; i < n; ++i) {
      if (info[i].valid_data) fn(*static_cast<const T*>(buf[i]));
    }
    if (n > 0) dds_return_loan(reader, buf, n);
    if (n < kMax) return;
  }
}

// Reader and writer QoS: the writer's profile of config/dds/apiary_qos.xml (docs/dds.md).
dds_qos_t* Qos(bool transient_local, std::int32_t depth) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(q,
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

struct Options {
  int domain = 0;
  std::vector<int> uavs{1, 2, 3, 4, 5};
  std::string plan_file;
  std::string security_dir;
  std::string security_lib_dir = APIARY_CYCLONE_SECURITY_LIB_DIR;
  unsigned request_id = 1;
  std::vector<double> target;
  double d_safe_m = 0, d_comm_m = 0;
  std::string optimizer;
  unsigned long long evals = 0, seed = 0;
  double timeout_s = 120;
  bool bad_request = false;
};

// The participant: plain, or with DDS Security from an Apiary identity directory (the same
// six files as --security DIR of Apiary's processes, docs/security.md).
dds_entity_t MakeParticipant(const Options& o) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_entity_name(q, "station");
  if (!o.security_dir.empty()) {
    const struct {
      const char* property;
      const char* file;
    } files[] = {
        {"dds.sec.auth.identity_ca", "identity_ca.pem"},
        {"dds.sec.auth.identity_certificate", "cert.pem"},
        {"dds.sec.auth.private_key", "key.pem"},
        {"dds.sec.access.permissions_ca", "permissions_ca.pem"},
        {"dds.sec.access.governance", "governance.p7s"},
        {"dds.sec.access.permissions", "permissions.p7s"},
    };
    for (const auto& f : files) {
      const std::string path = o.security_dir + "/" + f.file;
      if (!std::ifstream(path)) {
        dds_delete_qos(q);
        throw Error("--security = '" + o.security_dir + "': " + f.file +
                    " is missing or unreadable (an Apiary identity directory, docs/security.md)");
      }
      dds_qset_prop(q, f.property, ("file:" + path).c_str());
    }
    const struct {
      const char* plugin;
      const char* library;
      const char* init;
      const char* fini;
    } plugins[] = {
        {"auth", "libdds_security_auth.so", "init_authentication", "finalize_authentication"},
        {"access", "libdds_security_ac.so", "init_access_control", "finalize_access_control"},
        {"crypto", "libdds_security_crypto.so", "init_crypto", "finalize_crypto"},
    };
    for (const auto& p : plugins) {
      const std::string path = o.security_lib_dir + "/" + p.library;
      if (!std::ifstream(path)) {
        dds_delete_qos(q);
        throw Error("Cyclone's DDS Security plugin '" + path +
                    "' is missing (--security-lib-dir names their directory)");
      }
      const std::string key = std::string("dds.sec.") + p.plugin + ".library.";
      dds_qset_prop(q, (key + "path").c_str(), path.c_str());
      dds_qset_prop(q, (key + "init").c_str(), p.init);
      dds_qset_prop(q, (key + "finalize").c_str(), p.fini);
    }
  }
  const dds_entity_t pp = dds_create_participant(static_cast<dds_domainid_t>(o.domain), q, nullptr);
  dds_delete_qos(q);
  return Check(
      pp, "cannot create the Cyclone participant on domain " + std::to_string(o.domain) +
              (o.security_dir.empty() ? "" : " with the identity in '" + o.security_dir + "'"));
}

class Station {
 public:
  explicit Station(const Options& o) : o_(o), pp_(MakeParticipant(o)) {
    status_reader_ =
        Reader(&apiary_msgs_msg_dds__PlannerStatus__desc, "rt/apiary/planner/status", true, 1);
    for (int id : o_.uavs) {
      const std::string at = "rt/apiary/uav" + std::to_string(id) + "/";
      uav_[id].state = Reader(&apiary_msgs_msg_dds__UavState__desc, at + "state", false, 4);
      uav_[id].plan = Reader(&apiary_msgs_msg_dds__ControlPlan__desc, at + "plan", true, 1);
      uav_[id].report = Reader(&apiary_msgs_msg_dds__AgentReport__desc, at + "report", true, 200);
    }
    const dds_entity_t t =
        Topic(&apiary_msgs_msg_dds__FormationRequest__desc, "rt/apiary/formation/request");
    dds_qos_t* q = Qos(false, 256);
    request_writer_ = dds_create_writer(pp_, t, q, nullptr);
    dds_delete_qos(q);
    Check(request_writer_, "cannot create a writer for rt/apiary/formation/request");
  }
  ~Station() { dds_delete(pp_); }
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

  int Run() {
    deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(o_.timeout_s));
    WaitForPlanner();
    SendRequest(o_.request_id, o_.target);
    FollowJob();
    if (o_.bad_request) CheckBadRequest();
    if (!o_.plan_file.empty()) ComparePlanFile();
    std::printf("cyclone-station: %d checks, %d failed\n", checks_, failures_);
    return failures_ == 0 ? 0 : 1;
  }

 private:
  struct Uav {
    dds_entity_t state = 0, plan = 0, report = 0;
    unsigned long long states = 0, last_seq = 0;
    double last_t = -INFINITY;
    int last_phase = -1;
    unsigned phases_seen = 0;          // bit p: a state of phase p arrived
    std::vector<std::uint32_t> flown;  // plan ids of its phase-1 states, each once
    std::optional<Plan> plan_of_job;   // the job's first revision
    std::vector<std::uint8_t> kinds;   // report kinds for the job's plan, in order
    std::optional<double> arrival_error_m;
    int holding_breaches = 0;      // breaches reported after the plan's end
    std::vector<std::string> bad;  // what was wrong with its samples (first few)
  };

  void Expect(bool ok, const std::string& what) {
    ++checks_;
    if (ok) {
      std::printf("ok: %s\n", what.c_str());
    } else {
      ++failures_;
      std::printf("FAIL: %s\n", what.c_str());
    }
    std::fflush(stdout);
  }

  static bool Near(double a, double b) {
    return std::isfinite(a) && std::isfinite(b) &&
           std::fabs(a - b) <= 1e-9 * std::max({1.0, std::fabs(a), std::fabs(b)});
  }

  static std::string Num(double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
  }

  dds_entity_t Topic(const dds_topic_descriptor_t* desc, const std::string& name) {
    return Check(dds_create_topic(pp_, desc, name.c_str(), nullptr, nullptr),
                 "cannot create the topic " + name + " (type " + desc->m_typename + ")");
  }

  dds_entity_t Reader(const dds_topic_descriptor_t* desc, const std::string& name,
                      bool transient_local, std::int32_t depth) {
    const dds_entity_t t = Topic(desc, name);
    dds_qos_t* q = Qos(transient_local, depth);
    const dds_entity_t r = dds_create_reader(pp_, t, q, nullptr);
    dds_delete_qos(q);
    return Check(r, "cannot create a reader for " + name);
  }

  bool TimedOut() const { return Clock::now() > deadline_; }

  // Drains every reader; the checks of single samples are made here.
  void Poll() {
    TakeAll<apiary_msgs_msg_dds__PlannerStatus_>(
        status_reader_, [&](const auto& m) { statuses_.push_back(Copy(m)); });
    for (auto& [id, u] : uav_) {
      TakeAll<apiary_msgs_msg_dds__UavState_>(
          u.state, [&, id = id, &u = u](const auto& m) { OnState(id, u, m); });
      TakeAll<apiary_msgs_msg_dds__ControlPlan_>(u.plan, [&, id = id, &u = u](const auto& m) {
        if (static_cast<int>(m.uav_id) != id)
          Bad(u, "a plan on UAV " + std::to_string(id) + "'s topic carries uav_id " +
                     std::to_string(m.uav_id));
        if (job_ && m.job_id == *job_ && m.revision == 1 && !u.plan_of_job) u.plan_of_job = Copy(m);
      });
      TakeAll<apiary_msgs_msg_dds__AgentReport_>(u.report, [&, id = id, &u = u](const auto& m) {
        if (static_cast<int>(m.uav_id) != id)
          Bad(u, "a report with uav_id " + std::to_string(m.uav_id));
        // A breach after the manoeuvre's end is one of holding: the paper's problem puts no
        // condition on the terminal velocities, so a formation drifts apart after arrival
        // (docs/closed-loop.md). It is counted and printed; the plan is judged on [0, T].
        const bool breach = m.kind == kSafeBreach || m.kind == kCommBreach;
        if (breach && u.plan_of_job && m.plan_id == u.plan_of_job->plan_id &&
            m.sim_time_s > u.plan_of_job->end_sim_time_s() + 1e-6) {
          if (u.holding_breaches++ == 0) {
            std::printf(
                "cyclone-station: UAV %d: a breach while holding after the manoeuvre, at "
                "t = %.2f s (plan end %.2f s): %s\n",
                id, m.sim_time_s, u.plan_of_job->end_sim_time_s(), m.detail ? m.detail : "");
          }
          return;
        }
        if (m.kind == kRejected || breach) {
          Bad(u, "report kind " + std::to_string(m.kind) + ": " + (m.detail ? m.detail : ""));
        }
        if (!u.plan_of_job || m.plan_id != u.plan_of_job->plan_id) return;
        u.kinds.push_back(m.kind);
        if (m.kind == kArrived) u.arrival_error_m = m.formation_error_m;
      });
    }
  }

  void Bad(Uav& u, const std::string& why) {
    if (u.bad.size() < 5) u.bad.push_back(why);
  }

  void OnState(int id, Uav& u, const apiary_msgs_msg_dds__UavState_& m) {
    ++u.states;
    if (static_cast<int>(m.uav_id) != id)
      Bad(u, "a state on its topic carries uav_id " + std::to_string(m.uav_id));
    const double v[] = {m.sim_time_s, m.x_m, m.y_m, m.z_m, m.v_mps, m.gamma_rad, m.chi_rad};
    for (double x : v) {
      if (!std::isfinite(x))
        Bad(u, "state seq " + std::to_string(m.seq) + " has a non-finite value");
    }
    if (m.seq <= u.last_seq)
      Bad(u, "state seq " + std::to_string(m.seq) + " after " + std::to_string(u.last_seq));
    if (m.sim_time_s < u.last_t) Bad(u, "state time went back to " + Num(m.sim_time_s));
    if (m.phase > 2) Bad(u, "state phase " + std::to_string(m.phase));
    if (static_cast<int>(m.phase) < u.last_phase) {
      Bad(u, "state phase went from " + std::to_string(u.last_phase) + " to " +
                 std::to_string(m.phase));
    }
    if (m.phase == 1 && std::find(u.flown.begin(), u.flown.end(), m.plan_id) == u.flown.end())
      u.flown.push_back(m.plan_id);
    u.last_seq = m.seq;
    u.last_t = m.sim_time_s;
    u.last_phase = m.phase;
    if (m.phase <= 2) u.phases_seen |= 1u << m.phase;
  }

  // The planner's latched status says it serves; the request topic has a matched reader.
  void WaitForPlanner() {
    std::optional<Status> idle;
    dds_publication_matched_status_t matched{};
    while (!TimedOut()) {
      Poll();
      for (const Status& s : statuses_) {
        if (s.phase == kIdle) idle = s;
      }
      Check(dds_get_publication_matched_status(request_writer_, &matched),
            "dds_get_publication_matched_status");
      if (idle && matched.current_count > 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!idle || matched.current_count == 0) {
      // What did arrive says which direction failed (discovery, matching or security).
      unsigned long long states = 0;
      for (const auto& [id, u] : uav_) states += u.states;
      const std::string seen = " (read so far: " + std::to_string(statuses_.size()) +
                               " statuses, " + std::to_string(states) + " UAV states; " +
                               std::to_string(matched.current_count) + " request readers matched)";
      if (!idle) {
        throw Error("no idle (serving) planner status on rt/apiary/planner/status within " +
                    Num(o_.timeout_s) + " s: is a planner with --serve running on domain " +
                    std::to_string(o_.domain) + "?" + seen);
      }
      throw Error("no planner's reader matched rt/apiary/formation/request within " +
                  Num(o_.timeout_s) + " s" + seen);
    }
    before_ = idle->job_id;
    std::printf(
        "cyclone-station: planner serving (status job %u: %s); %u request reader(s) matched\n",
        idle->job_id, idle->message.c_str(), matched.current_count);
    Expect(idle->uav_ids.size() == o_.uavs.size(),
           "the planner's status lists " + std::to_string(idle->uav_ids.size()) + " UAVs (" +
               std::to_string(o_.uavs.size()) + " expected)");
    statuses_.clear();
  }

  void SendRequest(unsigned id, std::vector<double> target) {
    apiary_msgs_msg_dds__FormationRequest_ r{};
    r.request_id = id;
    r.target_offsets_m._buffer = target.data();
    r.target_offsets_m._length = static_cast<std::uint32_t>(target.size());
    r.target_offsets_m._maximum = r.target_offsets_m._length;
    r.target_offsets_m._release = false;
    r.d_safe_m = o_.d_safe_m;
    r.d_comm_m = o_.d_comm_m;
    std::string optimizer = o_.optimizer;
    r.optimizer = optimizer.data();
    r.budget_evaluations = o_.evals;
    r.seed = o_.seed;
    Check(dds_write(request_writer_, &r), "cannot write the formation request");
    std::printf("cyclone-station: sent formation request %u (%zu target offsets)\n", id,
                target.size());
    std::fflush(stdout);
  }

  // The job the request started: planned, published, flown, complete; every UAV arrived.
  void FollowJob() {
    std::vector<std::uint8_t> phases;  // the job's status phases, each change once
    std::optional<Status> done, complete;
    auto arrived = [&] {
      for (auto& [id, u] : uav_) {
        if (!u.arrival_error_m || !(u.phases_seen & 4u)) return false;
      }
      return true;
    };
    while (!TimedOut()) {
      Poll();
      for (const Status& s : statuses_) {
        if (s.job_id == before_ && !job_) continue;
        if (!job_) {
          job_ = s.job_id;
          std::printf("cyclone-station: the request started job %u\n", *job_);
        }
        if (s.job_id != *job_) continue;
        if (phases.empty() || phases.back() != s.phase) {
          phases.push_back(s.phase);
          std::printf("cyclone-station: status job %u phase %u: %s\n", s.job_id, s.phase,
                      s.message.c_str());
          std::fflush(stdout);
        }
        if (s.phase == kDone && !done) done = s;
        if (s.phase == kComplete) complete = s;
        if (s.phase == kFailed || s.phase == kConflict) {
          Expect(false, "the planner answered the request with phase " + std::to_string(s.phase) +
                            ": " + s.message);
          return;
        }
      }
      statuses_.clear();
      if (done && complete && arrived()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    Expect(job_.has_value(), "the request started a job (a status of a new job id arrived)");
    Expect(done.has_value(), "the planner answered with phase done (3)");
    Expect(complete.has_value(), "the planner reported the manoeuvre complete (6)");
    if (!done || !complete) return;
    std::printf("cyclone-station: done: %s\ncyclone-station: complete: %s\n", done->message.c_str(),
                complete->message.c_str());
    // Phases only move forward: waiting, optimising, done, (revised,) complete.
    const std::uint8_t order[] = {kWaiting, kOptimising, kDone, kRevised, kComplete};
    auto rank = [&](std::uint8_t p) {
      return static_cast<int>(std::find(std::begin(order), std::end(order), p) - std::begin(order));
    };
    bool forward = true;
    std::string seen;
    for (std::size_t i = 0; i < phases.size(); ++i) {
      seen += (i ? " " : "") + std::to_string(phases[i]);
      if (rank(phases[i]) >= 5 || (i && rank(phases[i]) < rank(phases[i - 1]))) forward = false;
    }
    Expect(forward, "the job's status phases move forward (" + seen + ")");
    Expect(done->certificate_passed, "the done status says the certificate passed");
    done_ = done;
    complete_ = complete;
    for (auto& [id, u] : uav_) {
      const std::string who = "UAV " + std::to_string(id);
      Expect(u.bad.empty(), who + ": every state, plan and report well-formed" +
                                (u.bad.empty() ? "" : " (first problem: " + u.bad.front() + ")"));
      Expect(u.states >= 10, who + ": " + std::to_string(u.states) + " states read");
      Expect(u.phases_seen == 7u, who +
                                      ": states of phases holding, flying and arrived seen (mask " +
                                      std::to_string(u.phases_seen) + ")");
      Expect(u.plan_of_job.has_value(), who + ": the job's plan (revision 1) read");
      if (!u.plan_of_job) continue;
      const Plan& p = *u.plan_of_job;
      Expect(u.flown.size() == 1 && u.flown.front() == p.plan_id,
             who + ": its flying states carry the plan's id " + std::to_string(p.plan_id));
      const std::vector<std::uint8_t> expected{kAccepted, kStarted, kArrived};
      std::string kinds;
      for (auto k : u.kinds) kinds += (kinds.empty() ? "" : " ") + std::to_string(k);
      Expect(u.kinds == expected,
             who + ": reports accepted, started, arrived (kinds " + kinds + ")");
      Expect(u.arrival_error_m && *u.arrival_error_m >= 0 &&
                 *u.arrival_error_m <= p.formation_tolerance_m,
             who + ": arrived " + Num(u.arrival_error_m.value_or(NAN)) +
                 " m from its place (tolerance " + Num(p.formation_tolerance_m) + " m)");
    }
  }

  // A request with 3 target offsets for 5 UAVs: the planner refuses it, naming the field.
  void CheckBadRequest() {
    const unsigned id = o_.request_id + 1;
    SendRequest(id, {1, 2, 3});
    const std::string expected = "rejected formation request " + std::to_string(id) + ": ";
    std::optional<Status> answer;
    while (!TimedOut() && !answer) {
      Poll();
      for (const Status& s : statuses_) {
        if (s.phase == kFailed && s.message.rfind(expected, 0) == 0) answer = s;
      }
      statuses_.clear();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    Expect(answer && answer->message.find("target_offsets_m has 3 values") != std::string::npos,
           "a malformed request was refused with phase failed (4): " +
               (answer ? answer->message : std::string("no answer")));
  }

  // What came over DDS against the planner's plan file (docs/plan-format.md).
  void ComparePlanFile() {
    if (!done_) return;
    std::ifstream in(o_.plan_file);
    if (!in)
      throw Error("cannot open the plan file '" + o_.plan_file + "' (the planner's --output)");
    json f;
    try {
      in >> f;
    } catch (const std::exception& e) {
      throw Error("the plan file '" + o_.plan_file + "' is not JSON: " + e.what());
    }
    auto at = [&](const json& j, const char* key) -> const json& {
      if (!j.is_object() || !j.contains(key))
        throw Error("the plan file '" + o_.plan_file + "' has no '" + key + "'");
      return j.at(key);
    };
    const std::vector<int> uavs = at(f, "uavs").get<std::vector<int>>();
    Expect(uavs == o_.uavs, "the plan file's UAVs are the station's");
    if (o_.seed)
      Expect(at(f, "seed").get<unsigned long long>() == o_.seed,
             "the plan file's seed is the request's");
    if (o_.evals) {
      Expect(
          at(at(f, "budget"), "amount").get<unsigned long long>() == o_.evals,
          "the plan file's budget is the request's " + std::to_string(o_.evals) + " evaluations");
    }
    const double t = at(at(f, "objective"), "T").get<double>();
    const double dt = at(f, "dt_p_s").get<double>();
    const json& cert = at(f, "certificate");
    Expect(Near(t, done_->best_t_s),
           "T: plan file " + Num(t) + " s, status " + Num(done_->best_t_s) + " s");
    Expect(at(cert, "passed").get<bool>(), "the plan file's certificate passed");
    Expect(Near(at(cert, "max_terminal_error_m").get<double>(), done_->certified_error_m),
           "certified worst terminal error: plan file and status agree (" +
               Num(done_->certified_error_m) + " m)");
    Expect(Near(at(cert, "min_pair_distance_m").get<double>(), done_->certified_min_pair_m),
           "certified minimum pair distance: plan file and status agree (" +
               Num(done_->certified_min_pair_m) + " m)");
    std::map<int, double> terminal;
    for (const json& e : at(cert, "terminal_errors"))
      terminal[at(e, "uav").get<int>()] = at(e, "terminal_error_m").get<double>();
    std::map<int, const json*> controls;
    for (const json& c : at(f, "controls")) controls[at(c, "uav").get<int>()] = &at(c, "segments");
    for (std::size_t i = 0; i < o_.uavs.size(); ++i) {
      const int id = o_.uavs[i];
      const std::string who = "UAV " + std::to_string(id);
      const auto& u = uav_.at(id);
      if (!u.plan_of_job) continue;
      const Plan& p = *u.plan_of_job;
      Expect(static_cast<int>(p.centre_uav_id) == at(f, "centre_uav").get<int>(),
             who + ": centre UAV " + std::to_string(p.centre_uav_id));
      Expect(Near(p.dt_p_s, dt),
             who + ": dt_p " + Num(p.dt_p_s) + " s (plan file " + Num(dt) + " s)");
      Expect(Near(p.dt_p_s * static_cast<double>(p.thrust_n.size()), t),
             who + ": " + std::to_string(p.thrust_n.size()) + " segments x dt_p = T");
      Expect(Near(p.start_sim_time_s + t, complete_->manoeuvre_end_sim_time_s),
             who + ": plan start + T = the status's manoeuvre end " +
                 Num(complete_->manoeuvre_end_sim_time_s) + " s");
      Expect(p.certificate_passed && terminal.count(id) &&
                 Near(p.certified_terminal_error_m, terminal[id]),
             who + ": certified terminal error " + Num(p.certified_terminal_error_m) +
                 " m as in the file");
      if (o_.target.size() == 3 * o_.uavs.size()) {
        bool same = true;
        for (int k = 0; k < 3; ++k) same = same && p.offset_m[k] == o_.target[3 * i + k];
        Expect(same, who + ": the plan's target offset is the request's");
      }
      if (!controls.count(id)) {
        Expect(false, who + ": the plan file has its controls");
        continue;
      }
      const json& segs = *controls[id];
      bool same = segs.size() == p.thrust_n.size();
      std::string first_diff;
      for (std::size_t k = 0; same && k < segs.size(); ++k) {
        const json& s = segs[k];
        const struct {
          const char* name;
          double file, dds;
        } pairs[] = {{"duration_s", at(s, "duration_s").get<double>(), p.dt_p_s},
                     {"start_s", at(s, "start_s").get<double>(), p.dt_p_s * static_cast<double>(k)},
                     {"thrust_n", at(s, "thrust_n").get<double>(), p.thrust_n[k]},
                     {"load_factor", at(s, "load_factor").get<double>(), p.load_factor[k]},
                     {"roll_rad", at(s, "roll_rad").get<double>(), p.roll_rad[k]}};
        for (const auto& q : pairs) {
          if (!Near(q.file, q.dds) && !(q.file == 0 && std::fabs(q.dds) < 1e-9)) {
            same = false;
            first_diff = " (segment " + std::to_string(k) + " " + q.name + ": file " + Num(q.file) +
                         ", DDS " + Num(q.dds) + ")";
            break;
          }
        }
      }
      Expect(same, who + ": " + std::to_string(segs.size()) +
                       " segments' durations, thrust, load factor and roll as in the plan file" +
                       first_diff);
    }
  }

  Options o_;
  dds_entity_t pp_;
  dds_entity_t status_reader_ = 0, request_writer_ = 0;
  std::map<int, Uav> uav_;
  std::vector<Status> statuses_;
  std::uint32_t before_ = 0;
  std::optional<std::uint32_t> job_;
  std::optional<Status> done_, complete_;
  Clock::time_point deadline_;
  int checks_ = 0, failures_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "apiary-cyclone-station - a Cyclone DDS ground station for Apiary (the interop test)"};
  Options o;
  app.add_option("--domain", o.domain, "DDS domain id")->check(CLI::Range(0, 232))->required();
  app.add_option("--uavs", o.uavs, "UAV ids, in scenario order")->capture_default_str();
  app.add_option("--plan", o.plan_file, "The planner's plan file (its --output) to compare with");
  app.add_option("--security", o.security_dir, "An Apiary identity directory (DDS Security on)");
  app.add_option("--security-lib-dir", o.security_lib_dir, "Where Cyclone's security plugins are")
      ->capture_default_str();
  app.add_option("--id", o.request_id, "Request id")->capture_default_str();
  app.add_option("--target", o.target, "Target offsets, 3 per UAV in scenario order (m)");
  app.add_option("--d-safe-m", o.d_safe_m, "Safety distance (m; 0: the scenario's)");
  app.add_option("--d-comm-m", o.d_comm_m, "Communication range (m; 0: the scenario's)");
  app.add_option("--optimizer", o.optimizer, "Optimiser (empty: the planner's)");
  app.add_option("--evals", o.evals, "Evaluation budget (0: the planner's)");
  app.add_option("--seed", o.seed, "Seed (0: the planner's)");
  app.add_flag("--bad-request", o.bad_request,
               "Then send a malformed request and expect the planner to refuse it");
  app.add_option("--timeout-s", o.timeout_s, "Give up after this long")->capture_default_str();
  if (auto code = apiary::process::ParseCommandLine(app, argc, argv, "apiary-cyclone-station"))
    return *code;
  try {
    if (!o.target.empty() && o.target.size() != 3 * o.uavs.size()) {
      throw Error("--target has " + std::to_string(o.target.size()) +
                  " values: must have 3 per UAV (" + std::to_string(3 * o.uavs.size()) + ")");
    }
    Station station(o);
    return station.Run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "apiary-cyclone-station: error: %s\n", e.what());
    return 2;
  }
}
