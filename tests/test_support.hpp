// Helpers shared by the core tests: small hand-built scenarios.
#pragma once

#include <cmath>

#include "apiary/formation_problem.hpp"
#include "apiary/scenario.hpp"

namespace apiary::testing {

// Two UAVs, far apart, flying level; one segment whose length bounds allow long runs.
inline Scenario TwoUavScenario() {
  Scenario s;
  s.name = "two";
  s.d_safe_m = 5000;
  s.d_comm_m = 45000;
  UavSpec a, b;
  a.id = 1;
  a.initial = {0, 0, 0, 200, 0, M_PI / 2};
  a.target_offset_m = {0, 0, 0};
  b.id = 2;
  b.initial = {10000, 0, 0, 200, 0, M_PI / 2};
  b.target_offset_m = {10000, 0, 0};
  s.uavs = {a, b};
  s.centre_index = 0;
  s.cptd.segments = 1;
  s.cptd.dt_min_s = 1;
  s.cptd.dt_max_s = 1000;
  s.cptd.substeps = 200;
  return s;
}

// Thrust that balances drag at speed v (N).
inline double TrimThrust(const Scenario& s, double v) { return s.airframe.drag_factor() * v * v; }

// A decision vector with the same control (F, n, phi) for every UAV and segment.
inline Eigen::VectorXd UniformPlan(const FormationProblem& p, double F, double n, double phi,
                                   double dt) {
  Eigen::VectorXd x(p.dimension());
  for (int i = 0; i < p.scenario().num_uavs(); ++i) {
    for (int k = 0; k < p.scenario().cptd.segments; ++k) {
      x[p.index(i, k, 0)] = F;
      x[p.index(i, k, 1)] = n;
      x[p.index(i, k, 2)] = phi;
    }
  }
  x[p.dt_index()] = dt;
  return x;
}

}  // namespace apiary::testing
