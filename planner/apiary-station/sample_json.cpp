#include "sample_json.hpp"

#include <cmath>
#include <cstdio>

#include "apiary/dds/convert.hpp"
#include "apiary/dds/topics.hpp"

namespace apiary::service {

namespace {

template <class V>
Json Array(const V& v) {
  Json a = Json::array();
  for (const auto& x : v) a.push_back(x);
  return a;
}

std::string Num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// A flag for each non-finite value among `fields`.
struct Field {
  const char* name;
  double value;
};
void Finite(std::vector<std::string>& flags, std::initializer_list<Field> fields) {
  for (const Field& f : fields) {
    if (!std::isfinite(f.value))
      flags.push_back(std::string(f.name) + " = " + Num(f.value) + ": must be finite");
  }
}
template <class V>
void FiniteSeq(std::vector<std::string>& flags, const char* name, const V& v) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) {
      flags.push_back(std::string(name) + "[" + std::to_string(k) + "] = " + Num(v[k]) +
                      ": must be finite");
      return;  // one per sequence is enough
    }
  }
}
void Size(std::vector<std::string>& flags, const char* name, std::size_t has, std::size_t want,
          const std::string& why) {
  if (has != want) {
    flags.push_back(std::string(name) + " has " + std::to_string(has) + " values: must have " +
                    std::to_string(want) + " (" + why + ")");
  }
}
void AtMost(std::vector<std::string>& flags, const char* name, unsigned v, unsigned max) {
  if (v > max) {
    flags.push_back(std::string(name) + " = " + std::to_string(v) + ": must be 0 to " +
                    std::to_string(max));
  }
}

}  // namespace

template <>
const char* TypeName<msg::UavState_>() {
  return "UavState_";
}
template <>
const char* TypeName<msg::ControlPlan_>() {
  return "ControlPlan_";
}
template <>
const char* TypeName<msg::AgentReport_>() {
  return "AgentReport_";
}
template <>
const char* TypeName<msg::PlannerStatus_>() {
  return "PlannerStatus_";
}
template <>
const char* TypeName<msg::FormationRequest_>() {
  return "FormationRequest_";
}
template <>
const char* TypeName<msg::EvalProblem_>() {
  return "EvalProblem_";
}
template <>
const char* TypeName<msg::EvalBatch_>() {
  return "EvalBatch_";
}
template <>
const char* TypeName<msg::EvalResult_>() {
  return "EvalResult_";
}
template <>
const char* TypeName<msg::WorkerAnnounce_>() {
  return "WorkerAnnounce_";
}

Json ToJson(const msg::UavState_& m) {
  return {{"uav_id", m.uav_id()},
          {"seq", m.seq()},
          {"sim_time_s", m.sim_time_s()},
          {"x_m", m.x_m()},
          {"y_m", m.y_m()},
          {"z_m", m.z_m()},
          {"v_mps", m.v_mps()},
          {"gamma_rad", m.gamma_rad()},
          {"chi_rad", m.chi_rad()},
          {"plan_id", m.plan_id()},
          {"phase", m.phase()}};
}

