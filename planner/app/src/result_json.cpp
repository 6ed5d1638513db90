#include "apiary/app/result_json.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include "apiary/app/finish_plan.hpp"
#include "apiary/check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace apiary::app {

using nlohmann::json;

json ObjectiveToJson(const Objective& o) {
  return json{{"J", o.J},
              {"J1", o.J1},
              {"J2", o.J2},
              {"J3", o.J3},
              {"T", o.T},
              {"in_model", o.in_model},
              {"time_in_model_s", o.time_in_model_s},
              {"formation_error_m", o.formation_error_m},
              {"feasible", o.feasible()}};
}

json TraceToJson(const std::vector<TracePoint>& trace) {
  json cycles = json::array(), evals = json::array(), J = json::array(), J1 = json::array(),
       J2 = json::array(), J3 = json::array(), T = json::array();
  for (const auto& p : trace) {
    cycles.push_back(p.cycle);
    evals.push_back(p.evaluations);
    J.push_back(p.best.J);
    J1.push_back(p.best.J1);
    J2.push_back(p.best.J2);
    J3.push_back(p.best.J3);
    T.push_back(p.best.T);
  }
  return json{
      {"cycle", cycles}, {"evaluations", evals}, {"J", J}, {"J1", J1}, {"J2", J2}, {"J3", J3},
      {"T", T}};
}

