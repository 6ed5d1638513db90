#include "apiary/formation_problem.hpp"

#include "batch_kernel.hpp"
#include "rollout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace apiary {
namespace detail {

Objective FinishObjective(const Scenario& sc, const RolloutTotals& t, const double* x,
                          const double* y, const double* z, const double* v, const double* gamma,
                          const double* chi) {
  const ObjectiveSettings& os = sc.objective;
  const int N = sc.num_uavs();
  // The last grid point got full weight in the loop; it needs half.
  double sum_collision = t.sum_collision - 0.5 * t.last_collision;
  double sum_comm = t.sum_comm - 0.5 * t.last_comm;
  if (t.steps_done == 0) sum_collision = sum_comm = 0;

  Objective o;
  o.T = sc.cptd.segments * t.dt_p;
  // Up to the interpolated crossing of a limit, for a rollout that left the model.
  o.time_in_model_s = (t.steps_done + t.exit_fraction) * t.h;
  o.in_model = t.in_model;
  const double L = os.length_unit_m;
  o.J1 = sum_collision * t.h / L;
  o.J2 = sum_comm * t.h / L;
  const int m = sc.centre_index;
  double j3 = 0, worst = 0;
  for (int i = 0; i < N; ++i) {
    const auto& r = sc.uavs[i].target_offset_m;
    const double ex = x[i] - x[m] - r[0], ey = y[i] - y[m] - r[1], ez = z[i] - z[m] - r[2];
    const double e2 = ex * ex + ey * ey + ez * ez;
    j3 += e2;
    worst = std::max(worst, e2);
  }
  if (sc.terminal_velocity == TerminalVelocity::kMatch) {
    const double tau = os.velocity_weight_s;
    const std::array<double, 3> vm = VelocityVector(v[m], gamma[m], chi[m]);
    for (int i = 0; i < N; ++i) {
      const std::array<double, 3> vi = VelocityVector(v[i], gamma[i], chi[i]);
      const double ex = vi[0] - vm[0], ey = vi[1] - vm[1], ez = vi[2] - vm[2];
      j3 += tau * tau * (ex * ex + ey * ey + ez * ez);
    }
  }
  o.J3 = j3 / (L * L);
  o.formation_error_m = std::sqrt(worst);
  if (o.in_model) {
    o.J = os.sigma1 * o.J1 + os.sigma2 * o.J2 + os.sigma3 * o.J3 + o.T;
  } else {
    // The parts above describe the rollout up to where it left the model; they are
    // reported for diagnosis but J ignores them (docs/objective.md).
    if (!std::isfinite(o.J3) || !std::isfinite(o.formation_error_m)) {
      o.J3 = std::numeric_limits<double>::max();
      o.formation_error_m = std::numeric_limits<double>::max();
    }
    // Graded: the time the rollout stayed inside, to the interpolated crossing of the limit,
    // as a share of the manoeuvre; P for a rollout that nearly made it, 2P for one that
    // left at once.
    const double P = os.nonphysical_penalty;
    o.J = os.nonphysical_mode == NonphysicalMode::kFlat
              ? P
              : P * (2.0 - std::min(1.0, o.time_in_model_s / o.T));
  }
  return o;
}

}  // namespace detail

namespace {

struct FullRecorder {
  static constexpr bool kActive = true;
  Trajectory* traj;
  void Sample(double t, const std::vector<UavState>& s) {
    traj->time_s.push_back(t);
    for (std::size_t i = 0; i < s.size(); ++i) traj->states[i].push_back(s[i]);
  }
  void Pair(double d) {
    traj->min_pair_distance_m = std::min(traj->min_pair_distance_m, d);
    traj->max_pair_distance_m = std::max(traj->max_pair_distance_m, d);
  }
};

}  // namespace

double ControlPlan::duration_s() const {
  return controls.empty() ? 0.0 : dt_p_s * static_cast<double>(controls.front().size());
}