Json ToJson(const msg::ControlPlan_& m) {
  return {{"uav_id", m.uav_id()},
          {"job_id", m.job_id()},
          {"plan_id", m.plan_id()},
          {"revision", m.revision()},
          {"start_sim_time_s", m.start_sim_time_s()},
          {"start_unix_time_s", m.start_unix_time_s()},
          {"time_scale", m.time_scale()},
          {"dt_p_s", m.dt_p_s()},
          {"thrust_n", Array(m.thrust_n())},
          {"load_factor", Array(m.load_factor())},
          {"roll_rad", Array(m.roll_rad())},
          {"centre_uav_id", m.centre_uav_id()},
          {"target_offset_x_m", m.target_offset_x_m()},
          {"target_offset_y_m", m.target_offset_y_m()},
          {"target_offset_z_m", m.target_offset_z_m()},
          {"d_safe_m", m.d_safe_m()},
          {"d_comm_m", m.d_comm_m()},
          {"predicted_x_m", m.predicted_x_m()},
          {"predicted_y_m", m.predicted_y_m()},
          {"predicted_z_m", m.predicted_z_m()},
          {"predicted_v_mps", m.predicted_v_mps()},
          {"predicted_gamma_rad", m.predicted_gamma_rad()},
          {"predicted_chi_rad", m.predicted_chi_rad()},
          {"certificate_passed", m.certificate_passed()},
          {"certified_terminal_error_m", m.certified_terminal_error_m()},
          {"planned_terminal_error_m", m.planned_terminal_error_m()},
          {"certified_min_pair_m", m.certified_min_pair_m()},
          {"certified_max_pair_m", m.certified_max_pair_m()},
          {"formation_tolerance_m", m.formation_tolerance_m()}};
}

Json ToJson(const msg::AgentReport_& m) {
  return {{"uav_id", m.uav_id()},
          {"plan_id", m.plan_id()},
          {"sim_time_s", m.sim_time_s()},
          {"kind", m.kind()},
          {"other_uav_id", m.other_uav_id()},
          {"distance_m", m.distance_m()},
          {"formation_error_m", m.formation_error_m()},
          {"breaches", m.breaches()},
          {"detail", m.detail()}};
}

Json ToJson(const msg::PlannerStatus_& m) {
  return {{"job_id", m.job_id()},
          {"phase", m.phase()},
          {"revision", m.revision()},
          {"revision_wall_s", m.revision_wall_s()},
          {"manoeuvre_end_sim_time_s", m.manoeuvre_end_sim_time_s()},
          {"lost_uavs", Array(m.lost_uavs())},
          {"other_planner", m.other_planner()},
          {"uav_ids", Array(m.uav_ids())},
          {"cycle", m.cycle()},
          {"evaluations", m.evaluations()},
          {"evaluations_per_s", m.evaluations_per_s()},
          {"workers", m.workers()},
          {"best_j", m.best_j()},
          {"best_j1", m.best_j1()},
          {"best_j2", m.best_j2()},
          {"best_j3", m.best_j3()},
          {"best_t_s", m.best_t_s()},
          {"formation_error_m", m.formation_error_m()},
          {"rejected_samples", m.rejected_samples()},
          {"resent_chunks", m.resent_chunks()},
          {"certificate_passed", m.certificate_passed()},
          {"certified_error_m", m.certified_error_m()},
          {"certified_min_pair_m", m.certified_min_pair_m()},
          {"certified_max_pair_m", m.certified_max_pair_m()},
          {"search_t_s", m.search_t_s()},
          {"message", m.message()}};
}

Json ToJson(const msg::FormationRequest_& m) {
  return {{"request_id", m.request_id()},
          {"target_offsets_m", Array(m.target_offsets_m())},
          {"d_safe_m", m.d_safe_m()},
          {"d_comm_m", m.d_comm_m()},
          {"optimizer", m.optimizer()},
          {"budget_evaluations", m.budget_evaluations()},
          {"seed", m.seed()}};
}