json PlanToJson(const FormationProblem& problem, const RunResult& run, const PlanMetadata& meta,
                const FinishedPlan* finished) {
  const Scenario& sc = problem.scenario();
  const Eigen::VectorXd& best_x = finished ? finished->x : run.best_x;
  const ControlPlan plan = problem.Decode(best_x);
  const int steps = ReferenceSteps(sc, plan.dt_p_s);
  const Trajectory traj = problem.Simulate(best_x, steps);
  const double h = plan.dt_p_s / steps;
  const std::size_t every =
      meta.trajectory_step_s > 0
          ? static_cast<std::size_t>(std::max(1.0, std::round(meta.trajectory_step_s / h)))
          : 1;
  json controls = json::array();
  for (int i = 0; i < sc.num_uavs(); ++i) {
    json segs = json::array();
    for (int p = 0; p < sc.cptd.segments; ++p) {
      const Control& c = plan.controls[i][p];
      segs.push_back({{"start_s", p * plan.dt_p_s},
                      {"duration_s", plan.dt_p_s},
                      {"thrust_n", c.thrust_n},
                      {"load_factor", c.load_factor},
                      {"roll_rad", c.roll_rad}});
    }
    controls.push_back({{"uav", sc.uavs[i].id}, {"segments", segs}});
  }
  json trajectories = json::array();
  for (int i = 0; i < sc.num_uavs(); ++i) {
    json t = json::array(), x = json::array(), y = json::array(), z = json::array(),
         v = json::array(), g = json::array(), c = json::array();
    const auto& states = traj.states[i];
    for (std::size_t k = 0; k < states.size(); ++k) {
      if (k % every != 0 && k + 1 != states.size()) continue;
      const UavState& s = states[k];
      t.push_back(traj.time_s[k]);
      x.push_back(s.x);
      y.push_back(s.y);
      z.push_back(s.z);
      v.push_back(s.v);
      g.push_back(s.gamma);
      c.push_back(s.chi);
    }
    trajectories.push_back({{"uav", sc.uavs[i].id},
                            {"t_s", t},
                            {"x_m", x},
                            {"y_m", y},
                            {"z_m", z},
                            {"v_mps", v},
                            {"gamma_rad", g},
                            {"chi_rad", c}});
  }
  json targets = json::array();
  for (const auto& u : sc.uavs)
    targets.push_back({u.target_offset_m[0], u.target_offset_m[1], u.target_offset_m[2]});
  json uav_ids = json::array();
  for (const auto& u : sc.uavs) uav_ids.push_back(u.id);
  std::vector<double> dv(best_x.data(), best_x.data() + best_x.size());
  json doc{
      {"format", "apiary.plan/1"},
      {"scenario", sc.name},
      {"scenario_file", meta.scenario_file},
      {"uavs", uav_ids},
      {"centre_uav", sc.uavs[sc.centre_index].id},
      {"scenario_digest", ScenarioDigest(sc)},
      {"d_safe_m", sc.d_safe_m},
      {"d_comm_m", sc.d_comm_m},
      {"formation_tolerance_m", sc.formation_tolerance_m},
      {"target_offsets_m", targets},
      {"status", finished ? (finished->certificate.passed() ? "certified" : "not_certified")
                          : "not_certified"},
      {"optimizer", run.optimizer},
      {"seed", run.seed},
      {"budget",
       {{"kind", meta.budget.kind == Budget::Kind::kCycles ? "cycles" : "evaluations"},
        {"amount", meta.budget.amount}}},
      {"decision_vector", dv},
      {"objective", ObjectiveToJson(finished ? finished->certificate.objective : run.best)},
      {"dt_p_s", plan.dt_p_s},
      {"controls", controls},
      {"trajectory_grid_step_s", h},
      {"trajectory_step_s", h * static_cast<double>(every)},
      {"trajectories", trajectories},
      {"min_pair_distance_m", traj.min_pair_distance_m},
      {"max_pair_distance_m", traj.max_pair_distance_m},
      {"convergence", TraceToJson(run.trace)},
      {"evaluations", run.evaluations},
      {"cycles", run.cycles},
      {"wall_s", run.wall_s},
      {"threads", meta.threads},
  };
  if (finished) {
    doc["search_objective"] = ObjectiveToJson(finished->search);
    doc["construction"] =
        finished->construct ? ConstructToJson(*finished->construct) : json(nullptr);
    doc["refinement"] = finished->refine ? RefineToJson(*finished->refine) : json(nullptr);
    doc["certificate"] = CertificateToJson(sc, finished->certificate);
  }
  json runj{{"version", APIARY_VERSION},
            {"optimizer", meta.optimizer.empty() ? run.optimizer : meta.optimizer},
            {"preset", meta.preset.empty() ? "built-in" : meta.preset},
            {"seed", meta.seed ? json(*meta.seed) : json(run.seed)},
            {"construct", meta.construct.empty() ? json(nullptr) : json(meta.construct)}};
  if (const PipelineResult* pr = meta.pipeline) {
    json starts = json::array();
    for (std::size_t k = 0; k < pr->start_T_s.size(); ++k) {
      starts.push_back({{"index", k + 1},
                        {"constructed", static_cast<bool>(pr->start_constructed[k])},
                        {"certified_T_s", pr->start_T_s[k]},
                        {"passed", static_cast<bool>(pr->start_passed[k])}});
    }
    runj["starts"] = starts;
    runj["chosen_start"] = pr->chosen + 1;
    runj["searched_starts"] = pr->starts_run;
    runj["constructed_starts"] = pr->constructed;
    runj["second_try"] = pr->fell_back;
  }
  doc["run"] = runj;
  return doc;
}