std::string KernelName(Kernel k) {
  switch (k) {
    case Kernel::kScalar:
      return "scalar";
    case Kernel::kSse2:
      return "sse2";
    case Kernel::kAvx2:
      return "avx2";
    case Kernel::kAvx512:
      return "avx512";
  }
  return "?";
}

const std::vector<std::string>& KernelChoices() {
  static const std::vector<std::string> names{"auto", KernelName(Kernel::kScalar),
                                              KernelName(Kernel::kSse2), KernelName(Kernel::kAvx2),
                                              KernelName(Kernel::kAvx512)};
  return names;
}

Kernel ParseKernel(const std::string& name) {
  if (name == "auto") return FastestKernel();
  for (Kernel k : {Kernel::kScalar, Kernel::kSse2, Kernel::kAvx2, Kernel::kAvx512}) {
    if (KernelName(k) == name) return k;
  }
  throw std::invalid_argument("kernel = '" + name +
                              "': must be auto, scalar, sse2, avx2 or avx512");
}

bool KernelSupported(Kernel k) {
  switch (k) {
    case Kernel::kScalar:
    case Kernel::kSse2:
      return true;  // every x86-64 CPU has SSE2
    case Kernel::kAvx2:
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Kernel::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma");
  }
  return false;
}

Kernel FastestKernel() {
  for (Kernel k : {Kernel::kAvx512, Kernel::kAvx2}) {
    if (KernelSupported(k)) return k;
  }
  return Kernel::kSse2;
}

FormationProblem::FormationProblem(Scenario scenario)
    : FormationProblem(std::move(scenario), FastestKernel()) {}

FormationProblem::FormationProblem(Scenario scenario, Kernel kernel)
    : scenario_(std::move(scenario)), kernel_(kernel) {
  if (!KernelSupported(kernel_)) {
    throw std::invalid_argument("kernel = '" + KernelName(kernel_) +
                                "': this CPU does not support it");
  }
  scenario_.Validate();
  const int D = scenario_.dimension();
  lower_.resize(D);
  upper_.resize(D);
  const ControlBounds& b = scenario_.bounds;
  for (int i = 0; i < scenario_.num_uavs(); ++i) {
    for (int p = 0; p < scenario_.cptd.segments; ++p) {
      lower_[index(i, p, 0)] = b.lower.thrust_n;
      upper_[index(i, p, 0)] = b.upper.thrust_n;
      lower_[index(i, p, 1)] = b.lower.load_factor;
      upper_[index(i, p, 1)] = b.upper.load_factor;
      lower_[index(i, p, 2)] = b.lower.roll_rad;
      upper_[index(i, p, 2)] = b.upper.roll_rad;
    }
  }
  lower_[D - 1] = scenario_.cptd.dt_min_s;
  upper_[D - 1] = scenario_.cptd.dt_max_s;
}

namespace {
detail::BatchKernelFn BatchKernelOf(Kernel k) {
  switch (k) {
    case Kernel::kSse2:
      return detail::BatchRolloutSse2;
    case Kernel::kAvx2:
      return detail::BatchRolloutAvx2;
    case Kernel::kAvx512:
      return detail::BatchRolloutAvx512;
    case Kernel::kScalar:
      break;
  }
  return nullptr;
}
}  // namespace

Objective FormationProblem::Evaluate(const double* x) const {
  if (kernel_ != Kernel::kScalar) {  // one candidate through the same kernel as a batch
    Objective o;
    BatchKernelOf(kernel_)(scenario_, x, 1, &o);
    return o;
  }
  Objective o;
  detail::Rollout<detail::ScalarLanes>(scenario_, x, 1, &o, scenario_.cptd.substeps);
  return o;
}

void FormationProblem::EvaluateRange(const CandidateBatch& X, int begin, int end,
                                     Objective* out) const {
  if (end <= begin) return;
  if (kernel_ == Kernel::kScalar) {
    Problem::EvaluateRange(X, begin, end, out);
    return;
  }
  BatchKernelOf(kernel_)(scenario_, X.col(begin).data(), end - begin, out);
}

