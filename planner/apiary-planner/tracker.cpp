#include "tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace apiary::service {

namespace {
constexpr std::size_t kMaxSamples = 100;  // per UAV in an estimate (the newest)
}

void StateTracker::Add(int i, const StateSample& m) {
  auto& q = samples_[i];
  if (!q.empty() && m.t_s <= q.back().t_s) return;
  q.push_back(m);
  while (q.size() > 1 && (q.front().t_s < m.t_s - window_ || q.size() > kMaxSamples)) {
    q.pop_front();
  }
}

void StateTracker::AddPlan(int i, const TimedPlan& p) {
  auto& v = plans_[i];
  v.push_back(p);
  if (v.size() > 64) v.erase(v.begin());
}

bool StateTracker::Has(int i) const {
  auto it = samples_.find(i);
  return it != samples_.end() && !it->second.empty();
}

const StateSample* StateTracker::Latest(int i) const {
  auto it = samples_.find(i);
  return it == samples_.end() || it->second.empty() ? nullptr : &it->second.back();
}

int StateTracker::samples_used(int i) const {
  auto it = samples_.find(i);
  return it == samples_.end() ? 0 : static_cast<int>(it->second.size());
}

UavState StateTracker::FlyFrom(int i, const StateSample& m, double t_s) const {
  UavFlight f(s_, i, m.state, m.t_s);
  static const std::vector<TimedPlan> kNone;
  auto it = plans_.find(i);
  const std::vector<TimedPlan>& plans = it == plans_.end() ? kNone : it->second;
  std::size_t first = plans.size();  // the first of our plans still ahead of the sample
  if (m.flying) {
    for (std::size_t k = 0; k < plans.size(); ++k) {
      if (plans[k].key == m.plan_id) first = k;
    }
    if (first == plans.size()) {
      throw std::runtime_error("UAV " + std::to_string(s_.uavs[i].id) + " flies plan " +
                               std::to_string(m.plan_id) +
                               ", which this planner did not send: its future is unknown here");
    }
  } else {
    for (std::size_t k = 0; k < plans.size(); ++k) {
      if (plans[k].start_s > m.t_s) {
        first = k;
        break;
      }
    }
  }
  for (std::size_t k = first; k < plans.size(); ++k) {
    if (plans[k].end_s() > m.t_s) f.Schedule(plans[k]);
  }
  f.AdvanceExactlyTo(t_s);
  return f.state();
}

UavState StateTracker::Predict(int i, double t_s) const {
  auto it = samples_.find(i);
  if (it == samples_.end() || it->second.empty()) {
    throw std::runtime_error("no state of UAV " + std::to_string(s_.uavs[i].id));
  }
  const auto& q = it->second;
  StateSample latest = q.back();
  if (q.size() >= 3 && window_ > 0) {
    // The position at the latest sample's time, smoothed: every sample of the window flown
    // (nominal model) to that time, and a least-squares line p = c + b * age through them,
    // taken at age 0 (the newest sample's end of the line: no extrapolation). The sensor's
    // noise averages out; a drift the nominal model does not know over the window is
    // taken out by the slope.
    const double tl = latest.t_s;
    double sa = 0, saa = 0, n = 0;
    double sp[3] = {0, 0, 0}, sap[3] = {0, 0, 0};
    for (const StateSample& m : q) {
      const UavState p = FlyFrom(i, m, tl);
      const double a = tl - m.t_s;
      const double v[3] = {p.x, p.y, p.z};
      n += 1;
      sa += a;
      saa += a * a;
      for (int k = 0; k < 3; ++k) {
        sp[k] += v[k];
        sap[k] += a * v[k];
      }
    }
    const double det = n * saa - sa * sa;
    if (det > 1e-12 * n * n) {
      latest.state.x = (saa * sp[0] - sa * sap[0]) / det;
      latest.state.y = (saa * sp[1] - sa * sap[1]) / det;
      latest.state.z = (saa * sp[2] - sa * sap[2]) / det;
    }
  }
  return FlyFrom(i, latest, t_s);
}

}  // namespace apiary::service
