// A strict reader over one YAML mapping: typed access by key, the line of every value,
// and an error for any key that was never read.
#pragma once

#include <array>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "apiary/check.hpp"
#include "apiary/config.hpp"

namespace apiary::detail {

// Where the values were read from: file name and a field-path -> line map, so that a
// rule checked later (Scenario::Validate) can still point at its line.
struct SourceMap {
  std::string file;
  std::map<std::string, int> lines;
  std::map<std::string, std::string> texts;  // field -> the value as written in the file
  // "file:line: text" of values that are valid but look wrong (a unit mix-up); the loader
  // hands them to the caller.
  std::vector<std::string> warnings;
  // When set (apiary validate), unknown keys are listed here instead of thrown at once.
  std::vector<std::string>* unknown_keys = nullptr;
  void Warn(int line, const std::string& message);
  int LineOf(const std::string& field) const;
  [[noreturn]] void Fail(int line, const std::string& message) const;
  // A rule broken in the core, at the field's line, with the value as the user wrote it.
  [[noreturn]] void Fail(const ValidationError& e) const;
};

class YamlReader {
 public:
  YamlReader(YAML::Node node, std::string path, SourceMap* source);

  bool Has(const std::string& key) const;
  // Fails (or lists, see SourceMap::unknown_keys) every key of this mapping that is not in
  // `known`, naming the nearest known key. Called first, so that a typo is reported as a
  // typo, not as the key it should have been being missing.
  void Known(std::initializer_list<const char*> known);
  // Optional keys: the default when the key is absent.
  double Real(const std::string& key, double fallback);
  int Int32(const std::string& key, int fallback);
  std::string Str(const std::string& key, const std::string& fallback);
  std::vector<double> Reals(const std::string& key, std::size_t n, std::vector<double> fallback);
  // An optional mapping: an empty one when absent (its keys then take their defaults).
  YamlReader MapOr(const std::string& key);
  double Real(const std::string& key);
  long long Int(const std::string& key);
  // An integer that fits an int (the core checks its range).
  int Int32(const std::string& key);
  bool Bool(const std::string& key);
  std::string Str(const std::string& key);
  std::optional<std::string> OptionalStr(const std::string& key);
  std::vector<double> Reals(const std::string& key, std::size_t n);
  // Three-part access for lists of lists: the raw node of a key, then typed reads of
  // its elements with their own field names (relative to this mapping).
  YAML::Node Node(const std::string& key) { return Get(key); }
  std::vector<double> RealsAt(const YAML::Node& n, const std::string& rel_field, std::size_t count);
  YamlReader Map(const std::string& key);
  std::vector<YamlReader> SeqOfMaps(const std::string& key);
  // Throws for any key of this mapping that was not read.
  void Finish() const;

  const std::string& path() const { return path_; }
  std::string Field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  int line() const;
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;

 private:
  YAML::Node Get(const std::string& key);
  double ToReal(const YAML::Node& n, const std::string& field) const;

  YAML::Node node_;
  std::string path_;
  SourceMap* source_;
  std::vector<std::string> used_;
};

YAML::Node ParseYaml(const std::string& text, const SourceMap& source);

}  // namespace apiary::detail
