#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "yaml_reader.hpp"

namespace apiary {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The defaults of the optional keys are the core's (scenario.hpp, model.hpp: the paper's
// airframe, bounds and weights), except where docs/configuration.md says otherwise.
Scenario Parse(const YAML::Node& root, detail::SourceMap& src) {
  const Scenario d;  // the defaults
  detail::YamlReader r(root, "", &src);
  r.Known({"name", "description", "airframe", "control_bounds", "constraints", "centre_uav", "uavs",
           "target", "cptd", "objective"});
  Scenario s;
  s.name = r.Str("name");
  if (auto desc = r.OptionalStr("description")) s.description = *desc;

  auto a = r.MapOr("airframe");
  a.Known({"gravity_mps2", "air_density_kgpm3", "wing_area_m2", "drag_coefficient", "weight_n"});
  s.airframe.gravity_mps2 = a.Real("gravity_mps2", d.airframe.gravity_mps2);
  s.airframe.air_density_kgpm3 = a.Real("air_density_kgpm3", d.airframe.air_density_kgpm3);
  s.airframe.wing_area_m2 = a.Real("wing_area_m2", d.airframe.wing_area_m2);
  s.airframe.drag_coefficient = a.Real("drag_coefficient", d.airframe.drag_coefficient);
  s.airframe.weight_n = a.Real("weight_n", d.airframe.weight_n);
  a.Finish();

  auto b = r.MapOr("control_bounds");
  b.Known({"thrust_n", "load_factor", "roll_deg"});
  const ControlBounds& db = d.bounds;
  auto thrust = b.Reals("thrust_n", 2, {db.lower.thrust_n, db.upper.thrust_n});
  auto load = b.Reals("load_factor", 2, {db.lower.load_factor, db.upper.load_factor});
  auto roll = b.Reals("roll_deg", 2, {db.lower.roll_rad / kDeg, db.upper.roll_rad / kDeg});
  s.bounds.lower = {thrust[0], load[0], roll[0] * kDeg};
  s.bounds.upper = {thrust[1], load[1], roll[1] * kDeg};
  if (b.Has("roll_deg") && std::abs(roll[0]) <= 3.2 && std::abs(roll[1]) <= 3.2 &&
      (roll[0] != 0 || roll[1] != 0)) {
    src.Warn(src.LineOf("control_bounds.roll_deg"),
             "control_bounds.roll_deg = [" + FormatNumber(roll[0]) + ", " + FormatNumber(roll[1]) +
                 "] looks like radians: the key is in degrees (the paper's bounds are [-90, 90])");
  }
  b.Finish();

  auto c = r.Map("constraints");
  c.Known({"d_safe_m", "d_comm_m", "formation_tolerance_m"});
  s.d_safe_m = c.Real("d_safe_m");
  s.d_comm_m = c.Real("d_comm_m");
  s.formation_tolerance_m = c.Real("formation_tolerance_m", d.formation_tolerance_m);
  c.Finish();

  const int centre_id = r.Int32("centre_uav");
  auto uavs = r.SeqOfMaps("uavs");
  s.centre_index = -1;
  bool headings_small = !uavs.empty(), headings_fractional = false;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    auto& u = uavs[i];
    u.Known({"id", "position_m", "speed_mps", "flight_path_deg", "heading_deg"});
    UavSpec spec;
    spec.id = u.Int32("id");
    auto p = u.Reals("position_m", 3);
    spec.initial.x = p[0];
    spec.initial.y = p[1];
    spec.initial.z = p[2];
    spec.initial.v = u.Real("speed_mps");
    spec.initial.gamma = u.Real("flight_path_deg", 0.0) * kDeg;
    const double heading = u.Real("heading_deg");
    spec.initial.chi = heading * kDeg;
    headings_small = headings_small && std::abs(heading) <= 6.3;
    headings_fractional = headings_fractional || heading != std::round(heading);
    if (spec.initial.v > 343) {
      src.Warn(src.LineOf(u.Field("speed_mps")),
               u.Field("speed_mps") + " = " + FormatNumber(spec.initial.v) +
                   " m/s is above the speed of sound: km/h? (the key is in m/s)");
    }
    u.Finish();
    if (spec.id == centre_id) s.centre_index = static_cast<int>(i);
    s.uavs.push_back(spec);
  }
  if (headings_small && headings_fractional) {
    src.Warn(src.LineOf("uavs"),
             "every uavs[].heading_deg lies within +-6.3 and some are fractional: radians? "
             "(the key is in degrees)");
  }
  if (s.centre_index < 0) {
    r.Fail("centre_uav",
           "= " + std::to_string(centre_id) + ": must be the id of one of the UAVs in uavs");
  }

  auto target = r.Map("target");
  target.Known({"offsets_m", "velocity", "velocity_tolerance_mps"});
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
  const std::string v = target.Str("velocity", "free");
  if (v == "free")
    s.terminal_velocity = TerminalVelocity::kFree;
  else if (v == "match")
    s.terminal_velocity = TerminalVelocity::kMatch;
  else
    target.Fail("velocity", "= '" + Abbreviate(v) + "': must be free or match");
  s.velocity_tolerance_mps = target.Real("velocity_tolerance_mps", d.velocity_tolerance_mps);
  target.Finish();

