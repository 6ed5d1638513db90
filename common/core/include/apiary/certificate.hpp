// The certificate: a plan is true only on an accurate rollout.
//
// Every plan is re-rolled out on the reference grid (RK4 with a step of at most
// Scenario::cptd.reference_step_s, the same integration every agent flies, see
// ReferenceSteps) before it is written or published. The certificate carries the terminal
// formation error of every UAV, the pair distances in continuous time and whether the plan
// is feasible there. Pair distances between two integration points are bounded, not
// sampled: on each step the closest approach of the chords, widened by a bound on how far
// each path can leave its chord (h^2/8 * max |acceleration|, docs/objective.md), so
// d_safe = 5 m means 5 m.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "apiary/problem.hpp"
#include "apiary/scenario.hpp"

namespace apiary {

// RK4 steps per segment for a segment of dt_p_s seconds and a step bound: the fewest steps
// of at most max_step_s each (at least 1).
int StepsPerSegment(double dt_p_s, double max_step_s);
// The reference grid (the agents' and the certificate's) of a scenario.
inline int ReferenceSteps(const Scenario& s, double dt_p_s) {
  return StepsPerSegment(dt_p_s, s.cptd.reference_step_s);
}

struct Certificate {
  int steps_per_segment = 0;  // on the reference grid
  double step_s = 0;          // its step (s)
  bool in_model = false;      // never left the model limits
  bool controls_in_bounds = false;
  std::vector<double> terminal_error_m;  // per UAV (scenario order): |p_i - p_m - r_i| at T
  double max_terminal_error_m = 0;       // worst UAV
  double min_pair_m = 0;  // lower bound of every pair distance over [0, T] (continuous time)
  double max_pair_m = 0;  // upper bound of every pair distance over [0, T]
  int min_pair_uavs[2] = {0, 0};  // the ids of the closest pair
  double min_pair_time_s = 0;     // ... and when
  double tolerance_m = 0;         // the scenario's formation tolerance
  // Per UAV |V_i - V_m| at T (m/s), always measured; required within
  // velocity_tolerance_mps only when the scenario matches terminal velocities.
  std::vector<double> terminal_velocity_error_mps;
  double max_terminal_velocity_error_mps = 0;
  bool velocity_match = false;        // the scenario's TerminalVelocity::kMatch
  double velocity_tolerance_mps = 0;  // the scenario's velocity tolerance
  double d_safe_m = 0, d_comm_m = 0;  // the scenario's constraints
  Objective objective;                // J and its parts on the reference grid

  // In the model, controls in bounds, d_safe <= every pair distance <= d_comm.
  bool feasible() const;
  // Feasible, every UAV within the tolerance of its place and (with matched terminal
  // velocities) within the velocity tolerance of the centre's velocity.
  bool passed() const {
    return feasible() && max_terminal_error_m <= tolerance_m &&
           (!velocity_match || max_terminal_velocity_error_mps <= velocity_tolerance_mps);
  }
  // "" when passed, else the broken conditions with their numbers.
  std::string failure(const Scenario& s) const;
};

// Re-rolls `x` out on the scenario's reference grid. Throws std::invalid_argument if x has
// the wrong size.
Certificate Certify(const Scenario& s, const Eigen::VectorXd& x);

}  // namespace apiary
