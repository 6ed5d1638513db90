#include "flight.hpp"

#include <algorithm>
#include <cmath>

namespace apiary::agent {

Flight::Flight(const UavState& initial, double dt_p_s, const std::vector<Control>& controls,
               const Airframe& airframe, const ModelLimits& limits, int steps_per_segment) {
  h_ = dt_p_s / steps_per_segment;
  duration_ = dt_p_s * static_cast<double>(controls.size());
  samples_.reserve(controls.size() * steps_per_segment + 1);
  samples_.push_back(initial);
  UavState s = initial;
  const dynamics::Constants<double> k_air = airframe.constants();
  for (const Control& u : controls) {
    const dynamics::SegmentInput<double> in = SegmentInputOf(u, airframe);
    for (int k = 0; k < steps_per_segment; ++k) {
      s = dynamics::Rk4Step<dynamics::StdMath<double>>(s, in, k_air, h_);
      if (!left_at_ &&
          !dynamics::InsideModel(s.v, s.gamma, limits.v_min_mps, limits.gamma_max_rad)) {
        left_at_ = h_ * static_cast<double>(samples_.size());
      }
      samples_.push_back(s);
    }
  }
}

UavState Flight::At(double t) const {
  t = std::min(std::max(t, 0.0), duration_);
  const double pos = t / h_;
  const std::size_t i = std::min(static_cast<std::size_t>(pos), samples_.size() - 2);
  const double f = std::min(1.0, pos - static_cast<double>(i));
  const UavState &a = samples_[i], &b = samples_[i + 1];
  auto mix = [f](double p, double q) { return p + f * (q - p); };
  return {mix(a.x, b.x), mix(a.y, b.y),         mix(a.z, b.z),
          mix(a.v, b.v), mix(a.gamma, b.gamma), mix(a.chi, b.chi)};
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