  auto k = r.MapOr("cptd");
  k.Known({"segments", "dt_p_s", "substeps", "max_step_s", "reference_step_s"});
  s.cptd.segments = k.Int32("segments", d.cptd.segments);
  auto dt = k.Reals("dt_p_s", 2, {d.cptd.dt_min_s, d.cptd.dt_max_s});
  s.cptd.dt_min_s = dt[0];
  s.cptd.dt_max_s = dt[1];
  s.cptd.substeps = k.Int32("substeps", d.cptd.substeps);
  s.cptd.max_step_s = k.Real("max_step_s", d.cptd.max_step_s);
  s.cptd.reference_step_s = k.Real("reference_step_s", d.cptd.reference_step_s);
  k.Finish();

  auto o = r.MapOr("objective");
  o.Known({"sigma1", "sigma2", "sigma3", "length_unit_m", "velocity_weight_s", "model_limits",
           "nonphysical"});
  const ObjectiveSettings& dobj = d.objective;
  s.objective.sigma1 = o.Real("sigma1", dobj.sigma1);
  s.objective.sigma2 = o.Real("sigma2", dobj.sigma2);
  s.objective.sigma3 = o.Real("sigma3", dobj.sigma3);
  s.objective.length_unit_m = o.Real("length_unit_m", dobj.length_unit_m);
  s.objective.velocity_weight_s = o.Real("velocity_weight_s", dobj.velocity_weight_s);
  auto lim = o.MapOr("model_limits");
  lim.Known({"v_min_mps", "gamma_max_deg"});
  s.objective.limits.v_min_mps = lim.Real("v_min_mps", dobj.limits.v_min_mps);
  const double gamma_max_deg = lim.Real("gamma_max_deg", dobj.limits.gamma_max_rad / kDeg);
  s.objective.limits.gamma_max_rad = gamma_max_deg * kDeg;
  if (lim.Has("gamma_max_deg") && gamma_max_deg <= 1.6) {
    src.Warn(src.LineOf("objective.model_limits.gamma_max_deg"),
             "objective.model_limits.gamma_max_deg = " + FormatNumber(gamma_max_deg) +
                 " looks like radians: the key is in degrees (default 85.9437, 1.5 rad)");
  }
  lim.Finish();
  auto np = o.MapOr("nonphysical");
  np.Known({"mode", "penalty"});
  // The default is graded (docs/objective.md): it gives the search a slope out of the
  // non-physical region; every shipped scenario uses it.
  const std::string mode = np.Str("mode", "graded");
  if (mode == "flat")
    s.objective.nonphysical_mode = NonphysicalMode::kFlat;
  else if (mode == "graded")
    s.objective.nonphysical_mode = NonphysicalMode::kGraded;
  else
    np.Fail("mode", "= '" + Abbreviate(mode) + "': must be flat or graded");
  s.objective.nonphysical_penalty = np.Real("penalty", dobj.nonphysical_penalty);
  np.Finish();
  o.Finish();
  r.Finish();
  return s;
}

// Parse, then the core's rules (the first broken one thrown, at its line).
Scenario ParseAndValidate(const YAML::Node& root, detail::SourceMap& src) {
  Scenario s = Parse(root, src);
  try {
    s.Validate();
  } catch (const ValidationError& e) {
    src.Fail(e);
  }
  return s;
}

std::string ReadFile(const std::string& path) {
  // Only a regular file of a sane size: a FIFO or a device would block or never end.
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw ConfigError(path + ": cannot open the file");
  if (!S_ISREG(st.st_mode)) {
    throw ConfigError(path +
                      ": is not a regular file (a directory, device, pipe or socket): "
                      "refused");
  }
  if (st.st_size > (64LL << 20)) {
    throw ConfigError(path + ": " + std::to_string(st.st_size) +
                      " bytes: a configuration file must be at most 64 MiB");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Scenario LoadScenarioString(const std::string& yaml, const std::string& source_name,
                            std::vector<std::string>* warnings) {
  detail::SourceMap src;
  src.file = source_name;
  Scenario s = ParseAndValidate(detail::ParseYaml(yaml, src), src);
  if (warnings) *warnings = src.warnings;
  return s;
}

Scenario LoadScenarioFile(const std::string& path, std::vector<std::string>* warnings) {
  return LoadScenarioString(ReadFile(path), path, warnings);
}

ScenarioCheck CheckScenarioString(const std::string& yaml, const std::string& source_name) {
  ScenarioCheck out;
  detail::SourceMap src;
  src.file = source_name;
  src.unknown_keys = &out.problems;
  try {
    const Scenario s = Parse(detail::ParseYaml(yaml, src), src);
    check::Collector collect;
    s.Validate();
    for (const ValidationError& e : collect.errors()) {
      try {
        src.Fail(e);
      } catch (const ConfigError& c) {
        out.problems.push_back(c.what());
      }
    }
  } catch (const ConfigError& e) {
    // A structural problem (a missing key, a wrong type): the rules after it cannot be
    // checked, so it is the last one listed.
    out.problems.push_back(e.what());
  }
  out.warnings = src.warnings;
  return out;
}

ScenarioCheck CheckScenarioFile(const std::string& path) {
  try {
    return CheckScenarioString(ReadFile(path), path);
  } catch (const ConfigError& e) {
    return ScenarioCheck{{e.what()}, {}};
  }
}

// Shared with optimizer_yaml.cpp.
std::string ReadConfigFile(const std::string& path) { return ReadFile(path); }

}  // namespace apiary
