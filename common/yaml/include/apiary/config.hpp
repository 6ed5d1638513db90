// Loading scenarios and optimiser presets from YAML.
//
// Keys are required unless docs/configuration.md gives them a default; an unknown
// key (reported first, with the nearest known key), a missing key, a wrong type or a value that
// breaks a rule throws ConfigError whose message names the file, the line, the field, the value and
// the rule:
//   config/scenarios/x.yaml:12: cptd.segments = 0: must be >= 1
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "apiary/optimizer.hpp"
#include "apiary/scenario.hpp"

namespace apiary {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `warnings`, when given, receives "file:line: ..." for values that are valid but look like
// a unit mix-up (radians in a _deg key, km/h in m/s).
Scenario LoadScenarioFile(const std::string& path, std::vector<std::string>* warnings = nullptr);
Scenario LoadScenarioString(const std::string& yaml, const std::string& source_name,
                            std::vector<std::string>* warnings = nullptr);

// Every problem of a scenario file that can be found at once (apiary validate): all unknown
// keys (with the nearest known key), then either the first structural problem (a missing
// key, a wrong type: the rules cannot be checked past it) or every broken rule; and the
// warnings. `problems` empty: the file loads.
struct ScenarioCheck {
  std::vector<std::string> problems;
  std::vector<std::string> warnings;
};
ScenarioCheck CheckScenarioFile(const std::string& path);
ScenarioCheck CheckScenarioString(const std::string& yaml, const std::string& source_name);

// A preset: settings for every optimiser and a default budget.
struct OptimizerPreset {
  OptimizerSettings settings;
  std::optional<long long> cycles;       // budget.cycles
  std::optional<long long> evaluations;  // budget.evaluations
  std::string default_optimizer;         // optimizer
};

OptimizerPreset LoadOptimizerPresetFile(const std::string& path);
OptimizerPreset LoadOptimizerPresetString(const std::string& yaml, const std::string& source_name);

}  // namespace apiary
