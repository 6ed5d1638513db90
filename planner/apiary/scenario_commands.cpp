// `apiary validate` and `apiary init`: scenario files a person can write.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "apiary/app/result_json.hpp"
#include "apiary/config.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

// The template `apiary init` writes: the paper's V5, required keys only, the optional keys
// commented out with their defaults. Loaded by a test (tests/scenario_files.sh) both as it is
// and with every optional key uncommented.
constexpr const char* kTemplate =
    R"(# An Apiary scenario (docs/configuration.md). Units are in the key names: m, s, deg, N.
# Keys marked "optional" may be left out; the value shown is the default.
name: my_formation
description: "5 UAVs from a loose column into a V at one altitude"   # optional
constraints:
  d_safe_m: 5000           # no two UAVs closer than this, at any time
  d_comm_m: 45000          # no two UAVs further apart than this, at any time
  # formation_tolerance_m: 1   # optional: the certificate's tolerance on each UAV's place
centre_uav: 3              # the id of the UAV the target offsets are relative to
uavs:                      # the start: position, speed, heading (deg, 90 = +y)
  - {id: 1, position_m: [-17000, -40000, -4000], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [-15000, -20000, -2000], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [0, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [15000, -20000, 2000], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [15000, -40000, 4000], speed_mps: 200, heading_deg: 90}
  # each UAV may also give flight_path_deg (optional, default 0: level)
target:
  offsets_m:               # one per UAV, in the order of uavs, relative to centre_uav
    - [-20000, 20000, 0]
    - [-10000, 10000, 0]
    - [0, 0, 0]
    - [-10000, -10000, 0]
    - [-20000, -20000, 0]
  # velocity: free             # optional: free, or match (every UAV ends with the centre's velocity)
  # velocity_tolerance_mps: 1  # optional: with match, the certificate's tolerance
# Everything below is optional; the values shown are the defaults (the paper's).
# airframe:
#   gravity_mps2: 9.81
#   air_density_kgpm3: 1.29
#   wing_area_m2: 21.5
#   drag_coefficient: 0.08
#   weight_n: 5000
# control_bounds:
#   thrust_n: [1, 200000]
#   load_factor: [-10, 20]
#   roll_deg: [-90, 90]
# cptd:
#   segments: 5              # n_p, piecewise-constant control segments per UAV
#   dt_p_s: [1, 100]         # the segment length's range (s): T = segments * dt_p
#   substeps: 20             # the global search's RK4 steps per segment
#   max_step_s: 0.1          # the accurate planning model's largest RK4 step (s)
#   reference_step_s: 0.0125 # the accuracy reference (certificates, the agents' flight)
# objective:
#   sigma1: 1.0e7
#   sigma2: 1.0e7
#   sigma3: 1.0e5
#   length_unit_m: 1000
#   velocity_weight_s: 10
#   model_limits:
#     v_min_mps: 1
#     gamma_max_deg: 85.9437
#   nonphysical:
#     mode: graded
#     penalty: 1.0e15
)";

struct ValidateArgs {
  std::vector<std::string> files;
  bool quiet = false;
};

void RunValidate(const ValidateArgs& a) {
  int bad = 0;
  for (const std::string& f : a.files) {
    const ScenarioCheck c = CheckScenarioFile(f);
    for (const auto& p : c.problems) std::printf("%s\n", p.c_str());
    for (const auto& w : c.warnings) std::printf("%s (warning)\n", w.c_str());
    if (!c.problems.empty()) {
      ++bad;
      std::printf("%s: INVALID: %zu problem%s\n", f.c_str(), c.problems.size(),
                  c.problems.size() == 1 ? "" : "s");
    } else if (!a.quiet) {
      const Scenario s = LoadScenarioFile(f);
      std::printf("%s: valid: scenario '%s', %d UAVs, %d segments, D = %d%s\n", f.c_str(),
                  s.name.c_str(), s.num_uavs(), s.cptd.segments, s.dimension(),
                  c.warnings.empty() ? "" : ", with warnings");
    }
  }
  std::fflush(stdout);
  if (bad > 0) {
    throw std::runtime_error(std::to_string(bad) + " of " + std::to_string(a.files.size()) +
                             " scenario file" + (a.files.size() == 1 ? "" : "s") +
                             " INVALID (listed above)");
  }
}

struct InitArgs {
  std::string output;
  bool force = false;
};

void RunInit(const InitArgs& a) {
  if (a.output == "-") {
    std::printf("%s", kTemplate);
    return;
  }
  struct stat st {};
  if (!a.force && lstat(a.output.c_str(), &st) == 0) {
    throw std::runtime_error("--output = '" + a.output +
                             "': exists: refused (give --force to replace a regular file)");
  }
  app::CheckOutputPath(a.output);
  const std::string tmp = a.output + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << kTemplate;
    if (!out) throw std::runtime_error("--output = '" + a.output + "': cannot write");
  }
  if (std::rename(tmp.c_str(), a.output.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error("--output = '" + a.output + "': cannot write");
  }
  std::printf(
      "wrote %s: a commented scenario (the paper's V5); check it with `apiary validate "
      "%s`\n",
      a.output.c_str(), a.output.c_str());
}

}  // namespace

void AddValidateCommand(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  auto* cmd = app.add_subcommand(
      "validate",
      "Check scenario files without planning: every problem listed (unknown keys with the "
      "nearest known key, broken rules, values that look like the wrong unit); exit 1 if any "
      "file is invalid");
  cmd->add_option("files", args->files, "Scenario YAML files")->required();
  cmd->add_flag("--quiet,-q", args->quiet, "Print only problems and warnings");
  cmd->callback([args] { RunValidate(*args); });
}

void AddInitCommand(CLI::App& app) {
  auto args = std::make_shared<InitArgs>();
  auto* cmd = app.add_subcommand(
      "init", "Write a commented scenario template (the paper's V5, optional keys commented out)");
  cmd->add_option("output", args->output, "The file to write ('-': print it)")->required();
  cmd->add_flag("--force", args->force, "Replace an existing file");
  cmd->callback([args] { RunInit(*args); });
}

}  // namespace apiary::cli
