#include "apiary/dds/convert.hpp"

#include <cmath>
#include <sstream>

#include "apiary/dds/topics.hpp"

namespace apiary::dds {
namespace {

std::string Num(double v) { return FormatNumber(v); }

// First non-finite entry of a sequence, or -1.
int FirstNonFinite(const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

bool IsValidWorkerName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

msg::EvalProblem_ ProblemToMsg(const Scenario& s, std::uint32_t job_id, Kernel kernel) {
  msg::EvalProblem_ m;
  m.job_id(job_id);
  m.name(s.name);
  m.kernel(KernelName(kernel));
  m.gravity_mps2(s.airframe.gravity_mps2);
  m.air_density_kgpm3(s.airframe.air_density_kgpm3);
  m.wing_area_m2(s.airframe.wing_area_m2);
  m.drag_coefficient(s.airframe.drag_coefficient);
  m.weight_n(s.airframe.weight_n);
  m.thrust_min_n(s.bounds.lower.thrust_n);
  m.thrust_max_n(s.bounds.upper.thrust_n);
  m.load_factor_min(s.bounds.lower.load_factor);
  m.load_factor_max(s.bounds.upper.load_factor);
  m.roll_min_rad(s.bounds.lower.roll_rad);
  m.roll_max_rad(s.bounds.upper.roll_rad);
  m.d_safe_m(s.d_safe_m);
  m.d_comm_m(s.d_comm_m);
  m.centre_index(static_cast<std::uint32_t>(s.centre_index));
  for (const UavSpec& u : s.uavs) {
    m.uav_ids().push_back(static_cast<std::uint32_t>(u.id));
    const UavState& q = u.initial;
    for (double v : {q.x, q.y, q.z, q.v, q.gamma, q.chi}) m.initial_states().push_back(v);
    for (double v : u.target_offset_m) m.target_offsets_m().push_back(v);
  }
  m.segments(static_cast<std::uint32_t>(s.cptd.segments));
  m.dt_min_s(s.cptd.dt_min_s);
  m.dt_max_s(s.cptd.dt_max_s);
  m.substeps(static_cast<std::uint32_t>(s.cptd.substeps));
  m.sigma1(s.objective.sigma1);
  m.sigma2(s.objective.sigma2);
  m.sigma3(s.objective.sigma3);
  m.length_unit_m(s.objective.length_unit_m);
  m.v_min_mps(s.objective.limits.v_min_mps);
  m.gamma_max_rad(s.objective.limits.gamma_max_rad);
  m.nonphysical_mode(s.objective.nonphysical_mode == NonphysicalMode::kFlat ? 0 : 1);
  m.nonphysical_penalty(s.objective.nonphysical_penalty);
  m.terminal_velocity(s.terminal_velocity == TerminalVelocity::kFree ? 0 : 1);
  m.velocity_weight_s(s.objective.velocity_weight_s);
  return m;
}

Scenario ProblemFromMsg(const msg::EvalProblem_& m) {
  const std::size_t n = m.uav_ids().size();
  if (m.initial_states().size() != 6 * n || m.target_offsets_m().size() != 3 * n) {
    throw std::invalid_argument(
        "problem: initial_states has " + std::to_string(m.initial_states().size()) +
        " values and target_offsets_m " + std::to_string(m.target_offsets_m().size()) +
        ": must have 6 and 3 per UAV (" + std::to_string(n) + " UAVs)");
  }
  if (m.segments() < 1 || m.segments() > 10000 || m.substeps() < 1 || m.substeps() > 100000) {
    throw std::invalid_argument("problem: segments = " + std::to_string(m.segments()) +
                                ", substeps = " + std::to_string(m.substeps()) +
                                ": must lie in [1, 10000] and [1, 100000]");
  }
  if (m.nonphysical_mode() > 1) {
    throw std::invalid_argument(
        "problem: nonphysical_mode = " + std::to_string(m.nonphysical_mode()) +
        ": must be 0 (flat) or 1 (graded)");
  }
  if (m.terminal_velocity() > 1) {
    throw std::invalid_argument(
        "problem: terminal_velocity = " + std::to_string(m.terminal_velocity()) +
        ": must be 0 (free) or 1 (match)");
  }
  Scenario s;
  s.name = m.name();
  s.airframe = {m.gravity_mps2(), m.air_density_kgpm3(), m.wing_area_m2(), m.drag_coefficient(),
                m.weight_n()};
  s.bounds.lower = {m.thrust_min_n(), m.load_factor_min(), m.roll_min_rad()};
  s.bounds.upper = {m.thrust_max_n(), m.load_factor_max(), m.roll_max_rad()};
  s.d_safe_m = m.d_safe_m();
  s.d_comm_m = m.d_comm_m();
  s.centre_index = static_cast<int>(m.centre_index());
  for (std::size_t i = 0; i < n; ++i) {
    UavSpec u;
    u.id = static_cast<int>(m.uav_ids()[i]);
    const double* q = m.initial_states().data() + 6 * i;
    u.initial = {q[0], q[1], q[2], q[3], q[4], q[5]};
    const double* r = m.target_offsets_m().data() + 3 * i;
    u.target_offset_m = {r[0], r[1], r[2]};
    s.uavs.push_back(u);
  }
  s.cptd = {static_cast<int>(m.segments()), m.dt_min_s(), m.dt_max_s(),
            static_cast<int>(m.substeps())};
  s.objective.sigma1 = m.sigma1();
  s.objective.sigma2 = m.sigma2();
  s.objective.sigma3 = m.sigma3();
  s.objective.length_unit_m = m.length_unit_m();
  s.objective.limits = {m.v_min_mps(), m.gamma_max_rad()};
  s.objective.nonphysical_mode =
      m.nonphysical_mode() == 0 ? NonphysicalMode::kFlat : NonphysicalMode::kGraded;
  s.objective.nonphysical_penalty = m.nonphysical_penalty();
  s.terminal_velocity =
      m.terminal_velocity() == 0 ? TerminalVelocity::kFree : TerminalVelocity::kMatch;
  s.objective.velocity_weight_s = m.velocity_weight_s();
  s.Validate();
  return s;
}

FormationProblem FormationProblemFromMsg(const msg::EvalProblem_& m) {
  const Kernel k = ParseKernel(m.kernel() == "auto" ? "invalid" : m.kernel());
  return FormationProblem(ProblemFromMsg(m), k);
}

std::string CheckBatch(const msg::EvalBatch_& b, std::uint32_t job_id, int dimension) {
  if (b.job_id() != job_id) {
    return "batch " + std::to_string(b.batch_id()) + ": job_id = " + std::to_string(b.job_id()) +
           ": not the job this worker holds (" + std::to_string(job_id) + ")";
  }
  if (static_cast<int>(b.dimension()) != dimension) {
    return "batch " + std::to_string(b.batch_id()) +
           ": dimension = " + std::to_string(b.dimension()) + ": the problem's is " +
           std::to_string(dimension);
  }
  if (b.count() < 1 || b.count() > 1000000) {
    return "batch " + std::to_string(b.batch_id()) + ": count = " + std::to_string(b.count()) +
           ": must lie in [1, 1000000]";
  }
  const std::size_t want =
      static_cast<std::size_t>(b.count()) * static_cast<std::size_t>(dimension);
  if (b.candidates().size() != want) {
    return "batch " + std::to_string(b.batch_id()) + ": candidates has " +
           std::to_string(b.candidates().size()) +
           " values: must be count x dimension = " + std::to_string(want);
  }
  if (const int k = FirstNonFinite(b.candidates()); k >= 0) {
    return "batch " + std::to_string(b.batch_id()) + ": candidates[" + std::to_string(k) +
           "] = " + Num(b.candidates()[k]) + ": must be finite";
  }
  return "";
}

void FillResult(msg::EvalResult_& r, const std::vector<Objective>& objectives) {
  r.count(static_cast<std::uint32_t>(objectives.size()));
  r.j().clear();
  r.j1().clear();
  r.j2().clear();
  r.j3().clear();
  r.t_s().clear();
  r.time_in_model_s().clear();
  r.formation_error_m().clear();
  r.in_model().clear();
  for (const Objective& o : objectives) {
    r.j().push_back(o.J);
    r.j1().push_back(o.J1);
    r.j2().push_back(o.J2);
    r.j3().push_back(o.J3);
    r.t_s().push_back(o.T);
    r.time_in_model_s().push_back(o.time_in_model_s);
    r.formation_error_m().push_back(o.formation_error_m);
    r.in_model().push_back(o.in_model ? 1 : 0);
  }
}

std::string CheckResult(const msg::EvalResult_& r) {
  const std::string at =
      "result of batch " + std::to_string(r.batch_id()) + " from '" + r.worker() + "'";
  const std::size_t n = r.count();
  const struct {
    const char* name;
    const std::vector<double>* v;
  } parts[] = {{"j", &r.j()},
               {"j1", &r.j1()},
               {"j2", &r.j2()},
               {"j3", &r.j3()},
               {"t_s", &r.t_s()},
               {"time_in_model_s", &r.time_in_model_s()},
               {"formation_error_m", &r.formation_error_m()}};
  for (const auto& p : parts) {
    if (p.v->size() != n) {
      return at + ": " + p.name + " has " + std::to_string(p.v->size()) +
             " values: must have count = " + std::to_string(n);
    }
    if (const int k = FirstNonFinite(*p.v); k >= 0) {
      return at + ": " + p.name + "[" + std::to_string(k) + "] = " + Num((*p.v)[k]) +
             ": must be finite";
    }
  }
  if (r.in_model().size() != n) {
    return at + ": in_model has " + std::to_string(r.in_model().size()) +
           " values: must have count = " + std::to_string(n);
  }
  return "";
}

Objective ResultAt(const msg::EvalResult_& r, int k) {
  Objective o;
  o.J = r.j()[k];
  o.J1 = r.j1()[k];
  o.J2 = r.j2()[k];
  o.J3 = r.j3()[k];
  o.T = r.t_s()[k];
  o.time_in_model_s = r.time_in_model_s()[k];
  o.formation_error_m = r.formation_error_m()[k];
  o.in_model = r.in_model()[k] != 0;
  return o;
}

msg::UavState_ StateToMsg(int uav_id, std::uint64_t seq, double sim_time_s, const UavState& s,
                          std::uint32_t plan_id, std::uint8_t phase) {
  msg::UavState_ m;
  m.uav_id(static_cast<std::uint32_t>(uav_id));
  m.seq(seq);
  m.sim_time_s(sim_time_s);
  m.x_m(s.x);
  m.y_m(s.y);
  m.z_m(s.z);
  m.v_mps(s.v);
  m.gamma_rad(s.gamma);
  m.chi_rad(s.chi);
  m.plan_id(plan_id);
  m.phase(phase);
  return m;
}

UavState StateFromMsg(const msg::UavState_& m) {
  return {m.x_m(), m.y_m(), m.z_m(), m.v_mps(), m.gamma_rad(), m.chi_rad()};
}

std::string CheckState(const msg::UavState_& m) {
  const std::string at =
      "state of UAV " + std::to_string(m.uav_id()) + " (seq " + std::to_string(m.seq()) + ")";
  const struct {
    const char* name;
    double v;
  } f[] = {{"sim_time_s", m.sim_time_s()},
           {"x_m", m.x_m()},
           {"y_m", m.y_m()},
           {"z_m", m.z_m()},
           {"v_mps", m.v_mps()},
           {"gamma_rad", m.gamma_rad()},
           {"chi_rad", m.chi_rad()}};
  for (const auto& x : f) {
    if (!std::isfinite(x.v)) return at + ": " + x.name + " = " + Num(x.v) + ": must be finite";
  }
  if (!(m.v_mps() > 0)) return at + ": v_mps = " + Num(m.v_mps()) + ": must be > 0";
  if (!(std::abs(m.gamma_rad()) < M_PI / 2)) {
    return at + ": gamma_rad = " + Num(m.gamma_rad()) + ": must lie in (-pi/2, pi/2)";
  }
  if (m.phase() > 2) return at + ": phase = " + std::to_string(m.phase()) + ": must be 0, 1 or 2";
  return "";
}

msg::ControlPlan_ PlanToMsg(const FormationProblem& p, const Eigen::VectorXd& x, int uav,
                            const Trajectory& predicted, const PlanContext& ctx) {
  const Scenario& s = p.scenario();
  const ControlPlan plan = p.Decode(x);
  msg::ControlPlan_ m;
  m.uav_id(static_cast<std::uint32_t>(s.uavs[uav].id));
  m.job_id(ctx.job_id);
  m.plan_id(ctx.plan_id);
  m.revision(ctx.revision);
  m.start_sim_time_s(ctx.start_sim_time_s);
  m.start_unix_time_s(ctx.start_unix_time_s);
  m.time_scale(ctx.time_scale);
  m.dt_p_s(plan.dt_p_s);
  for (const Control& c : plan.controls[uav]) {
    m.thrust_n().push_back(c.thrust_n);
    m.load_factor().push_back(c.load_factor);
    m.roll_rad().push_back(c.roll_rad);
  }
  m.centre_uav_id(static_cast<std::uint32_t>(s.uavs[s.centre_index].id));
  m.target_offset_x_m(s.uavs[uav].target_offset_m[0]);
  m.target_offset_y_m(s.uavs[uav].target_offset_m[1]);
  m.target_offset_z_m(s.uavs[uav].target_offset_m[2]);
  m.d_safe_m(s.d_safe_m);
  m.d_comm_m(s.d_comm_m);
  const UavState& e = predicted.states[uav].back();
  m.predicted_x_m(e.x);
  m.predicted_y_m(e.y);
  m.predicted_z_m(e.z);
  m.predicted_v_mps(e.v);
  m.predicted_gamma_rad(e.gamma);
  m.predicted_chi_rad(e.chi);
  if (!ctx.certificate) throw std::invalid_argument("PlanToMsg: a plan needs its certificate");
  const Certificate& c = *ctx.certificate;
  m.certificate_passed(c.passed());
  m.certified_terminal_error_m(c.terminal_error_m.at(uav));
  m.planned_terminal_error_m(static_cast<std::size_t>(uav) < ctx.planned_terminal_error_m.size()
                                 ? ctx.planned_terminal_error_m[uav]
                                 : -1.0);
  m.certified_min_pair_m(c.min_pair_m);
  m.certified_max_pair_m(c.max_pair_m);
  m.formation_tolerance_m(c.tolerance_m);
  return m;
}

std::string CheckPlan(const msg::ControlPlan_& m, const Scenario& s, int uav_id) {
  const std::string at =
      "plan " + std::to_string(m.plan_id()) + " for UAV " + std::to_string(m.uav_id());
  if (static_cast<int>(m.uav_id()) != uav_id) {
    return at + ": uav_id = " + std::to_string(m.uav_id()) + ": this agent is UAV " +
           std::to_string(uav_id);
  }
  // A revision flies the rest of its manoeuvre: the segments left, 1 to the scenario's n_p.
  const std::size_t n = m.thrust_n().size(), np = static_cast<std::size_t>(s.cptd.segments);
  if (n < 1 || n > np || m.load_factor().size() != n || m.roll_rad().size() != n) {
    return at + ": has " + std::to_string(m.thrust_n().size()) + "/" +
           std::to_string(m.load_factor().size()) + "/" + std::to_string(m.roll_rad().size()) +
           " thrust/load-factor/roll values: must have the same number each, 1 to " +
           std::to_string(np) + " (the scenario's segments)";
  }
  const struct {
    const char* name;
    double v;
  } scalars[] = {{"start_sim_time_s", m.start_sim_time_s()},
                 {"start_unix_time_s", m.start_unix_time_s()},
                 {"time_scale", m.time_scale()},
                 {"dt_p_s", m.dt_p_s()},
                 {"target_offset_x_m", m.target_offset_x_m()},
                 {"target_offset_y_m", m.target_offset_y_m()},
                 {"target_offset_z_m", m.target_offset_z_m()},
                 {"d_safe_m", m.d_safe_m()},
                 {"d_comm_m", m.d_comm_m()}};
  for (const auto& x : scalars) {
    if (!std::isfinite(x.v)) return at + ": " + x.name + " = " + Num(x.v) + ": must be finite";
  }
  if (!(m.time_scale() > 0 && m.time_scale() <= 10000)) {
    return at + ": time_scale = " + Num(m.time_scale()) + ": must lie in (0, 10000]";
  }
  // Simulated times beyond 1e12 s lose the resolution an agent's grid needs (1e-4 s there;
  // at 1e17 s, t + 0.5 == t: the agent would never advance).
  if (std::fabs(m.start_sim_time_s()) > 1e12) {
    return at + ": start_sim_time_s = " + Num(m.start_sim_time_s()) + ": must lie in [-1e12, 1e12]";
  }
  if (m.revision() < 1) return at + ": revision = 0: revisions count from 1";
  if (!m.certificate_passed()) {
    return at +
           ": certificate_passed = false: the planner's certificate failed (certified "
           "terminal error " +
           Num(m.certified_terminal_error_m()) + " m), a failed plan is never flown";
  }
  if (m.dt_p_s() < s.cptd.dt_min_s || m.dt_p_s() > s.cptd.dt_max_s) {
    return at + ": dt_p_s = " + Num(m.dt_p_s()) + ": must lie in [" + Num(s.cptd.dt_min_s) + ", " +
           Num(s.cptd.dt_max_s) + "]";
  }
  if (!(m.d_safe_m() > 0 && m.d_comm_m() > m.d_safe_m())) {
    return at + ": d_safe_m = " + Num(m.d_safe_m()) + ", d_comm_m = " + Num(m.d_comm_m()) +
           ": must satisfy 0 < d_safe < d_comm";
  }
  // The agent's own scenario is the airframe's envelope: a plan may tighten the separation
  // limits (a ground station asked for more room), never loosen them.
  if (m.d_safe_m() < s.d_safe_m) {
    return at + ": d_safe_m = " + Num(m.d_safe_m()) + ": must be >= this agent's d_safe (" +
           Num(s.d_safe_m) + " m): a plan may tighten the separation, never loosen it";
  }
  if (m.d_comm_m() > s.d_comm_m) {
    return at + ": d_comm_m = " + Num(m.d_comm_m()) + ": must be <= this agent's d_comm (" +
           Num(s.d_comm_m) + " m): a plan may tighten the range, never loosen it";
  }
  const struct {
    const char* name;
    const std::vector<double>* v;
    double lo, hi;
  } rows[] = {
      {"thrust_n", &m.thrust_n(), s.bounds.lower.thrust_n, s.bounds.upper.thrust_n},
      {"load_factor", &m.load_factor(), s.bounds.lower.load_factor, s.bounds.upper.load_factor},
      {"roll_rad", &m.roll_rad(), s.bounds.lower.roll_rad, s.bounds.upper.roll_rad}};
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < n; ++k) {
      const double v = (*r.v)[k];
      if (!std::isfinite(v) || v < r.lo || v > r.hi) {
        return at + ": " + r.name + "[" + std::to_string(k) + "] = " + Num(v) +
               ": must be finite and in [" + Num(r.lo) + ", " + Num(r.hi) + "] (control bounds)";
      }
    }
  }
  return "";
}

}  // namespace apiary::dds
