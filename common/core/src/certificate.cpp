#include "apiary/certificate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "apiary/dynamics.hpp"
#include "apiary/formation_problem.hpp"
#include "rollout.hpp"

namespace apiary {

int StepsPerSegment(double dt_p_s, double max_step_s) {
  if (!(dt_p_s > 0) || !(max_step_s > 0)) return 1;
  const double k = std::ceil(dt_p_s / max_step_s - 1e-9);
  return static_cast<int>(std::min(std::max(k, 1.0), 1e8));
}

bool Certificate::feasible() const {
  return in_model && controls_in_bounds && min_pair_m >= d_safe_m && max_pair_m <= d_comm_m;
}

std::string Certificate::failure(const Scenario& s) const {
  std::string why;
  auto add = [&](const std::string& w) { why += (why.empty() ? "" : "; ") + w; };
  if (!in_model) add("the rollout leaves the model");
  if (!controls_in_bounds) add("a control lies outside its bounds");
  if (min_pair_m < s.d_safe_m)
    add("UAVs " + std::to_string(min_pair_uavs[0]) + " and " + std::to_string(min_pair_uavs[1]) +
        " come within " + FormatNumber(min_pair_m) + " m (d_safe " + FormatNumber(s.d_safe_m) +
        " m)");
  if (max_pair_m > s.d_comm_m)
    add("a pair reaches " + FormatNumber(max_pair_m) + " m (d_comm " + FormatNumber(s.d_comm_m) +
        " m)");
  if (max_terminal_error_m > tolerance_m)
    add("terminal formation error " + FormatNumber(max_terminal_error_m) + " m (tolerance " +
        FormatNumber(tolerance_m) + " m)");
  if (velocity_match && !(max_terminal_velocity_error_mps <= velocity_tolerance_mps))
    add("terminal velocity error " + FormatNumber(max_terminal_velocity_error_mps) +
        " m/s (tolerance " + FormatNumber(velocity_tolerance_mps) + " m/s)");
  return why;
}

namespace {

// |d(velocity vector)/dt| from the state and its derivative.
double Acceleration(const UavState& s, const UavState& d) {
  const double c = std::cos(s.gamma);
  return std::sqrt(d.v * d.v + s.v * s.v * (d.gamma * d.gamma + c * c * d.chi * d.chi));
}

}  // namespace

Certificate Certify(const Scenario& s, const Eigen::VectorXd& x) {
  const FormationProblem shape(s, Kernel::kScalar);  // validates s; decodes x
  const ControlPlan plan = shape.Decode(x);
  const int N = s.num_uavs(), np = s.cptd.segments;
  Certificate c;
  c.tolerance_m = s.formation_tolerance_m;
  c.velocity_match = s.terminal_velocity == TerminalVelocity::kMatch;
  c.velocity_tolerance_mps = s.velocity_tolerance_mps;
  c.d_safe_m = s.d_safe_m;
  c.d_comm_m = s.d_comm_m;
  c.steps_per_segment = ReferenceSteps(s, plan.dt_p_s);
  const int k = c.steps_per_segment;
  const double h = plan.dt_p_s / k;
  c.step_s = h;
  c.controls_in_bounds = true;
  for (int j = 0; j < x.size(); ++j) {
    if (!(x[j] >= shape.lower()[j] && x[j] <= shape.upper()[j])) c.controls_in_bounds = false;
  }
  // The objective on the reference grid, by the same rollout the search uses.
  // (The rollout directly: a reference grid may have more steps per segment than a
  // scenario's search grid is allowed, cptd.substeps <= 100000.)
  detail::Rollout<detail::ScalarLanes>(s, x.data(), 1, &c.objective, k);
  c.in_model = c.objective.in_model;

  const Airframe& a = s.airframe;
  const dynamics::Constants<double> K = a.constants();
  using Math = dynamics::StdMath<double>;
  std::vector<UavState> st(N), prev(N);
  std::vector<double> acc(N), acc_prev(N);
  std::vector<dynamics::SegmentInput<double>> in(N);
  for (int i = 0; i < N; ++i) st[i] = s.uavs[i].initial;
  double min_d = std::numeric_limits<double>::infinity(), max_d = 0;
  auto pairs_at_start = [&] {
    for (int i = 0; i < N; ++i) {
      for (int j = i + 1; j < N; ++j) {
        const double d = std::hypot(st[i].x - st[j].x, st[i].y - st[j].y, st[i].z - st[j].z);
        if (d < min_d) {
          min_d = d;
          c.min_pair_uavs[0] = s.uavs[i].id;
          c.min_pair_uavs[1] = s.uavs[j].id;
          c.min_pair_time_s = 0;
        }
        max_d = std::max(max_d, d);
      }
    }
  };
  pairs_at_start();
  bool inside = true;
  long step = 0;
  for (int p = 0; p < np && inside; ++p) {
    for (int i = 0; i < N; ++i) {
      const Control& u = plan.controls[i][p];
      in[i] = dynamics::MakeSegmentInput<Math>(u.thrust_n, u.load_factor, u.roll_rad, K);
      acc[i] = Acceleration(
          st[i], dynamics::Derivative<Math, double>(st[i].v, st[i].gamma, st[i].chi, in[i], K));
    }
    for (int q = 0; q < k && inside; ++q) {
      prev = st;
      acc_prev = acc;
      for (int i = 0; i < N; ++i) {
        st[i] = dynamics::Rk4Step<Math>(st[i], in[i], K, h);
        if (!dynamics::InsideModel(st[i].v, st[i].gamma, s.objective.limits.v_min_mps,
                                   s.objective.limits.gamma_max_rad)) {
          inside = false;
        }
        acc[i] = Acceleration(
            st[i], dynamics::Derivative<Math, double>(st[i].v, st[i].gamma, st[i].chi, in[i], K));
      }
      ++step;
      if (!inside) break;
      // How far each path can stray from its chord over this step: h^2/8 max|a|, with a
      // margin of 1.5 on the larger end value (the acceleration varies smoothly within a
      // step of a constant-control segment).
      for (int i = 0; i < N; ++i) {
        for (int j = i + 1; j < N; ++j) {
          const double dev =
              h * h / 8 * 1.5 * (std::max(acc[i], acc_prev[i]) + std::max(acc[j], acc_prev[j]));
          const double r0[3] = {prev[i].x - prev[j].x, prev[i].y - prev[j].y,
                                prev[i].z - prev[j].z};
          const double r1[3] = {st[i].x - st[j].x, st[i].y - st[j].y, st[i].z - st[j].z};
          const double dr[3] = {r1[0] - r0[0], r1[1] - r0[1], r1[2] - r0[2]};
          const double dd = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
          double t = dd > 0 ? -(r0[0] * dr[0] + r0[1] * dr[1] + r0[2] * dr[2]) / dd : 0;
          t = std::min(1.0, std::max(0.0, t));
          const double closest =
              std::hypot(r0[0] + t * dr[0], r0[1] + t * dr[1], r0[2] + t * dr[2]) - dev;
          // The distance along a chord is convex: its maximum is at an end.
          const double farthest =
              std::max(std::hypot(r0[0], r0[1], r0[2]), std::hypot(r1[0], r1[1], r1[2])) + dev;
          if (closest < min_d) {
            min_d = closest;
            c.min_pair_uavs[0] = s.uavs[i].id;
            c.min_pair_uavs[1] = s.uavs[j].id;
            c.min_pair_time_s = (static_cast<double>(step - 1) + t) * h;
          }
          max_d = std::max(max_d, farthest);
        }
      }
    }
  }
  c.min_pair_m = std::max(0.0, min_d);
  c.max_pair_m = max_d;
  const int m = s.centre_index;
  c.terminal_error_m.assign(N, 0);
  for (int i = 0; i < N; ++i) {
    const auto& r = s.uavs[i].target_offset_m;
    const double e =
        std::hypot(st[i].x - st[m].x - r[0], st[i].y - st[m].y - r[1], st[i].z - st[m].z - r[2]);
    c.terminal_error_m[i] = std::isfinite(e) ? e : std::numeric_limits<double>::max();
    c.max_terminal_error_m = std::max(c.max_terminal_error_m, c.terminal_error_m[i]);
  }
  c.terminal_velocity_error_mps.assign(N, 0);
  const std::array<double, 3> vm = VelocityVector(st[m]);
  for (int i = 0; i < N; ++i) {
    const std::array<double, 3> vi = VelocityVector(st[i]);
    const double e = std::hypot(vi[0] - vm[0], vi[1] - vm[1], vi[2] - vm[2]);
    c.terminal_velocity_error_mps[i] = std::isfinite(e) ? e : std::numeric_limits<double>::max();
    c.max_terminal_velocity_error_mps =
        std::max(c.max_terminal_velocity_error_mps, c.terminal_velocity_error_mps[i]);
  }
  if (!inside) {
    c.in_model = false;
    c.max_terminal_error_m = std::numeric_limits<double>::max();
    c.max_terminal_velocity_error_mps = std::numeric_limits<double>::max();
  }
  return c;
}

}  // namespace apiary
