#include "flight.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "apiary/check.hpp"

namespace apiary::agent {

namespace {
// Independent streams per UAV and per use (splitmix64 of the seed, the UAV and the stream).
std::uint64_t StreamSeed(std::uint64_t seed, int uav_id, std::uint64_t stream) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull +
                    static_cast<std::uint64_t>(uav_id) * 0xBF58476D1CE4E5B9ull +
                    stream * 0x94D049BB133111EBull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
}  // namespace

Disturbances Disturbances::Level(const std::string& name) {
  Disturbances d;
  if (name == "none") return d;
  // In the paper's airframe drag is 8.9 times the weight at 200 m/s and thrust reaches 40
  // times it: a drag error of 0.1% is an unmodelled 0.0087 g at 200 m/s, a thrust error of
  // 0.1% up to 0.04 g at full thrust (docs/closed-loop.md).
  if (name == "moderate") {
    d.wind_mps = 5;
    d.wind_towards_deg = 30;
    d.gust_mps = 0.5;
    d.drag_error = 0.001;
    d.thrust_error = -0.001;
    d.location_error_m = 10;
    d.delay_s = 0.2;
    d.drop = 0.05;
    return d;
  }
  if (name == "strong") {
    d.wind_mps = 15;
    d.wind_towards_deg = 30;
    d.gust_mps = 1.5;
    d.drag_error = 0.005;
    d.thrust_error = -0.005;
    d.location_error_m = 50;
    d.delay_s = 1.0;
    d.drop = 0.20;
    return d;
  }
  throw std::invalid_argument("disturbance level = '" + name +
                              "': must be none, moderate or strong");
}

bool Disturbances::any() const {
  return wind_mps != 0 || gust_mps != 0 || drag_error != 0 || thrust_error != 0 ||
         location_error_m != 0 || delay_s != 0 || drop != 0;
}

void Disturbances::Validate() const {
  auto need = [](bool ok, const char* field, double v, const char* rule) {
    if (!ok) {
      throw std::invalid_argument(std::string(field) + " = " + FormatNumber(v) + ": must be " +
                                  rule);
    }
  };
  need(std::isfinite(wind_mps) && wind_mps >= 0 && wind_mps <= 100, "--wind-mps", wind_mps,
       "in [0, 100] m/s");
  need(std::isfinite(wind_towards_deg) && std::abs(wind_towards_deg) <= 360, "--wind-towards-deg",
       wind_towards_deg, "in [-360, 360] deg");
  need(std::isfinite(gust_mps) && gust_mps >= 0 && gust_mps <= 50, "--gust-mps", gust_mps,
       "in [0, 50] m/s");
  need(std::isfinite(gust_tau_s) && gust_tau_s >= 0.1 && gust_tau_s <= 1e4, "--gust-tau-s",
       gust_tau_s, "in [0.1, 10000] s");
  need(std::isfinite(drag_error) && drag_error > -1 && drag_error <= 10, "--drag-error", drag_error,
       "in (-1, 10] (a fraction: 0.1 is 10% more drag)");
  need(std::isfinite(thrust_error) && thrust_error > -1 && thrust_error <= 10, "--thrust-error",
       thrust_error, "in (-1, 10] (a fraction: -0.05 is 5% less thrust)");
  need(std::isfinite(location_error_m) && location_error_m >= 0 && location_error_m <= 1e4,
       "--location-error-m", location_error_m, "in [0, 10000] m");
  need(std::isfinite(delay_s) && delay_s >= 0 && delay_s <= 1e3, "--delay-s", delay_s,
       "in [0, 1000] simulated s");
  need(std::isfinite(drop) && drop >= 0 && drop < 1, "--drop", drop, "in [0, 1) (a probability)");
}

std::string Disturbances::Describe() const {
  if (!any()) return "no disturbances";
  char b[320];
  std::snprintf(b, sizeof b,
                "disturbances: wind %g m/s towards %g deg, gusts %g m/s (tau %g s), drag %+g%%, "
                "thrust %+g%%, location error %g m, delay %g s, drop %g%%, seed %llu",
                wind_mps, wind_towards_deg, gust_mps, gust_tau_s, 100 * drag_error,
                100 * thrust_error, location_error_m, delay_s, 100 * drop,
                static_cast<unsigned long long>(seed));
  return b;
}

TrueConditions MakeTrueConditions(const Disturbances& d, int uav_id) {
  TrueConditions c;
  c.drag_scale = 1 + d.drag_error;
  c.thrust_scale = 1 + d.thrust_error;
  if (d.wind_mps == 0 && d.gust_mps == 0) return c;
  const double dir = d.wind_towards_deg * M_PI / 180;
  const double wx = d.wind_mps * std::cos(dir), wy = d.wind_mps * std::sin(dir);
  struct Gust {
    Rng rng;
    double sigma, tau, gx = 0, gy = 0;
  };
  auto g =
      std::make_shared<Gust>(Gust{Rng(StreamSeed(d.seed, uav_id, 1)), d.gust_mps, d.gust_tau_s});
  if (g->sigma > 0) {  // start in the stationary distribution
    g->gx = g->sigma * g->rng.Normal();
    g->gy = g->sigma * g->rng.Normal();
  }
  c.wind = [wx, wy, g](double, double h) -> std::array<double, 3> {
    if (g->sigma > 0) {
      const double a = std::exp(-h / g->tau), b = g->sigma * std::sqrt(1 - a * a);
      g->gx = a * g->gx + b * g->rng.Normal();
      g->gy = a * g->gy + b * g->rng.Normal();
    }
    return {wx + g->gx, wy + g->gy, 0};
  };
  return c;
}

Sensor::Sensor(const Disturbances& d, int uav_id)
    : rng_(StreamSeed(d.seed, uav_id, 2)),
      sigma_(d.location_error_m),
      drop_(d.drop),
      delay_(d.delay_s) {}

std::optional<UavState> Sensor::Measure(const UavState& truth) {
  if (drop_ > 0 && rng_.Uniform() < drop_) return std::nullopt;
  UavState s = truth;
  if (sigma_ > 0) {
    s.x += sigma_ * rng_.Normal();
    s.y += sigma_ * rng_.Normal();
    s.z += sigma_ * rng_.Normal();
  }
  return s;
}

void StateHistory::Add(double t, const UavState& s) {
  h_.emplace_back(t, s);
  while (h_.size() > 2 && h_.front().first < t - keep_) h_.pop_front();
}

std::optional<UavState> StateHistory::At(double t) const {
  if (h_.empty() || t < h_.front().first - 1e-9 || t > h_.back().first + 1e-9) return std::nullopt;
  auto it =
      std::lower_bound(h_.begin(), h_.end(), t,
                       [](const std::pair<double, UavState>& a, double v) { return a.first < v; });
  if (it == h_.end()) return h_.back().second;
  if (it == h_.begin() || it->first == t) return it->second;
  const auto& [t1, b] = *it;
  const auto& [t0, a] = *(it - 1);
  const double f = (t - t0) / (t1 - t0);
  auto mix = [f](double p, double q) { return p + f * (q - p); };
  return UavState{mix(a.x, b.x), mix(a.y, b.y),         mix(a.z, b.z),
                  mix(a.v, b.v), mix(a.gamma, b.gamma), mix(a.chi, b.chi)};
}

std::string CheckRevision(std::uint32_t job, std::uint32_t revision, std::uint32_t plan_job,
                          std::uint32_t plan_revision, double plan_start_s, double now_s) {
  const std::string what =
      "job " + std::to_string(plan_job) + " revision " + std::to_string(plan_revision);
  if (job != 0 && std::make_pair(plan_job, plan_revision) <= std::make_pair(job, revision)) {
    return what + " is stale: this UAV has job " + std::to_string(job) + " revision " +
           std::to_string(revision) + "; revisions only go forward";
  }
  if (plan_start_s < now_s) {
    return what + ": its start time t = " + FormatNumber(plan_start_s) +
           " s has passed (this UAV is at t = " + FormatNumber(now_s) + " s): never back in time";
  }
  return "";
}

std::optional<BreachMonitor::Event> BreachMonitor::Observe(int other, double d) {
  PairState& p = pairs_[other];
  std::optional<Event> e;
  const bool safe = d<d_safe_, comm = d> d_comm_;
  if (safe && !p.safe) e = Event{Kind::kSafe, other, d};
  if (comm && !p.comm) e = Event{Kind::kComm, other, d};
  p.safe = safe;
  p.comm = comm;
  if (e) ++breaches_;
  return e;
}

}  // namespace apiary::agent
