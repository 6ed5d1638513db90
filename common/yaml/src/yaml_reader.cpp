#include "yaml_reader.hpp"

#include <yaml-cpp/depthguard.h>
#include <algorithm>
#include <cmath>

namespace apiary::detail {
namespace {

std::string Abbrev(const std::string& text) { return Abbreviate(text); }

std::string Show(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + Abbrev(n.Scalar()) + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "null";
}

// Levenshtein distance (small strings: keys).
std::size_t Distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

void SourceMap::Warn(int line, const std::string& message) {
  warnings.push_back(file + (line > 0 ? ":" + std::to_string(line) : "") + ": " + message);
}

int SourceMap::LineOf(const std::string& field) const {
  // The field itself, or the nearest enclosing field that was read.
  std::string f = field;
  for (;;) {
    auto it = lines.find(f);
    if (it != lines.end()) return it->second;
    const auto cut = f.find_last_of(".[");
    if (cut == std::string::npos || cut == 0) return 0;
    f = f.substr(0, cut);
  }
}

void SourceMap::Fail(int line, const std::string& message) const {
  throw ConfigError(file + (line > 0 ? ":" + std::to_string(line) : "") + ": " + message);
}

void SourceMap::Fail(const ValidationError& e) const {
  auto it = texts.find(e.field());
  if (it == texts.end() || e.value().empty()) Fail(LineOf(e.field()), e.what());
  Fail(LineOf(e.field()), e.field() + " = " + Abbrev(it->second) + ": " + e.rule());
}

YAML::Node ParseYaml(const std::string& text, const SourceMap& source) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) source.Fail(1, "the document must be a mapping of keys to values");
    return root;
  } catch (const YAML::DeepRecursion& e) {
    source.Fail(e.mark.line >= 0 ? e.mark.line + 1 : 0,
                "not valid YAML: nested " + std::to_string(e.depth()) +
                    " levels deep: a scenario or preset needs a few levels, and the parser stops "
                    "at that depth");
  } catch (const YAML::Exception& e) {
    source.Fail(e.mark.line >= 0 ? e.mark.line + 1 : 0, "not valid YAML: " + e.msg);
  }
}

YamlReader::YamlReader(YAML::Node node, std::string path, SourceMap* source)
    : node_(std::move(node)), path_(std::move(path)), source_(source) {
  source_->lines.emplace(path_, line());
}

int YamlReader::line() const { return node_.Mark().line >= 0 ? node_.Mark().line + 1 : 0; }

void YamlReader::Fail(const std::string& key, const std::string& message) const {
  const std::string field = Field(key);
  source_->Fail(source_->LineOf(field), field + " " + message);
}

bool YamlReader::Has(const std::string& key) const { return static_cast<bool>(node_[key]); }

void YamlReader::Known(std::initializer_list<const char*> known) {
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : "";
    bool ok = false;
    for (const char* k : known) ok = ok || key == k;
    if (ok) continue;
    std::string nearest;
    std::size_t best = 1000;
    std::string all;
    for (const char* k : known) {
      all += std::string(all.empty() ? "" : ", ") + k;
      const std::size_t d = Distance(key, k);
      if (d < best) {
        best = d;
        nearest = k;
      }
    }
    const bool close = best <= std::max<std::size_t>(2, key.size() / 3);
    const std::string msg =
        Field(Abbrev(key)) + " is not a known key" + (path_.empty() ? "" : " of " + path_) + ": " +
        (close ? "did you mean " + Field(nearest) + "?" : "the keys are " + all) +
        " (docs/configuration.md)";
    const int at = it->first.Mark().line + 1;
    if (source_->unknown_keys) {
      source_->unknown_keys->push_back(source_->file + ":" + std::to_string(at) + ": " + msg);
      used_.push_back(key);  // listed once, not again by Finish
    } else {
      source_->Fail(at, msg);
    }
  }
}

double YamlReader::Real(const std::string& key, double fallback) {
  if (Has(key)) return Real(key);
  used_.push_back(key);
  return fallback;
}

int YamlReader::Int32(const std::string& key, int fallback) {
  if (Has(key)) return Int32(key);
  used_.push_back(key);
  return fallback;
}

std::string YamlReader::Str(const std::string& key, const std::string& fallback) {
  if (Has(key)) return Str(key);
  used_.push_back(key);
  return fallback;
}

std::vector<double> YamlReader::Reals(const std::string& key, std::size_t n,
                                      std::vector<double> fallback) {
  if (Has(key)) return Reals(key, n);
  used_.push_back(key);
  return fallback;
}