Json ToJson(const msg::EvalProblem_& m) {
  return {{"job_id", m.job_id()},
          {"name", m.name()},
          {"kernel", m.kernel()},
          {"gravity_mps2", m.gravity_mps2()},
          {"air_density_kgpm3", m.air_density_kgpm3()},
          {"wing_area_m2", m.wing_area_m2()},
          {"drag_coefficient", m.drag_coefficient()},
          {"weight_n", m.weight_n()},
          {"thrust_min_n", m.thrust_min_n()},
          {"thrust_max_n", m.thrust_max_n()},
          {"load_factor_min", m.load_factor_min()},
          {"load_factor_max", m.load_factor_max()},
          {"roll_min_rad", m.roll_min_rad()},
          {"roll_max_rad", m.roll_max_rad()},
          {"d_safe_m", m.d_safe_m()},
          {"d_comm_m", m.d_comm_m()},
          {"centre_index", m.centre_index()},
          {"uav_ids", Array(m.uav_ids())},
          {"initial_states", Array(m.initial_states())},
          {"target_offsets_m", Array(m.target_offsets_m())},
          {"segments", m.segments()},
          {"dt_min_s", m.dt_min_s()},
          {"dt_max_s", m.dt_max_s()},
          {"substeps", m.substeps()},
          {"sigma1", m.sigma1()},
          {"sigma2", m.sigma2()},
          {"sigma3", m.sigma3()},
          {"length_unit_m", m.length_unit_m()},
          {"v_min_mps", m.v_min_mps()},
          {"gamma_max_rad", m.gamma_max_rad()},
          {"nonphysical_mode", m.nonphysical_mode()},
          {"nonphysical_penalty", m.nonphysical_penalty()},
          {"terminal_velocity", m.terminal_velocity()},
          {"velocity_weight_s", m.velocity_weight_s()}};
}

Json ToJson(const msg::EvalBatch_& m) {
  return {{"job_id", m.job_id()},           {"batch_id", m.batch_id()},
          {"first_index", m.first_index()}, {"count", m.count()},
          {"dimension", m.dimension()},     {"candidates", Array(m.candidates())}};
}

Json ToJson(const msg::EvalResult_& m) {
  return {{"worker", m.worker()},
          {"job_id", m.job_id()},
          {"batch_id", m.batch_id()},
          {"first_index", m.first_index()},
          {"count", m.count()},
          {"j", Array(m.j())},
          {"j1", Array(m.j1())},
          {"j2", Array(m.j2())},
          {"j3", Array(m.j3())},
          {"t_s", Array(m.t_s())},
          {"time_in_model_s", Array(m.time_in_model_s())},
          {"formation_error_m", Array(m.formation_error_m())},
          {"in_model", Array(m.in_model())},
          {"queue_ns", m.queue_ns()},
          {"eval_ns", m.eval_ns()},
          {"build_ns", m.build_ns()}};
}

Json ToJson(const msg::WorkerAnnounce_& m) {
  return {{"worker", m.worker()},       {"pid", m.pid()},
          {"threads", m.threads()},     {"job_id", m.job_id()},
          {"evaluated", m.evaluated()}, {"rejected_samples", m.rejected_samples()},
          {"state", m.state()}};
}

std::vector<std::string> Flags(const msg::UavState_& m, const Scenario*) {
  std::vector<std::string> f;
  if (std::string why = dds::CheckState(m); !why.empty()) f.push_back(why);
  return f;
}

std::vector<std::string> Flags(const msg::ControlPlan_& m, const Scenario* s) {
  std::vector<std::string> f;
  const std::size_t n = m.thrust_n().size();
  if (n == 0 || m.load_factor().size() != n || m.roll_rad().size() != n) {
    f.push_back("thrust_n/load_factor/roll_rad have " + std::to_string(n) + "/" +
                std::to_string(m.load_factor().size()) + "/" + std::to_string(m.roll_rad().size()) +
                " values: must have the same number each, at least 1");
  }
  FiniteSeq(f, "thrust_n", m.thrust_n());
  FiniteSeq(f, "load_factor", m.load_factor());
  FiniteSeq(f, "roll_rad", m.roll_rad());
  Finite(f, {{"start_sim_time_s", m.start_sim_time_s()},
             {"dt_p_s", m.dt_p_s()},
             {"target_offset_x_m", m.target_offset_x_m()},
             {"target_offset_y_m", m.target_offset_y_m()},
             {"target_offset_z_m", m.target_offset_z_m()},
             {"d_safe_m", m.d_safe_m()},
             {"d_comm_m", m.d_comm_m()},
             {"predicted_x_m", m.predicted_x_m()},
             {"predicted_y_m", m.predicted_y_m()},
             {"predicted_z_m", m.predicted_z_m()}});
  if (f.empty() && s) {
    if (std::string why = dds::CheckPlan(m, *s, static_cast<int>(m.uav_id())); !why.empty())
      f.push_back(why);
  }
  return f;
}

