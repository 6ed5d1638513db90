#include "apiary/flight.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "apiary/certificate.hpp"
#include "apiary/check.hpp"

namespace apiary {

namespace {
// Times closer than this are one instant (s): grid points are computed, not accumulated,
// but a state's published time travels as a double.
constexpr double kSameTime = 1e-9;
}  // namespace

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double SimClock::Now() const { return SimAt(UnixNow()); }

void SimClock::Validate() const {
  if (!(std::isfinite(time_scale) && time_scale > 0 && time_scale <= 1e4)) {
    throw std::invalid_argument("time_scale = " + FormatNumber(time_scale) +
                                ": must be in (0, 10000] simulated seconds per wall second");
  }
  if (!(std::isfinite(epoch_unix_s) && epoch_unix_s >= 0 && epoch_unix_s <= 1e11)) {
    throw std::invalid_argument("sim epoch = " + FormatNumber(epoch_unix_s) +
                                ": must be a UNIX time in [0, 1e11] s");
  }
}

Control HoldingControl(const UavState& s, const Airframe& a, const ControlBounds& b) {
  Control u;
  u.thrust_n = a.drag_factor() * s.v * s.v + a.weight_n * std::sin(s.gamma);
  u.load_factor = std::cos(s.gamma);
  u.roll_rad = 0;
  u.thrust_n = std::min(std::max(u.thrust_n, b.lower.thrust_n), b.upper.thrust_n);
  u.load_factor = std::min(std::max(u.load_factor, b.lower.load_factor), b.upper.load_factor);
  u.roll_rad = std::min(std::max(u.roll_rad, b.lower.roll_rad), b.upper.roll_rad);
  return u;
}

UavFlight::UavFlight(const Scenario& s, int index, const UavState& state, double t_s)
    : s_(&s), index_(index), x_(state), t_(t_s) {
  if (index < 0 || index >= s.num_uavs()) {
    throw std::invalid_argument("UAV index " + std::to_string(index) + ": not in the scenario");
  }
}

void UavFlight::Schedule(TimedPlan p) {
  if (p.controls.empty() || !(p.dt_p_s > 0) || !std::isfinite(p.start_s) ||
      !std::isfinite(p.end_s())) {
    throw std::invalid_argument("plan " + std::to_string(p.key) +
                                ": needs segments, dt_p > 0 and a finite start");
  }
  if (p.end_s() <= t_ + kSameTime) {
    throw std::invalid_argument("plan " + std::to_string(p.key) +
                                " ended at t = " + FormatNumber(p.end_s()) +
                                " s, before the flight's t = " + FormatNumber(t_) + " s");
  }
  // The new plan replaces every plan that has not started by its start; an earlier one
  // ends where it starts (CutAt).
  while (!plans_.empty() && plans_.back().start_s >= p.start_s - kSameTime &&
         plans_.back().start_s > t_ + kSameTime) {
    plans_.pop_back();
  }
  plans_.push_back(std::move(p));
}

double UavFlight::CutAt(std::size_t i) const {
  const double end = plans_[i].end_s();
  return i + 1 < plans_.size() ? std::min(end, plans_[i + 1].start_s) : end;
}

const TimedPlan* UavFlight::active() const {
  for (std::size_t i = plans_.size(); i-- > 0;) {
    if (plans_[i].start_s <= t_ + kSameTime) {
      return t_ < CutAt(i) - kSameTime ? &plans_[i] : nullptr;
    }
  }
  return nullptr;
}

void UavFlight::Step(double t_end, double h, const Control& u_cmd, bool holding) {
  if (!(h > 0)) return;
  Airframe a = s_->airframe;
  a.drag_coefficient *= true_.drag_scale;
  Control u = holding ? HoldingControl(x_, a, s_->bounds) : u_cmd;
  if (!holding) u.thrust_n *= true_.thrust_scale;
  x_ = dynamics::Rk4Step<dynamics::StdMath<double>>(x_, SegmentInputOf(u, a), a.constants(), h);
  if (true_.wind) {
    const std::array<double, 3> w = true_.wind(t_, h);
    x_.x += w[0] * h;
    x_.y += w[1] * h;
    x_.z += w[2] * h;
  }
  t_ = t_end;
  if (!left_at_ && !dynamics::InsideModel(x_.v, x_.gamma, s_->objective.limits.v_min_mps,
                                          s_->objective.limits.gamma_max_rad)) {
    left_at_ = t_;
  }
}

void UavFlight::AdvanceTo(double t, const StepFn& on_step) {
  const double h_hold = s_->cptd.reference_step_s;
  // Plans over before now are history (a serving agent flies many): keep the last one.
  while (plans_.size() > 1 && CutAt(0) <= t_ - kSameTime) plans_.erase(plans_.begin());
  for (;;) {
    // The leg at t_: a plan's segment, or holding until the next plan's start.
    std::size_t i = plans_.size();
    for (std::size_t k = plans_.size(); k-- > 0;) {
      if (plans_[k].start_s <= t_ + kSameTime) {
        i = k;
        break;
      }
    }
    double next, h_step;
    Control u;
    bool holding = true;
    if (i < plans_.size() && t_ < CutAt(i) - kSameTime) {
      const TimedPlan& p = plans_[i];
      const int steps = ReferenceSteps(*s_, p.dt_p_s);
      const double h = p.dt_p_s / steps;
      const double into = std::max(0.0, t_ - p.start_s);
      const auto seg = std::min(static_cast<std::size_t>(std::floor(into / p.dt_p_s + kSameTime)),
                                p.controls.size() - 1);
      const double seg_start = p.start_s + p.dt_p_s * static_cast<double>(seg);
      const double j = std::floor((t_ - seg_start) / h + 1e-7);
      next = seg_start + h * std::min(j + 1, static_cast<double>(steps));
      if (next <= t_ + kSameTime)
        next = seg_start + h * std::min(j + 2, static_cast<double>(steps));
      // A whole step of the grid is exactly h (the certificate's arithmetic); a step cut
      // short, by joining mid-step or by the switch to the next plan, is what remains.
      h_step = next - t_;
      if (std::abs(h_step - h) < 1e-7 * h) h_step = h;
      if (next > CutAt(i)) {
        next = CutAt(i);
        h_step = next - t_;
      }
      u = p.controls[seg];
      holding = false;
    } else {
      next = t_ + h_hold;
      if (i + 1 < plans_.size()) next = std::min(next, plans_[i + 1].start_s);
      if (i == plans_.size() && !plans_.empty() && plans_.front().start_s > t_ + kSameTime) {
        next = std::min(next, plans_.front().start_s);
      }
    }
    if (holding) h_step = next - t_;
    if (next > t + kSameTime) return;
    Step(next, h_step, u, holding);
    if (on_step) on_step(t_, x_);
  }
}

void UavFlight::AdvanceExactlyTo(double t) {
  AdvanceTo(t);
  if (t <= t_ + kSameTime) return;
  const TimedPlan* p = active();
  if (p) {
    const double into = t_ - p->start_s;
    const auto seg = std::min(static_cast<std::size_t>(std::floor(into / p->dt_p_s + kSameTime)),
                              p->controls.size() - 1);
    Step(t, t - t_, p->controls[seg], false);
  } else {
    Step(t, t - t_, Control{}, true);
  }
}

}  // namespace apiary