Trajectory FormationProblem::Simulate(const Eigen::VectorXd& x, int substeps) const {
  if (x.size() != dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(x.size()) +
                                " values: must have " + std::to_string(dimension()));
  }
  Trajectory traj;
  traj.states.resize(scenario_.num_uavs());
  traj.min_pair_distance_m = std::numeric_limits<double>::infinity();
  traj.max_pair_distance_m = 0;
  FullRecorder rec{&traj};
  detail::Rollout<detail::ScalarLanes>(scenario_, x.data(), 1, &traj.objective,
                                       substeps > 0 ? substeps : scenario_.cptd.substeps, &rec);
  return traj;
}

bool FormationProblem::SampleNearTrim(Rng& rng, double spread,
                                      Eigen::Ref<Eigen::VectorXd> x) const {
  const Scenario& sc = scenario_;
  for (int i = 0; i < sc.num_uavs(); ++i) {
    const UavState& s0 = sc.uavs[i].initial;
    const double thrust =
        sc.airframe.drag_factor() * s0.v * s0.v + sc.airframe.weight_n * std::sin(s0.gamma);
    for (int p = 0; p < sc.cptd.segments; ++p) {
      const double phi = spread * rng.Normal();
      x[index(i, p, 0)] = thrust * (1 + spread * rng.Normal());
      // n cos(phi) = cos(gamma) keeps gamma' = 0; its noise is a twentieth of the others'
      // (an n error of 1% already bends the path by ~0.5 deg/s at 200 m/s).
      x[index(i, p, 1)] = std::cos(s0.gamma) / std::cos(phi) * (1 + 0.05 * spread * rng.Normal());
      x[index(i, p, 2)] = phi;
    }
  }
  x[dt_index()] = rng.Uniform(sc.cptd.dt_min_s, sc.cptd.dt_max_s);
  for (int j = 0; j < dimension(); ++j) x[j] = std::min(std::max(x[j], lower_[j]), upper_[j]);
  return true;
}

ControlPlan FormationProblem::Decode(const Eigen::VectorXd& x) const {
  if (x.size() != dimension()) {
    throw std::invalid_argument("decision vector has " + std::to_string(x.size()) +
                                " values: must have " + std::to_string(dimension()));
  }
  ControlPlan plan;
  plan.dt_p_s = x[dt_index()];
  plan.controls.assign(scenario_.num_uavs(), std::vector<Control>(scenario_.cptd.segments));
  for (int i = 0; i < scenario_.num_uavs(); ++i) {
    for (int p = 0; p < scenario_.cptd.segments; ++p) {
      plan.controls[i][p] = {x[index(i, p, 0)], x[index(i, p, 1)], x[index(i, p, 2)]};
    }
  }
  return plan;
}

Eigen::VectorXd FormationProblem::Encode(const ControlPlan& plan) const {
  if (static_cast<int>(plan.controls.size()) != scenario_.num_uavs()) {
    throw std::invalid_argument("plan has " + std::to_string(plan.controls.size()) +
                                " UAVs: the scenario has " + std::to_string(scenario_.num_uavs()));
  }
  Eigen::VectorXd x(dimension());
  for (int i = 0; i < scenario_.num_uavs(); ++i) {
    if (static_cast<int>(plan.controls[i].size()) != scenario_.cptd.segments) {
      throw std::invalid_argument("plan for UAV index " + std::to_string(i) + " has " +
                                  std::to_string(plan.controls[i].size()) +
                                  " segments: the scenario has " +
                                  std::to_string(scenario_.cptd.segments));
    }
    for (int p = 0; p < scenario_.cptd.segments; ++p) {
      const Control& c = plan.controls[i][p];
      x[index(i, p, 0)] = c.thrust_n;
      x[index(i, p, 1)] = c.load_factor;
      x[index(i, p, 2)] = c.roll_rad;
    }
  }
  x[dt_index()] = plan.dt_p_s;
  return x;
}

}  // namespace apiary