std::string ScenarioDigest(const Scenario& s) {
  // FNV-1a 64 over the values in a fixed order, each in round-trip precision.
  std::string text;
  auto add = [&](double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.17g;", v);
    text += b;
  };
  const Airframe& a = s.airframe;
  for (double v :
       {a.gravity_mps2, a.air_density_kgpm3, a.wing_area_m2, a.drag_coefficient, a.weight_n})
    add(v);
  for (const Control& c : {s.bounds.lower, s.bounds.upper}) {
    add(c.thrust_n);
    add(c.load_factor);
    add(c.roll_rad);
  }
  for (double v : {s.d_safe_m, s.d_comm_m, s.formation_tolerance_m, s.velocity_tolerance_mps})
    add(v);
  add(s.terminal_velocity == TerminalVelocity::kMatch ? 1 : 0);
  add(s.centre_index);
  for (const UavSpec& u : s.uavs) {
    add(u.id);
    for (double v :
         {u.initial.x, u.initial.y, u.initial.z, u.initial.v, u.initial.gamma, u.initial.chi,
          u.target_offset_m[0], u.target_offset_m[1], u.target_offset_m[2]})
      add(v);
  }
  add(s.cptd.segments);
  for (double v : {s.cptd.dt_min_s, s.cptd.dt_max_s, s.cptd.max_step_s, s.cptd.reference_step_s})
    add(v);
  add(s.cptd.substeps);
  const auto& o = s.objective;
  for (double v : {o.sigma1, o.sigma2, o.sigma3, o.length_unit_m, o.velocity_weight_s,
                   o.limits.v_min_mps, o.limits.gamma_max_rad, o.nonphysical_penalty})
    add(v);
  add(o.nonphysical_mode == NonphysicalMode::kGraded ? 1 : 0);
  std::uint64_t hsh = 1469598103934665603ULL;
  for (unsigned char ch : text) {
    hsh ^= ch;
    hsh *= 1099511628211ULL;
  }
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(hsh));
  return b;
}

Eigen::VectorXd DecisionVectorFromJson(const json& doc, const Problem& problem,
                                       const std::string& source) {
  auto fail = [&](const std::string& msg) { throw std::runtime_error(source + ": " + msg); };
  if (!doc.is_object() || !doc.contains("decision_vector")) {
    fail("decision_vector is missing: the file must be a JSON object holding it");
  }
  const json& v = doc.at("decision_vector");
  if (!v.is_array()) fail("decision_vector must be an array of numbers");
  const int D = problem.dimension();
  if (static_cast<int>(v.size()) != D) {
    fail("decision_vector has " + std::to_string(v.size()) + " values: scenario '" +
         problem.name() + "' needs " + std::to_string(D) + " (3 * N * n_p + 1)");
  }
  Eigen::VectorXd x(D);
  for (int j = 0; j < D; ++j) {
    const std::string at = "decision_vector[" + std::to_string(j) + "]";
    if (!v[j].is_number()) fail(at + " = " + Abbreviate(v[j].dump()) + ": must be a number");
    x[j] = v[j].get<double>();
    if (!std::isfinite(x[j])) {
      fail(at + " = " +
           (std::isnan(x[j]) ? "nan"
            : x[j] > 0       ? "inf"
                             : "-inf") +
           ": must be finite");
    }
    if (x[j] < problem.lower()[j] || x[j] > problem.upper()[j]) {
      fail(at + " = " + v[j].dump() + ": must lie in [" + json(problem.lower()[j]).dump() + ", " +
           json(problem.upper()[j]).dump() + "]");
    }
  }
  return x;
}

namespace {

// A parse error's message without the literal it quotes (a 1 MB number stays out of it).
std::string ShortParseMessage(const json::exception& e) {
  std::string m = e.what();
  if (const auto p = m.find("] "); p != std::string::npos) m = m.substr(p + 2);
  const auto open = m.find('\'');
  const auto close = m.rfind('\'');
  if (open != std::string::npos && close > open + 40) {
    m = m.substr(0, open + 33) + "...'" + m.substr(close + 1);
  }
  return m;
}

}  // namespace

