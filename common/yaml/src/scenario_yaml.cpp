#include <cmath>
#include <fstream>
#include <sstream>

#include "yaml_reader.hpp"

namespace apiary {
namespace {

constexpr double kDeg = M_PI / 180.0;

Scenario Parse(const YAML::Node& root, detail::SourceMap& src) {
  detail::YamlReader r(root, "", &src);
  Scenario s;
  s.name = r.Str("name");
  if (auto d = r.OptionalStr("description")) s.description = *d;

  auto a = r.Map("airframe");
  s.airframe.gravity_mps2 = a.Real("gravity_mps2");
  s.airframe.air_density_kgpm3 = a.Real("air_density_kgpm3");
  s.airframe.wing_area_m2 = a.Real("wing_area_m2");
  s.airframe.drag_coefficient = a.Real("drag_coefficient");
  s.airframe.weight_n = a.Real("weight_n");
  a.Finish();

  auto b = r.Map("control_bounds");
  auto thrust = b.Reals("thrust_n", 2);
  auto load = b.Reals("load_factor", 2);
  auto roll = b.Reals("roll_deg", 2);
  s.bounds.lower = {thrust[0], load[0], roll[0] * kDeg};
  s.bounds.upper = {thrust[1], load[1], roll[1] * kDeg};
  b.Finish();

  auto c = r.Map("constraints");
  s.d_safe_m = c.Real("d_safe_m");
  s.d_comm_m = c.Real("d_comm_m");
  s.formation_tolerance_m = c.Real("formation_tolerance_m");
  c.Finish();

  const int centre_id = r.Int32("centre_uav");
  auto uavs = r.SeqOfMaps("uavs");
  s.centre_index = -1;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    auto& u = uavs[i];
    UavSpec spec;
    spec.id = u.Int32("id");
    auto p = u.Reals("position_m", 3);
    spec.initial.x = p[0];
    spec.initial.y = p[1];
    spec.initial.z = p[2];
    spec.initial.v = u.Real("speed_mps");
    spec.initial.gamma = u.Real("flight_path_deg") * kDeg;
    spec.initial.chi = u.Real("heading_deg") * kDeg;
    u.Finish();
    if (spec.id == centre_id) s.centre_index = static_cast<int>(i);
    s.uavs.push_back(spec);
  }
  if (s.centre_index < 0) {
    r.Fail("centre_uav",
           "= " + std::to_string(centre_id) + ": must be the id of one of the UAVs in uavs");
  }

  auto target = r.Map("target");
  const YAML::Node offsets = target.Node("offsets_m");
  if (!offsets.IsSequence() || offsets.size() != s.uavs.size()) {
    target.Fail("offsets_m", "has " + std::to_string(offsets.IsSequence() ? offsets.size() : 0) +
                                 " entries: must have one per UAV of uavs (" +
                                 std::to_string(s.uavs.size()) + "), in the same order");
  }
  for (std::size_t i = 0; i < s.uavs.size(); ++i) {
    const auto t = target.RealsAt(offsets[i], "offsets_m[" + std::to_string(i) + "]", 3);
    s.uavs[i].target_offset_m = {t[0], t[1], t[2]};
  }
  if (const auto v = target.OptionalStr("velocity")) {
    if (*v == "free")
      s.terminal_velocity = TerminalVelocity::kFree;
    else if (*v == "match")
      s.terminal_velocity = TerminalVelocity::kMatch;
    else
      target.Fail("velocity", "= '" + *v + "': must be free or match");
  }
  if (target.Has("velocity_tolerance_mps"))
    s.velocity_tolerance_mps = target.Real("velocity_tolerance_mps");
  target.Finish();

  auto k = r.Map("cptd");
  s.cptd.segments = k.Int32("segments");
  auto dt = k.Reals("dt_p_s", 2);
  s.cptd.dt_min_s = dt[0];
  s.cptd.dt_max_s = dt[1];
  s.cptd.substeps = k.Int32("substeps");
  s.cptd.max_step_s = k.Real("max_step_s");
  s.cptd.reference_step_s = k.Real("reference_step_s");
  k.Finish();

  auto o = r.Map("objective");
  s.objective.sigma1 = o.Real("sigma1");
  s.objective.sigma2 = o.Real("sigma2");
  s.objective.sigma3 = o.Real("sigma3");
  s.objective.length_unit_m = o.Real("length_unit_m");
  if (o.Has("velocity_weight_s")) s.objective.velocity_weight_s = o.Real("velocity_weight_s");
  auto lim = o.Map("model_limits");
  s.objective.limits.v_min_mps = lim.Real("v_min_mps");
  s.objective.limits.gamma_max_rad = lim.Real("gamma_max_deg") * kDeg;
  lim.Finish();
  auto np = o.Map("nonphysical");
  const std::string mode = np.Str("mode");
  if (mode == "flat")
    s.objective.nonphysical_mode = NonphysicalMode::kFlat;
  else if (mode == "graded")
    s.objective.nonphysical_mode = NonphysicalMode::kGraded;
  else
    np.Fail("mode", "= '" + mode + "': must be flat or graded");
  s.objective.nonphysical_penalty = np.Real("penalty");
  np.Finish();
  o.Finish();
  r.Finish();

  try {
    s.Validate();
  } catch (const ValidationError& e) {
    src.Fail(e);
  }
  return s;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Scenario LoadScenarioString(const std::string& yaml, const std::string& source_name) {
  detail::SourceMap src{source_name, {}, {}};
  return Parse(detail::ParseYaml(yaml, src), src);
}

Scenario LoadScenarioFile(const std::string& path) {
  return LoadScenarioString(ReadFile(path), path);
}

// Shared with optimizer_yaml.cpp.
std::string ReadConfigFile(const std::string& path) { return ReadFile(path); }

}  // namespace apiary
