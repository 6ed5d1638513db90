#include "apiary/scenario.hpp"

#include <cmath>
#include <set>
#include <sstream>

namespace apiary {

std::string FormatNumber(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

namespace {

std::string Num(double v) { return FormatNumber(v); }

void Require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (!ok) throw ValidationError(field, "= " + Num(value) + ": " + rule);
}
void RequireFinite(const std::string& field, double value) {
  Require(std::isfinite(value), field, value, "must be finite");
}
void RequirePositive(const std::string& field, double value) {
  RequireFinite(field, value);
  Require(value > 0, field, value, "must be > 0");
}

std::string Uav(int i) { return "uavs[" + std::to_string(i) + "]"; }
std::string Target(int i) { return "target.offsets_m[" + std::to_string(i) + "]"; }

}  // namespace

void Scenario::Validate() const {
  if (name.empty()) throw ValidationError("name", "must not be empty");
  RequirePositive("airframe.gravity_mps2", airframe.gravity_mps2);
  RequirePositive("airframe.air_density_kgpm3", airframe.air_density_kgpm3);
  RequirePositive("airframe.wing_area_m2", airframe.wing_area_m2);
  RequirePositive("airframe.drag_coefficient", airframe.drag_coefficient);
  RequirePositive("airframe.weight_n", airframe.weight_n);

  const struct {
    const char* field;
    double lo, hi;
  } bounds_rows[] = {
      {"control_bounds.thrust_n", bounds.lower.thrust_n, bounds.upper.thrust_n},
      {"control_bounds.load_factor", bounds.lower.load_factor, bounds.upper.load_factor},
      {"control_bounds.roll_deg", bounds.lower.roll_rad, bounds.upper.roll_rad},
  };
  for (const auto& r : bounds_rows) {
    RequireFinite(std::string(r.field) + "[0]", r.lo);
    RequireFinite(std::string(r.field) + "[1]", r.hi);
    Require(r.lo < r.hi, std::string(r.field) + "[1]", r.hi,
            "upper bound must be > lower bound " + Num(r.lo));
  }
  Require(bounds.lower.thrust_n >= 0, "control_bounds.thrust_n[0]", bounds.lower.thrust_n,
          "thrust must be >= 0");
  Require(bounds.lower.roll_rad >= -M_PI / 2 - 1e-12 && bounds.upper.roll_rad <= M_PI / 2 + 1e-12,
          "control_bounds.roll_deg", bounds.upper.roll_rad * 180 / M_PI,
          "roll bounds must lie within [-90, 90] deg");

  RequirePositive("constraints.d_safe_m", d_safe_m);
  RequirePositive("constraints.d_comm_m", d_comm_m);
  Require(d_comm_m > d_safe_m, "constraints.d_comm_m", d_comm_m,
          "must be > d_safe_m = " + Num(d_safe_m));

  Require(cptd.segments >= 1, "cptd.segments", cptd.segments, "must be >= 1");
  Require(cptd.substeps >= 1, "cptd.substeps", cptd.substeps, "must be >= 1");
  RequirePositive("cptd.dt_p_s[0]", cptd.dt_min_s);
  RequireFinite("cptd.dt_p_s[1]", cptd.dt_max_s);
  Require(cptd.dt_max_s > cptd.dt_min_s, "cptd.dt_p_s[1]", cptd.dt_max_s,
          "must be > dt_p_s[0] = " + Num(cptd.dt_min_s));

  RequireFinite("objective.sigma1", objective.sigma1);
  Require(objective.sigma1 >= 0, "objective.sigma1", objective.sigma1, "must be >= 0");
  RequireFinite("objective.sigma2", objective.sigma2);
  Require(objective.sigma2 >= 0, "objective.sigma2", objective.sigma2, "must be >= 0");
  RequireFinite("objective.sigma3", objective.sigma3);
  Require(objective.sigma3 >= 0, "objective.sigma3", objective.sigma3, "must be >= 0");
  RequirePositive("objective.length_unit_m", objective.length_unit_m);
  RequirePositive("objective.model_limits.v_min_mps", objective.limits.v_min_mps);
  RequirePositive("objective.model_limits.gamma_max_deg", objective.limits.gamma_max_rad);
  Require(objective.limits.gamma_max_rad < M_PI / 2, "objective.model_limits.gamma_max_deg",
          objective.limits.gamma_max_rad * 180 / M_PI, "must be < 90 deg");
  RequirePositive("objective.nonphysical.penalty", objective.nonphysical_penalty);

  Require(num_uavs() >= 2, "uavs", num_uavs(), "a formation needs at least 2 UAVs");
  Require(centre_index >= 0 && centre_index < num_uavs(), "centre_uav", centre_index + 1,
          "must be the id of one of the scenario's UAVs");
  std::set<int> ids;
  for (int i = 0; i < num_uavs(); ++i) {
    const UavSpec& u = uavs[i];
    Require(u.id >= 1, Uav(i) + ".id", u.id, "must be >= 1");
    Require(ids.insert(u.id).second, Uav(i) + ".id", u.id, "ids must be unique");
    const double p[3] = {u.initial.x, u.initial.y, u.initial.z};
    for (int k = 0; k < 3; ++k) {
      RequireFinite(Uav(i) + ".position_m[" + std::to_string(k) + "]", p[k]);
      RequireFinite(Target(i) + "[" + std::to_string(k) + "]", u.target_offset_m[k]);
    }
    RequireFinite(Uav(i) + ".speed_mps", u.initial.v);
    Require(u.initial.v > objective.limits.v_min_mps, Uav(i) + ".speed_mps", u.initial.v,
            "must be > objective.model_limits.v_min_mps = " + Num(objective.limits.v_min_mps));
    RequireFinite(Uav(i) + ".flight_path_deg", u.initial.gamma);
    Require(std::abs(u.initial.gamma) < objective.limits.gamma_max_rad, Uav(i) + ".flight_path_deg",
            u.initial.gamma * 180 / M_PI,
            "|flight_path_deg| must be < objective.model_limits.gamma_max_deg = " +
                Num(objective.limits.gamma_max_rad * 180 / M_PI));
    RequireFinite(Uav(i) + ".heading_deg", u.initial.chi);
  }
  const auto& c = uavs[centre_index].target_offset_m;
  Require(c[0] == 0 && c[1] == 0 && c[2] == 0, Target(centre_index), std::hypot(c[0], c[1], c[2]),
          "the centre UAV's target offset must be [0, 0, 0]");
  for (int i = 0; i < num_uavs(); ++i) {
    for (int j = i + 1; j < num_uavs(); ++j) {
      const UavState &a = uavs[i].initial, &b = uavs[j].initial;
      const double d = std::hypot(a.x - b.x, a.y - b.y, a.z - b.z);
      Require(
          d >= d_safe_m, Uav(j) + ".position_m", d,
          "UAV " + std::to_string(uavs[i].id) + " and UAV " + std::to_string(uavs[j].id) +
              " start this many metres apart: must be >= constraints.d_safe_m = " + Num(d_safe_m));
      const auto &ra = uavs[i].target_offset_m, &rb = uavs[j].target_offset_m;
      const double dt = std::hypot(ra[0] - rb[0], ra[1] - rb[1], ra[2] - rb[2]);
      Require(dt >= d_safe_m && dt <= d_comm_m, Target(j), dt,
              "target places of UAV " + std::to_string(uavs[i].id) + " and UAV " +
                  std::to_string(uavs[j].id) +
                  " are this many metres apart: must lie in [d_safe_m, d_comm_m] = [" +
                  Num(d_safe_m) + ", " + Num(d_comm_m) + "]");
    }
  }
}

}  // namespace apiary