json ParsePlanJson(const std::string& text, const std::string& source) {
  // Duplicate keys are refused (which one would win is the parser's choice, and a plan
  // edited by hand must not be read differently from how it reads), and so is nesting
  // deeper than any plan file has.
  constexpr int kMaxDepth = 64;
  std::vector<std::vector<std::string>> keys;
  std::string problem;
  auto callback = [&](int depth, json::parse_event_t event, json& parsed) {
    if (!problem.empty()) return false;
    if (depth > kMaxDepth) {
      problem = "nested deeper than " + std::to_string(kMaxDepth) + " levels: not a plan file";
      return false;
    }
    switch (event) {
      case json::parse_event_t::object_start:
        keys.emplace_back();
        break;
      case json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case json::parse_event_t::key: {
        const std::string k = parsed.get<std::string>();
        if (!keys.empty()) {
          auto& seen = keys.back();
          if (std::find(seen.begin(), seen.end(), k) != seen.end()) {
            problem = "key '" + (k.size() > 64 ? k.substr(0, 64) + "..." : k) +
                      "' appears twice in one object: each key must appear once";
            return false;
          }
          seen.push_back(k);
        }
        break;
      }
      default:
        break;
    }
    return true;
  };
  json doc;
  try {
    doc = json::parse(text, callback);
  } catch (const json::exception& e) {
    // parse_error for syntax, out_of_range for a number that overflows a double.
    if (!problem.empty()) throw std::runtime_error(source + ": " + problem);
    throw std::runtime_error(source + ": not valid JSON: " + ShortParseMessage(e));
  }
  if (!problem.empty()) throw std::runtime_error(source + ": " + problem);
  return doc;
}

Eigen::VectorXd ParseDecisionVector(const std::string& text, const std::string& source,
                                    const Problem& problem) {
  return DecisionVectorFromJson(ParsePlanJson(text, source), problem, source);
}

std::string ReadTextFile(const std::string& path) {
  // Only a regular file: a FIFO or a device would block or never end.
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) throw std::runtime_error(path + ": cannot open the file");
  if (!S_ISREG(st.st_mode)) {
    throw std::runtime_error(path +
                             ": is not a regular file (a directory, device, pipe or "
                             "socket): refused");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<long long>(in.tellg());
  constexpr long long kMaxBytes = 1LL << 30;
  if (size < 0) throw std::runtime_error(path + ": cannot read the file");
  if (size > kMaxBytes) {
    throw std::runtime_error(path + ": " + std::to_string(size) +
                             " bytes: a plan file must be at most 1 GiB");
  }
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), size)) throw std::runtime_error(path + ": cannot read the file");
  return text;
}

Eigen::VectorXd ReadDecisionVector(const std::string& path, const Problem& problem) {
  return ParseDecisionVector(ReadTextFile(path), path, problem);
}

void CheckOutputPath(const std::string& path, const std::vector<std::string>& inputs) {
  auto fail = [&](const std::string& rule) {
    throw std::runtime_error("--output = '" + path + "': " + rule);
  };
  if (path.empty()) fail("must name a file");
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail("is a directory: must name a file");
    if (S_ISLNK(st.st_mode)) fail("is a symbolic link: name the file itself");
    if (!S_ISREG(st.st_mode)) fail("is not a regular file (a device, pipe or socket): refused");
    for (const std::string& in : inputs) {
      struct stat si {};
      if (stat(in.c_str(), &si) == 0 && si.st_dev == st.st_dev && si.st_ino == st.st_ino) {
        fail("is the input file '" + in + "': would overwrite it");
      }
    }
  }
  const auto slash = path.find_last_of('/');
  const std::string dir =
      slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  struct stat sd {};
  if (stat(dir.c_str(), &sd) != 0 || !S_ISDIR(sd.st_mode)) {
    fail("its directory '" + dir + "' does not exist");
  }
  if (access(dir.c_str(), W_OK) != 0) fail("its directory '" + dir + "' is not writable");
}

void WriteJsonFile(const std::string& path, const json& doc) {
  CheckOutputPath(path);
  // A fresh temporary beside the target, then a rename: a failed write never leaves half a
  // file, and the temporary is removed on every failure.
  std::string tmpl = path + ".XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) throw std::runtime_error("--output = '" + path + "': cannot create a file beside it");
  const std::string tmp(name.data());
  const std::string text = doc.dump(1) + "\n";
  bool ok = true;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t n = write(fd, text.data() + done, text.size() - done);
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = fchmod(fd, 0644) == 0 && ok;
  ok = close(fd) == 0 && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("--output = '" + path + "': write failed");
  }
}

}  // namespace apiary::app
