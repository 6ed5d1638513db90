// Validation with one message format: "field = value: rule".
//
// Every rule on a value lives in the core (Scenario::Validate, ValidateSettings); loaders add
// only where the value came from ("file:line: "), and may show the value as the user wrote
// it. Each check derives its rule text from its own arguments (as Ceres' OPTION_GE does), so
// the words cannot drift from the test: check::Ge("x", v, 2) fails with "x = 1: must be >= 2".
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace apiary {

// The shortest text that reads back as the same double ("0.1", "1e-320", "200000").
std::string FormatNumber(double v);

// A rule broken by a value. `field` is the dotted path of the value ("uavs[2].speed_mps"),
// so that a loader can point at its line in the file.
class ValidationError : public std::invalid_argument {
 public:
  // "field = value: rule"
  ValidationError(std::string field, std::string value, std::string rule);
  // "field: rule", for a rule on a whole (a list's length, a missing part)
  ValidationError(std::string field, std::string rule);
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }  // empty for the second form
  const std::string& rule() const { return rule_; }

 private:
  std::string field_, value_, rule_;
};

namespace check {

// While a Collector lives on a thread, the checks on that thread record every broken rule
// instead of throwing at the first (`apiary validate` lists them all); a rule is then checked
// once per value even when its finiteness failed. Not nestable.
class Collector {
 public:
  Collector();
  ~Collector();
  Collector(const Collector&) = delete;
  Collector& operator=(const Collector&) = delete;
  const std::vector<ValidationError>& errors() const { return errors_; }
  void Add(const ValidationError& e) { errors_.push_back(e); }

 private:
  std::vector<ValidationError> errors_;
};

// Real values: each check first requires a finite value ("must be finite"). A bound may be
// named after the field it comes from: Gt("v", v, 1, "v_min") -> "must be > v_min = 1".
void Finite(const std::string& field, double v);
void Gt(const std::string& field, double v, double lo, const std::string& lo_name = "");
void Ge(const std::string& field, double v, double lo, const std::string& lo_name = "");
void Lt(const std::string& field, double v, double hi, const std::string& hi_name = "");
void Le(const std::string& field, double v, double hi, const std::string& hi_name = "");
void InClosed(const std::string& field, double v, double lo, double hi);     // [lo, hi]
void InLeftOpen(const std::string& field, double v, double lo, double hi);   // (lo, hi]
void InRightOpen(const std::string& field, double v, double lo, double hi);  // [lo, hi)

// Integer values.
void IntIn(const std::string& field, long long v, long long lo, long long hi);  // [lo, hi]
void IntGe(const std::string& field, long long v, long long lo);

// A rule in its own words, for what the checks above cannot say.
void That(bool ok, const std::string& field, const std::string& value, const std::string& rule);

}  // namespace check

// A value as given, cut to a few dozen characters for an error message: an error names
// the value, it does not echo a megabyte of it.
inline std::string Abbreviate(const std::string& text) {
  constexpr std::size_t kMax = 40;
  if (text.size() <= kMax) return text;
  return text.substr(0, kMax) + "... (" + std::to_string(text.size()) + " characters)";
}

// What a process says when an allocation fails outside any check (its main catches
// std::bad_alloc): what is large, and what to reduce.
inline const char* kOutOfMemory =
    "out of memory: this run needs more memory than the process could get. The large "
    "allocations are the optimiser's candidate batch (population x (3 N n_p + 1) values), "
    "CMA-ES's (3 N n_p + 1)^2 covariance, and trajectory samples (segments x RK4 steps); "
    "reduce the population, cptd.segments or the UAV count (docs/configuration.md)";
}  // namespace apiary
