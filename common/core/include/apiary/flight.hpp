// Flight in simulated time that never stops (docs/closed-loop.md).
//
// SimClock: the one simulated clock every process of a swarm shares. HoldingControl: what a
// UAV flies when no plan commands it. UavFlight: one UAV integrated along a timeline of
// plans, holding before, between and after them, on the accuracy reference's RK4 grid, in
// the nominal model (the planner's predictions) or in true, disturbed conditions (the
// agents). No DDS, no threads, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "apiary/model.hpp"
#include "apiary/scenario.hpp"

namespace apiary {

// t_sim = (t_unix - epoch_unix_s) * time_scale. Every process of one swarm must use the
// same epoch and scale (--sim-epoch, --time-scale).
struct SimClock {
  static constexpr double kDefaultEpochUnixS = 1767225600.0;  // 2026-01-01T00:00:00Z
  double epoch_unix_s = kDefaultEpochUnixS;
  double time_scale = 10.0;  // simulated seconds per wall second
  double SimAt(double unix_s) const { return (unix_s - epoch_unix_s) * time_scale; }
  double UnixAt(double sim_s) const { return epoch_unix_s + sim_s / time_scale; }
  double Now() const;  // SimAt(the system clock)
  // Throws std::invalid_argument naming the field unless both are finite, the scale in
  // (0, 1e4] and the epoch in [0, 1e11].
  void Validate() const;
};

double UnixNow();  // the system clock, UNIX seconds

// The holding manoeuvre: trimmed straight flight at the state's speed, flight-path angle
// and heading (thrust = drag + W sin(gamma), n = cos(gamma), roll 0), in `a` (the UAV's
// airframe, as its autopilot knows it), clamped to the bounds. Level when gamma = 0.
Control HoldingControl(const UavState& s, const Airframe& a, const ControlBounds& b);

// A plan on the timeline: segment k flies controls[k] over [start + k dt_p, start + (k+1) dt_p).
struct TimedPlan {
  std::uint64_t key = 0;  // the caller's name for it (the plan id)
  double start_s = 0;
  double dt_p_s = 0;
  std::vector<Control> controls;
  double end_s() const { return start_s + dt_p_s * static_cast<double>(controls.size()); }
};

// What the UAV really flies in (the agent's disturbances); the default is the nominal model.
struct TrueConditions {
  double thrust_scale = 1.0;  // thrust produced per thrust commanded
  double drag_scale = 1.0;    // true drag coefficient / nominal
  // Wind (m/s, ground frame) over the step [t, t + h]; empty: none. Called once per step,
  // in order, so a stateful gust model stays reproducible.
  std::function<std::array<double, 3>(double t, double h)> wind;
};

class UavFlight {
 public:
  // The UAV `index` of `s` at `state` at simulated time t_s, holding.
  UavFlight(const Scenario& s, int index, const UavState& state, double t_s);

  void SetConditions(TrueConditions c) { true_ = std::move(c); }

  // Flies `p` from p.start_s on, in place of whatever was planned from then. A plan that
  // started before time() is joined where it is (the planner's predictions); throws
  // std::invalid_argument if it has already ended or is malformed.
  void Schedule(TimedPlan p);

  // Integrates every RK4 step that ends at or before t: in a plan, on its reference grid
  // (dt_p / ReferenceSteps steps, aligned to each segment's start: the certificate's grid);
  // holding, in steps of reference_step_s; the switch to or from a plan exactly at its start
  // or end. `on_step(t, state)` is called after each step.
  using StepFn = std::function<void(double t, const UavState& s)>;
  void AdvanceTo(double t, const StepFn& on_step = {});
  // Integrates to exactly t (a last partial step if needed): for predictions only (the grid
  // after it is no longer the reference's).
  void AdvanceExactlyTo(double t);

  double time() const { return t_; }
  const UavState& state() const { return x_; }
  // The plan flown at time(), or nullptr while holding.
  const TimedPlan* active() const;
  // The last plan scheduled (flying, pending or ended), or nullptr. Plans that ended before
  // time() are dropped, all but the last.
  const TimedPlan* last() const { return plans_.empty() ? nullptr : &plans_.back(); }
  // First time the flight left the model (speed or flight-path limit), if it did.
  std::optional<double> left_model_at() const { return left_at_; }
  void ForgetLeftModel() { left_at_.reset(); }  // for a check of what is still ahead

 private:
  // One RK4 step of length h ending at t_end, with control u (or the holding trim).
  void Step(double t_end, double h, const Control& u, bool holding);
  double CutAt(std::size_t i) const;  // where plans_[i] ends: its end or the next one's start
  const Scenario* s_;
  int index_;
  UavState x_;
  double t_;
  std::vector<TimedPlan> plans_;  // by start time; each ends at CutAt
  TrueConditions true_;
  std::optional<double> left_at_;
};

}  // namespace apiary