std::vector<std::string> Flags(const msg::AgentReport_& m, const Scenario*) {
  std::vector<std::string> f;
  AtMost(f, "kind", m.kind(), 7);
  Finite(f, {{"sim_time_s", m.sim_time_s()}});
  // distance_m and formation_error_m may be -1 (not known) but never NaN.
  Finite(f, {{"distance_m", m.distance_m()}, {"formation_error_m", m.formation_error_m()}});
  return f;
}

std::vector<std::string> Flags(const msg::PlannerStatus_& m, const Scenario*) {
  std::vector<std::string> f;
  AtMost(f, "phase", m.phase(), 7);
  // best_* are infinite before the first evaluation: only NaN is wrong there.
  for (const Field& x : {Field{"best_j", m.best_j()}, Field{"best_t_s", m.best_t_s()},
                         Field{"evaluations_per_s", m.evaluations_per_s()},
                         Field{"formation_error_m", m.formation_error_m()}}) {
    if (std::isnan(x.value)) f.push_back(std::string(x.name) + " = nan: must not be NaN");
  }
  return f;
}

std::vector<std::string> Flags(const msg::FormationRequest_& m, const Scenario* s) {
  std::vector<std::string> f;
  const std::size_t n = m.target_offsets_m().size();
  if (n % 3 != 0 || (s && n != 0 && n != 3 * s->uavs.size())) {
    f.push_back("target_offsets_m has " + std::to_string(n) + " values: must have 3 per UAV" +
                (s ? " (" + std::to_string(3 * s->uavs.size()) + ")" : std::string()) + " or none");
  }
  FiniteSeq(f, "target_offsets_m", m.target_offsets_m());
  Finite(f, {{"d_safe_m", m.d_safe_m()}, {"d_comm_m", m.d_comm_m()}});
  return f;
}

std::vector<std::string> Flags(const msg::EvalProblem_& m, const Scenario*) {
  std::vector<std::string> f;
  const std::size_t n = m.uav_ids().size();
  Size(f, "initial_states", m.initial_states().size(), 6 * n, "6 per UAV");
  Size(f, "target_offsets_m", m.target_offsets_m().size(), 3 * n, "3 per UAV");
  FiniteSeq(f, "initial_states", m.initial_states());
  FiniteSeq(f, "target_offsets_m", m.target_offsets_m());
  Finite(f, {{"d_safe_m", m.d_safe_m()}, {"d_comm_m", m.d_comm_m()}});
  AtMost(f, "nonphysical_mode", m.nonphysical_mode(), 1);
  AtMost(f, "terminal_velocity", m.terminal_velocity(), 1);
  return f;
}

std::vector<std::string> Flags(const msg::EvalBatch_& m, const Scenario*) {
  std::vector<std::string> f;
  Size(f, "candidates", m.candidates().size(), static_cast<std::size_t>(m.count()) * m.dimension(),
       "count x dimension");
  FiniteSeq(f, "candidates", m.candidates());
  return f;
}

std::vector<std::string> Flags(const msg::EvalResult_& m, const Scenario*) {
  std::vector<std::string> f;
  const std::size_t n = m.count();
  Size(f, "j", m.j().size(), n, "count");
  Size(f, "j1", m.j1().size(), n, "count");
  Size(f, "j2", m.j2().size(), n, "count");
  Size(f, "j3", m.j3().size(), n, "count");
  Size(f, "t_s", m.t_s().size(), n, "count");
  Size(f, "time_in_model_s", m.time_in_model_s().size(), n, "count");
  Size(f, "formation_error_m", m.formation_error_m().size(), n, "count");
  Size(f, "in_model", m.in_model().size(), n, "count");
  for (std::size_t k = 0; k < m.j().size(); ++k) {
    if (std::isnan(m.j()[k])) {
      f.push_back("j[" + std::to_string(k) + "] = nan: must not be NaN");
      break;
    }
  }
  return f;
}

