// Loading scenarios and optimiser presets from YAML.
//
// Every key is required unless documented as optional (docs/configuration.md); an unknown
// key, a missing key, a wrong type or a value that breaks a rule throws ConfigError whose
// message names the file, the line, the field, the value and the rule:
//   config/scenarios/x.yaml:12: cptd.segments = 0: must be >= 1
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "apiary/optimizer.hpp"
#include "apiary/scenario.hpp"

namespace apiary {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

Scenario LoadScenarioFile(const std::string& path);
Scenario LoadScenarioString(const std::string& yaml, const std::string& source_name);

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
