// A formation reconfiguration scenario: airframe, bounds, constraints, the start and
// target of every UAV, the CPTD discretisation and the objective's weights.
//
// Plain data in SI units (m, s, rad, N). Validate() checks every field and the physical
// consistency of the whole (UAVs starting inside d_safe, a centre UAV that exists, ...).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "apiary/check.hpp"
#include "apiary/model.hpp"

namespace apiary {

struct UavSpec {
  int id = 0;                               // user-facing id (>= 1), unique
  UavState initial;                         // state at t = 0
  std::array<double, 3> target_offset_m{};  // target position relative to the centre UAV
};

// Control parameterisation and time discretisation (Eqs. 18-21).
struct CptdSettings {
  int segments = 5;       // n_p: piecewise-constant segments per UAV, in [1, 10000]
  double dt_min_s = 1.0;  // bounds of the segment length dt_p
  double dt_max_s = 100.0;
  // The global search's model: fixed RK4 steps per segment, in [1, 100000] (the paper's
  // reading: 20). Cheap and coarse; the search only finds the basin.
  int substeps = 20;
  // The accurate planning model: RK4 steps of at most this many seconds (the local
  // refinement stage plans on it), in (0, 10].
  double max_step_s = 0.1;
  // The accuracy reference: every certificate and every agent's flight integrate with
  // steps of at most this (s), in (0, max_step_s].
  double reference_step_s = 0.0125;
};

// Where the model stops being trusted: it divides by v and cos(gamma).
struct ModelLimits {
  double v_min_mps = 1.0;      // a rollout with v <= v_min has left the model
  double gamma_max_rad = 1.5;  // ... and so has one with |gamma| >= gamma_max
};

// How a rollout that leaves the model is scored (see docs/objective.md).
enum class NonphysicalMode {
  kFlat,    // J = penalty
  kGraded,  // J = penalty * (2 - time_in_model / T): longer inside the model costs less
};

struct ObjectiveSettings {
  double sigma1 = 1e7;          // weight of J1 (collision)
  double sigma2 = 1e7;          // weight of J2 (communication)
  double sigma3 = 1e5;          // weight of J3 (terminal formation)
  double length_unit_m = 1000;  // J1, J2 in (unit * s), J3 in unit^2; the paper's km
  // With TerminalVelocity::kMatch, J3 also sums |tau (V_i - V_m)|^2 (V the velocity vector):
  // a velocity error counts as the distance it opens in tau = velocity_weight_s seconds.
  double velocity_weight_s = 10;
  ModelLimits limits;
  NonphysicalMode nonphysical_mode = NonphysicalMode::kFlat;
  double nonphysical_penalty = 1e15;
};

// What the plan asks of the terminal velocities. The paper's problem asks nothing (kFree):
// a formation whose UAVs arrive with different velocities drifts apart while it holds after
// arrival. kMatch (Apiary's extension) asks every UAV to end with the centre UAV's velocity
// vector, so the formation flies on as one: J3 gains the velocity term, the refinement
// meets it exactly, and the certificate requires it within velocity_tolerance_mps.
enum class TerminalVelocity { kFree, kMatch };

struct Scenario {
  std::string name;
  std::string description;
  Airframe airframe;
  ControlBounds bounds;
  double d_safe_m = 5000;
  double d_comm_m = 45000;
  // A plan passes its certificate only with every UAV within this distance of its place (m).
  double formation_tolerance_m = 1.0;
  TerminalVelocity terminal_velocity = TerminalVelocity::kFree;
  // With kMatch, a plan passes its certificate only with every UAV's velocity vector within
  // this of the centre UAV's at T (m/s).
  double velocity_tolerance_mps = 1.0;
  int centre_index = 0;  // index into uavs of the formation's centre UAV m
  std::vector<UavSpec> uavs;
  CptdSettings cptd;
  ObjectiveSettings objective;

  int num_uavs() const { return static_cast<int>(uavs.size()); }
  // Decision-vector dimension 3 * N * n_p + 1.
  int dimension() const { return 3 * num_uavs() * cptd.segments + 1; }
  // Throws ValidationError naming the first broken rule.
  void Validate() const;
};

}  // namespace apiary