std::vector<std::string> Flags(const msg::WorkerAnnounce_& m, const Scenario*) {
  std::vector<std::string> f;
  AtMost(f, "state", m.state(), 1);
  if (!dds::IsValidWorkerName(m.worker())) {
    f.push_back("worker = '" + m.worker() + "': must be 1-64 of [A-Za-z0-9_-]");
  }
  return f;
}

Json RecordingSchema() {
  // Units are in the field names (m, s, rad, N, mps, ns); the IDL (idl/apiary_msgs.idl) is
  // the reference for the sample types' fields.
  Json common = {
      {"record", "the record kind: header, sample, planned_track, note or end"},
      {"t_recv_ns", "when the station took the sample from DDS: UNIX time (ns, the system clock)"}};
  Json sample = common;
  sample["topic"] = "the DDS topic name (rt/apiary/...)";
  sample["type"] =
      "the IDL type: UavState_, ControlPlan_, AgentReport_, PlannerStatus_, FormationRequest_, "
      "EvalProblem_, EvalBatch_, EvalResult_ or WorkerAnnounce_";
  sample["sample"] =
      "every field of the type under its IDL name (units in the names); a non-finite double "
      "is null";
  sample["flags"] =
      "optional: what is wrong with the sample (non-finite values, sequences of the wrong "
      "size, enumerations out of range), one string each; absent when valid";
  Json track = common;
  track["uav_id"] = "the UAV";
  track["job_id"] = "the plan's job";
  track["plan_id"] = "the plan";
  track["revision"] = "the plan's revision (1 = the manoeuvre's first plan)";
  track["from_sim_time_s"] =
      "simulated time (s) of the UAV state the track was flown from (the latest the station "
      "had when the plan came)";
  track["start_sim_time_s"] = "the plan's start (s, the swarm's simulated clock)";
  track["end_sim_time_s"] = "the plan's end (s)";
  track["t_s"] = "simulated times of the points (s), from the plan's start to its end";
  track["x_m"] = "positions at t_s (m); likewise y_m, z_m";
  track["y_m"] = "(m)";
  track["z_m"] = "altitude (m)";
  Json note = common;
  note["message"] =
      "something the station could not do (a topic it may not read, a track it "
      "could not fly), in words";
  Json end = common;
  end["samples"] = "sample records written";
  end["flagged"] = "of which with flags";
  end["dropped"] = "samples lost because the station's queue was full";
  Json header = common;
  header["format"] = "apiary-recording";
  header["version"] = "format version (this is 1)";
  header["domain"] = "DDS domain id";
  header["uav_ids"] = "the UAVs whose topics were read at the start (more may be discovered)";
  header["topics"] = "the topics read at the start";
  header["scenario"] =
      "the station's scenario: name, d_safe_m, d_comm_m, centre_uav_id, uavs (id, "
      "target_offset_m [x, y, z] (m), initial state), or null";
  header["schema"] = "this description";
  return {{"header", header},
          {"sample", sample},
          {"planned_track", track},
          {"note", note},
          {"end", end},
          {"enumerations",
           {{"UavState_.phase", "0 holding, 1 flying, 2 arrived"},
            {"AgentReport_.kind",
             "0 plan accepted, 1 plan rejected, 2 d_safe breach, 3 d_comm breach, 4 arrived, 5 "
             "plan started, 6 UAV lost, 7 UAV back"},
            {"PlannerStatus_.phase",
             "0 idle, 1 waiting for states, 2 optimising, 3 done, 4 failed, 5 revised, 6 "
             "complete, 7 conflict"}}}};
}

}  // namespace apiary::service
