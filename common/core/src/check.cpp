#include "apiary/check.hpp"

#include <charconv>
#include <cmath>

namespace apiary {

std::string FormatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Shortest round-trip digits; fixed notation for everyday magnitudes ("300000", not
  // "3e+05"), scientific beyond them ("1e-320").
  char buf[400];
  const double a = std::abs(v);
  const bool fixed = a == 0 || (a >= 1e-4 && a < 1e15);
  const auto r = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                       : std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

ValidationError::ValidationError(std::string field, std::string value, std::string rule)
    : std::invalid_argument(field + " = " + value + ": " + rule),
      field_(std::move(field)),
      value_(std::move(value)),
      rule_(std::move(rule)) {}

ValidationError::ValidationError(std::string field, std::string rule)
    : std::invalid_argument(field + ": " + rule),
      field_(std::move(field)),
      rule_(std::move(rule)) {}

namespace check {
namespace {

thread_local Collector* g_collector = nullptr;

// Throws, or records while a Collector lives; returns false (the check failed).
bool Raise(const ValidationError& e) {
  if (!g_collector) throw e;
  g_collector->Add(e);
  return false;
}

std::string Bound(double b, const std::string& name) {
  return name.empty() ? FormatNumber(b) : name + " = " + FormatNumber(b);
}
bool Fail(const std::string& field, double v, const std::string& rule) {
  return Raise(ValidationError(field, FormatNumber(v), rule));
}
bool IsFinite(const std::string& field, double v) {
  return std::isfinite(v) || Fail(field, v, "must be finite");
}

}  // namespace

Collector::Collector() { g_collector = this; }
Collector::~Collector() { g_collector = nullptr; }

void Finite(const std::string& field, double v) { IsFinite(field, v); }
void Gt(const std::string& field, double v, double lo, const std::string& lo_name) {
  if (!IsFinite(field, v)) return;
  if (!(v > lo)) Fail(field, v, "must be > " + Bound(lo, lo_name));
}
void Ge(const std::string& field, double v, double lo, const std::string& lo_name) {
  if (!IsFinite(field, v)) return;
  if (!(v >= lo)) Fail(field, v, "must be >= " + Bound(lo, lo_name));
}
void Lt(const std::string& field, double v, double hi, const std::string& hi_name) {
  if (!IsFinite(field, v)) return;
  if (!(v < hi)) Fail(field, v, "must be < " + Bound(hi, hi_name));
}
void Le(const std::string& field, double v, double hi, const std::string& hi_name) {
  if (!IsFinite(field, v)) return;
  if (!(v <= hi)) Fail(field, v, "must be <= " + Bound(hi, hi_name));
}
void InClosed(const std::string& field, double v, double lo, double hi) {
  if (!IsFinite(field, v)) return;
  if (!(v >= lo && v <= hi))
    Fail(field, v, "must lie in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
}
void InLeftOpen(const std::string& field, double v, double lo, double hi) {
  if (!IsFinite(field, v)) return;
  if (!(v > lo && v <= hi))
    Fail(field, v, "must lie in (" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]");
}
void InRightOpen(const std::string& field, double v, double lo, double hi) {
  if (!IsFinite(field, v)) return;
  if (!(v >= lo && v < hi))
    Fail(field, v, "must lie in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + ")");
}

void IntIn(const std::string& field, long long v, long long lo, long long hi) {
  if (v < lo || v > hi) {
    Raise(ValidationError(field, std::to_string(v),
                          "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"));
  }
}
void IntGe(const std::string& field, long long v, long long lo) {
  if (v < lo) Raise(ValidationError(field, std::to_string(v), "must be >= " + std::to_string(lo)));
}

void That(bool ok, const std::string& field, const std::string& value, const std::string& rule) {
  if (!ok) Raise(ValidationError(field, value, rule));
}

}  // namespace check
}  // namespace apiary
