#include "apiary/scenario.hpp"

#include <cmath>
#include <set>

namespace apiary {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

std::string Uav(int i) { return "uavs[" + std::to_string(i) + "]"; }
std::string Target(int i) { return "target.offsets_m[" + std::to_string(i) + "]"; }
std::string Num(double v) { return FormatNumber(v); }

}  // namespace

void Scenario::Validate() const {
  using namespace check;
  That(!name.empty(), "name", "''", "must not be empty");
  Gt("airframe.gravity_mps2", airframe.gravity_mps2, 0);
  Gt("airframe.air_density_kgpm3", airframe.air_density_kgpm3, 0);
  Gt("airframe.wing_area_m2", airframe.wing_area_m2, 0);
  Gt("airframe.drag_coefficient", airframe.drag_coefficient, 0);
  Gt("airframe.weight_n", airframe.weight_n, 0);

  const struct {
    const char* field;
    double lo, hi, unit;  // unit: the file's unit per SI unit (roll in degrees)
  } bounds_rows[] = {
      {"control_bounds.thrust_n", bounds.lower.thrust_n, bounds.upper.thrust_n, 1},
      {"control_bounds.load_factor", bounds.lower.load_factor, bounds.upper.load_factor, 1},
      {"control_bounds.roll_deg", bounds.lower.roll_rad, bounds.upper.roll_rad, kRadToDeg},
  };
  for (const auto& r : bounds_rows) {
    const std::string f = r.field;
    Finite(f + "[0]", r.lo * r.unit);
    Gt(f + "[1]", r.hi * r.unit, r.lo * r.unit, f + "[0]");
  }
  Ge("control_bounds.thrust_n[0]", bounds.lower.thrust_n, 0);
  Ge("control_bounds.roll_deg[0]", bounds.lower.roll_rad * kRadToDeg, -90.0 - 1e-9);
  Le("control_bounds.roll_deg[1]", bounds.upper.roll_rad * kRadToDeg, 90.0 + 1e-9);

  Gt("constraints.d_safe_m", d_safe_m, 0);
  Gt("constraints.d_comm_m", d_comm_m, d_safe_m, "constraints.d_safe_m");
  Gt("constraints.formation_tolerance_m", formation_tolerance_m, 0);
  Gt("target.velocity_tolerance_mps", velocity_tolerance_mps, 0);
  Le("target.velocity_tolerance_mps", velocity_tolerance_mps, 1e5);

  IntIn("cptd.segments", cptd.segments, 1, 10000);
  IntIn("cptd.substeps", cptd.substeps, 1, 100000);
  InLeftOpen("cptd.max_step_s", cptd.max_step_s, 0, 10);
  Gt("cptd.reference_step_s", cptd.reference_step_s, 1e-6);
  Le("cptd.reference_step_s", cptd.reference_step_s, cptd.max_step_s, "cptd.max_step_s");
  Gt("cptd.dt_p_s[0]", cptd.dt_min_s, 0);
  Gt("cptd.dt_p_s[1]", cptd.dt_max_s, cptd.dt_min_s, "cptd.dt_p_s[0]");
  Le("cptd.dt_p_s[1]", cptd.dt_max_s, 1e6);

  Ge("objective.sigma1", objective.sigma1, 0);
  Ge("objective.sigma2", objective.sigma2, 0);
  Ge("objective.sigma3", objective.sigma3, 0);
  Gt("objective.length_unit_m", objective.length_unit_m, 0);
  Gt("objective.velocity_weight_s", objective.velocity_weight_s, 0);
  Le("objective.velocity_weight_s", objective.velocity_weight_s, 1e6);
  Gt("objective.model_limits.v_min_mps", objective.limits.v_min_mps, 0);
  Gt("objective.model_limits.gamma_max_deg", objective.limits.gamma_max_rad * kRadToDeg, 0);
  Lt("objective.model_limits.gamma_max_deg", objective.limits.gamma_max_rad * kRadToDeg, 90);
  Gt("objective.nonphysical.penalty", objective.nonphysical_penalty, 0);

  That(num_uavs() >= 2, "uavs", std::to_string(num_uavs()) + " UAVs",
       "a formation needs at least 2 UAVs");
  That(num_uavs() <= 1000, "uavs", std::to_string(num_uavs()) + " UAVs",
       "at most 1000 UAVs (the pair checks grow as N^2)");
  That(3LL * num_uavs() * cptd.segments + 1 <= 1000000, "cptd.segments",
       std::to_string(cptd.segments) + " with " + std::to_string(num_uavs()) + " UAVs",
       "the decision vector 3 N n_p + 1 must have at most 1,000,000 values");
  That(centre_index >= 0 && centre_index < num_uavs(), "centre_uav",
       std::to_string(static_cast<long long>(centre_index) + 1),
       "must be the id of one of the scenario's UAVs");
  std::set<int> ids;
  for (int i = 0; i < num_uavs(); ++i) {
    const UavSpec& u = uavs[i];
    IntIn(Uav(i) + ".id", u.id, 1, 1000000);
    That(ids.insert(u.id).second, Uav(i) + ".id", std::to_string(u.id), "ids must be unique");
    const double p[3] = {u.initial.x, u.initial.y, u.initial.z};
    for (int k = 0; k < 3; ++k) {
      InClosed(Uav(i) + ".position_m[" + std::to_string(k) + "]", p[k], -1e9, 1e9);
      InClosed(Target(i) + "[" + std::to_string(k) + "]", u.target_offset_m[k], -1e9, 1e9);
    }
    Gt(Uav(i) + ".speed_mps", u.initial.v, objective.limits.v_min_mps,
       "objective.model_limits.v_min_mps");
    Le(Uav(i) + ".speed_mps", u.initial.v, 1e5);
    Finite(Uav(i) + ".flight_path_deg", u.initial.gamma);
    That(std::abs(u.initial.gamma) < objective.limits.gamma_max_rad, Uav(i) + ".flight_path_deg",
         Num(u.initial.gamma * kRadToDeg),
         "|flight_path_deg| must be < objective.model_limits.gamma_max_deg = " +
             Num(objective.limits.gamma_max_rad * kRadToDeg));
    InClosed(Uav(i) + ".heading_deg", u.initial.chi * kRadToDeg, -3600, 3600);
  }
  const auto& c = uavs[centre_index].target_offset_m;
  That(c[0] == 0 && c[1] == 0 && c[2] == 0, Target(centre_index),
       "[" + Num(c[0]) + ", " + Num(c[1]) + ", " + Num(c[2]) + "]",
       "the centre UAV's target offset must be [0, 0, 0]");
  for (int i = 0; i < num_uavs(); ++i) {
    for (int j = i + 1; j < num_uavs(); ++j) {
      const UavState &a = uavs[i].initial, &b = uavs[j].initial;
      const double d = std::hypot(a.x - b.x, a.y - b.y, a.z - b.z);
      That(d >= d_safe_m, Uav(j) + ".position_m",
           Num(d) + " m from UAV " + std::to_string(uavs[i].id),
           "UAVs must start at least constraints.d_safe_m = " + Num(d_safe_m) + " m apart");
      const auto &ra = uavs[i].target_offset_m, &rb = uavs[j].target_offset_m;
      const double dt = std::hypot(ra[0] - rb[0], ra[1] - rb[1], ra[2] - rb[2]);
      That(dt >= d_safe_m && dt <= d_comm_m, Target(j),
           Num(dt) + " m from the place of UAV " + std::to_string(uavs[i].id),
           "target places must lie [d_safe_m, d_comm_m] = [" + Num(d_safe_m) + ", " +
               Num(d_comm_m) + "] m apart");
    }
  }
}

}  // namespace apiary
