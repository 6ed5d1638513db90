// The formation reconfiguration problem of Yang et al. 2023 under CPTD.
//
// Decision vector S = [Omega_1, ..., Omega_N, dt_p] of dimension 3 N n_p + 1, with
// Omega_i = [F_1, n_1, phi_1, ..., F_np, n_np, phi_np] (N, -, rad) and dt_p (s).
// The rollout integrates all UAVs with fixed-step RK4 (`substeps` steps per segment),
// integrates J1 and J2 by the trapezoid rule on the same grid, and scores J3 at t = T.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "apiary/problem.hpp"
#include "apiary/scenario.hpp"

namespace apiary {

// The controls a decision vector stands for.
struct ControlPlan {
  double dt_p_s = 0;
  std::vector<std::vector<Control>> controls;  // [uav][segment]
  double duration_s() const;
};

// Which implementation evaluates candidates. kScalar is the reference rollout; the others
// are the batch kernel (SIMD across candidates, docs/kernels.md) for one instruction set.
// All give the same objectives up to floating-point rounding.
enum class Kernel { kScalar, kSse2, kAvx2, kAvx512 };
std::string KernelName(Kernel k);
// "auto" (the fastest this CPU runs), "scalar", "sse2", "avx2", "avx512"; throws
// std::invalid_argument naming the value otherwise.
Kernel ParseKernel(const std::string& name);
// The names ParseKernel takes: "auto", then every kernel's (for command-line checks).
const std::vector<std::string>& KernelChoices();
bool KernelSupported(Kernel k);
Kernel FastestKernel();

// A rollout sampled on its integration grid (for output, plots and the agents).
struct Trajectory {
  std::vector<double> time_s;                 // [sample]
  std::vector<std::vector<UavState>> states;  // [uav][sample]
  double min_pair_distance_m = 0;
  double max_pair_distance_m = 0;
  Objective objective;
};

class FormationProblem final : public Problem {
 public:
  // Validates the scenario; throws ValidationError. The kernel must run on this CPU
  // (std::invalid_argument otherwise); by default the fastest one that does.
  explicit FormationProblem(Scenario scenario);
  FormationProblem(Scenario scenario, Kernel kernel);

  std::string name() const override { return scenario_.name; }
  int dimension() const override { return scenario_.dimension(); }
  const Eigen::VectorXd& lower() const override { return lower_; }
  const Eigen::VectorXd& upper() const override { return upper_; }
  Objective Evaluate(const double* x) const override;
  void EvaluateRange(const CandidateBatch& X, int begin, int end, Objective* out) const override;
  Kernel kernel() const { return kernel_; }
  // Trim of each UAV's start (thrust = drag + W sin(gamma), n cos(phi) = cos(gamma)), in
  // every segment: roll ~ N(0, spread) rad, thrust x (1 + spread N(0, 1)), load factor
  // x (1 + spread / 20 N(0, 1)); dt_p uniform in its bounds; clipped to the box.
  bool SampleNearTrim(Rng& rng, double spread, Eigen::Ref<Eigen::VectorXd> x) const override;

  const Scenario& scenario() const { return scenario_; }
  // Index of control c (0 = F, 1 = n, 2 = phi) of UAV i in segment p.
  int index(int uav, int segment, int c) const {
    return (uav * scenario_.cptd.segments + segment) * 3 + c;
  }
  int dt_index() const { return dimension() - 1; }

  ControlPlan Decode(const Eigen::VectorXd& x) const;
  Eigen::VectorXd Encode(const ControlPlan& plan) const;
  // The same rollout as Evaluate, with every grid point recorded. `substeps` > 0
  // overrides the scenario's RK4 steps per segment (for a finer check).
  Trajectory Simulate(const Eigen::VectorXd& x, int substeps = 0) const;

 private:
  Scenario scenario_;
  Eigen::VectorXd lower_, upper_;
  Kernel kernel_;
};

}  // namespace apiary