YamlReader YamlReader::MapOr(const std::string& key) {
  if (Has(key)) return Map(key);
  used_.push_back(key);
  return YamlReader(YAML::Node(YAML::NodeType::Map), Field(key), source_);
}

YAML::Node YamlReader::Get(const std::string& key) {
  used_.push_back(key);
  YAML::Node n = node_[key];
  if (!n) {
    source_->Fail(
        line(), Field(key) + " is missing: it is required" + (path_.empty() ? "" : " in " + path_));
  }
  source_->lines[Field(key)] = n.Mark().line + 1;
  return n;
}

double YamlReader::ToReal(const YAML::Node& n, const std::string& field) const {
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) {
    source_->Fail(n.Mark().line + 1, field + " = " + Show(n) + ": must be a number");
  }
  if (!std::isfinite(v))
    source_->Fail(n.Mark().line + 1, field + " = " + Show(n) + ": must be finite");
  source_->texts[field] = n.Scalar();
  return v;
}

double YamlReader::Real(const std::string& key) { return ToReal(Get(key), Field(key)); }

long long YamlReader::Int(const std::string& key) {
  YAML::Node n = Get(key);
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
    source_->Fail(n.Mark().line + 1, Field(key) + " = " + Show(n) + ": must be an integer");
  }
  source_->texts[Field(key)] = n.Scalar();
  return v;
}

int YamlReader::Int32(const std::string& key) {
  const long long v = Int(key);
  if (v < -2147483647LL - 1 || v > 2147483647LL) {
    Fail(key, "= " + std::to_string(v) + ": must be an integer in [-2147483648, 2147483647]");
  }
  return static_cast<int>(v);
}

bool YamlReader::Bool(const std::string& key) {
  YAML::Node n = Get(key);
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
    source_->Fail(n.Mark().line + 1, Field(key) + " = " + Show(n) + ": must be true or false");
  }
  return v;
}

std::string YamlReader::Str(const std::string& key) {
  YAML::Node n = Get(key);
  if (!n.IsScalar())
    source_->Fail(n.Mark().line + 1, Field(key) + " = " + Show(n) + ": must be a string");
  return n.Scalar();
}

std::optional<std::string> YamlReader::OptionalStr(const std::string& key) {
  if (!Has(key)) {
    used_.push_back(key);
    return std::nullopt;
  }
  return Str(key);
}

std::vector<double> YamlReader::Reals(const std::string& key, std::size_t count) {
  return RealsAt(Get(key), key, count);
}

std::vector<double> YamlReader::RealsAt(const YAML::Node& n, const std::string& key,
                                        std::size_t count) {
  source_->lines[Field(key)] = n.Mark().line + 1;
  if (!n.IsSequence() || n.size() != count) {
    source_->Fail(n.Mark().line + 1, Field(key) + " = " + Show(n) + ": must be a list of " +
                                         std::to_string(count) + " numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(ToReal(n[i], Field(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

YamlReader YamlReader::Map(const std::string& key) {
  YAML::Node n = Get(key);
  if (!n.IsMap())
    source_->Fail(n.Mark().line + 1, Field(key) + " = " + Show(n) + ": must be a mapping");
  return YamlReader(n, Field(key), source_);
}

std::vector<YamlReader> YamlReader::SeqOfMaps(const std::string& key) {
  YAML::Node n = Get(key);
  if (!n.IsSequence())
    source_->Fail(n.Mark().line + 1, Field(key) + " = " + Show(n) + ": must be a list");
  std::vector<YamlReader> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string f = Field(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap())
      source_->Fail(n[i].Mark().line + 1, f + " = " + Show(n[i]) + ": must be a mapping");
    out.emplace_back(n[i], f, source_);
  }
  return out;
}

void YamlReader::Finish() const {
  std::map<std::string, int> seen;  // key -> line
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = Abbrev(it->first.Scalar());
    const int line = it->first.Mark().line + 1;
    if (auto [at, fresh] = seen.emplace(key, line); !fresh) {
      source_->Fail(line, Field(key) + " is given twice (first on line " +
                              std::to_string(at->second) + "): each key at most once");
    }
    if (std::find(used_.begin(), used_.end(), key) == used_.end()) {
      source_->Fail(it->first.Mark().line + 1, Field(key) + " is not a known key" +
                                                   (path_.empty() ? "" : " of " + path_) +
                                                   " (see docs/configuration.md)");
    }
  }
}

}  // namespace apiary::detail
