// The point-mass model and its RK4 integration against closed forms.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

#include "apiary/formation_problem.hpp"
#include "apiary/model.hpp"
#include "test_support.hpp"

namespace apiary {
namespace {

// The one model instantiated with an automatic-differentiation scalar: the same value as
// with double, and a derivative that matches central differences.
TEST(Dynamics, TheTemplatedStepGivesExactDerivativesWithAutoDiff) {
  using Ad = Eigen::AutoDiffScalar<Eigen::Vector3d>;  // d/d(F, n, phi)
  const Airframe a;
  const UavState s0{0, 0, 0, 180, 0.1, 0.3};
  const Control u{4000, 1.3, 0.4};
  const double h = 0.5;
  auto step_of = [&](const Control& c) {
    UavState s = s0;
    for (int k = 0; k < 10; ++k) s = Rk4Step(s, c, a, h);
    return s;
  };
  const dynamics::Constants<double> kd = a.constants();
  const dynamics::Constants<Ad> k{Ad(kd.g), Ad(kd.drag_over_w), Ad(kd.inv_weight)};
  const auto in = dynamics::MakeSegmentInput<dynamics::StdMath<Ad>>(
      Ad(u.thrust_n, 3, 0), Ad(u.load_factor, 3, 1), Ad(u.roll_rad, 3, 2), k);
  dynamics::State<Ad> s{Ad(s0.x), Ad(s0.y), Ad(s0.z), Ad(s0.v), Ad(s0.gamma), Ad(s0.chi)};
  for (auto* c : {&s.x, &s.y, &s.z, &s.v, &s.gamma, &s.chi})
    c->derivatives() = Eigen::Vector3d::Zero();
  for (int i = 0; i < 10; ++i) s = dynamics::Rk4Step<dynamics::StdMath<Ad>>(s, in, k, Ad(h));
  const UavState ref = step_of(u);
  EXPECT_DOUBLE_EQ(s.x.value(), ref.x);
  EXPECT_DOUBLE_EQ(s.chi.value(), ref.chi);
  const double steps[3] = {1.0, 1e-5, 1e-6};
  for (int j = 0; j < 3; ++j) {
    Control up = u, dn = u;
    double* pu = j == 0 ? &up.thrust_n : j == 1 ? &up.load_factor : &up.roll_rad;
    double* pd = j == 0 ? &dn.thrust_n : j == 1 ? &dn.load_factor : &dn.roll_rad;
    *pu += steps[j];
    *pd -= steps[j];
    const double fd = (step_of(up).x - step_of(dn).x) / (2 * steps[j]);
    EXPECT_NEAR(s.x.derivatives()[j], fd, 1e-5 * std::max(1.0, std::abs(fd))) << j;
  }
}

TEST(Dynamics, SteadyLevelFlightKeepsSpeedAltitudeAndHeading) {
  const Scenario s = testing::TwoUavScenario();
  const FormationProblem p(s);
  const double v = 200, T = 300;
  const Trajectory tr = p.Simulate(testing::UniformPlan(p, testing::TrimThrust(s, v), 1.0, 0.0, T));
  const UavState& end = tr.states[0].back();
  EXPECT_NEAR(end.v, v, 1e-9);
  EXPECT_NEAR(end.z, 0, 1e-9);
  EXPECT_NEAR(end.gamma, 0, 1e-12);
  EXPECT_NEAR(end.chi, M_PI / 2, 1e-12);
  EXPECT_NEAR(end.x, 0, 1e-6);
  EXPECT_NEAR(end.y, v * T, 1e-6);
  EXPECT_DOUBLE_EQ(tr.time_s.back(), T);
}

TEST(Dynamics, LevelCoordinatedTurnHasTheClosedFormRate) {
  // n cos(phi) = 1 keeps gamma = 0; F = D keeps v; chi' = g sqrt(n^2 - 1) / v.
  Scenario s = testing::TwoUavScenario();
  const double v = 200, n = 2.0, phi = std::acos(1.0 / n), T = 60;
  s.cptd.substeps = 2000;
  const FormationProblem p(s);
  const Trajectory tr = p.Simulate(testing::UniformPlan(p, testing::TrimThrust(s, v), n, phi, T));
  const double omega = s.airframe.gravity_mps2 * std::sqrt(n * n - 1) / v;
  const UavState& end = tr.states[0].back();
  EXPECT_NEAR(end.chi, M_PI / 2 + omega * T, 1e-9);
  EXPECT_NEAR(end.v, v, 1e-9);
  EXPECT_NEAR(end.gamma, 0, 1e-12);
  // On the circle of radius v / omega around the turn centre (-v / omega, 0).
  const double R = v / omega;
  EXPECT_NEAR(std::hypot(end.x + R, end.y), R, 1e-6);
  EXPECT_NEAR(end.x, -R + R * std::cos(omega * T), 1e-6);
}

TEST(Dynamics, SteadyClimbAtConstantFlightPathAngle) {
  // F = D + W sin(gamma) and n cos(phi) = cos(gamma): v and gamma constant, z' = v sin(gamma).
  Scenario s = testing::TwoUavScenario();
  const double v = 200, gamma = 0.2, T = 50;
  s.uavs[0].initial.gamma = gamma;
  s.uavs[1].initial.gamma = gamma;
  const FormationProblem p(s);
  const double F = testing::TrimThrust(s, v) + s.airframe.weight_n * std::sin(gamma);
  const Trajectory tr = p.Simulate(testing::UniformPlan(p, F, std::cos(gamma), 0.0, T));
  const UavState& end = tr.states[0].back();
  EXPECT_NEAR(end.v, v, 1e-9);
  EXPECT_NEAR(end.gamma, gamma, 1e-12);
  EXPECT_NEAR(end.z, v * std::sin(gamma) * T, 1e-6);
  EXPECT_NEAR(end.y, v * std::cos(gamma) * T, 1e-6);
}

TEST(Dynamics, WithoutDragOrThrustTotalEnergyIsConserved) {
  // d/dt (v^2 / 2g + z) = v (F - D) / W = 0 when F = D = 0; lift does no work.
  Airframe a;
  a.drag_coefficient = 0;
  UavState s{0, 0, 1000, 150, 0.3, 0.0};
  const Control u{0.0, 1.5, 0.4};
  const double e0 = s.v * s.v / (2 * a.gravity_mps2) + s.z;
  for (int k = 0; k < 2000; ++k) s = Rk4Step(s, u, a, 0.01);
  const double e1 = s.v * s.v / (2 * a.gravity_mps2) + s.z;
  EXPECT_NEAR(e1, e0, 1e-7 * e0);
  EXPECT_GT(std::abs(s.gamma - 0.3), 0.1);  // the manoeuvre did something
}

TEST(Dynamics, Rk4ConvergesAtFourthOrder) {
  Scenario s = testing::TwoUavScenario();
  const double v = 200;
  auto end_state = [&](int substeps) {
    Scenario t = s;
    t.cptd.substeps = substeps;
    const FormationProblem p(t);
    // A climbing, accelerating, banked manoeuvre: every state variable changes.
    return p.Simulate(testing::UniformPlan(p, 1.5 * testing::TrimThrust(s, v), 1.3, 0.4, 40))
        .states[0]
        .back();
  };
  const UavState ref = end_state(8192);
  auto err = [&](int substeps) {
    const UavState e = end_state(substeps);
    return std::hypot(e.x - ref.x, e.y - ref.y, e.z - ref.z);
  };
  const double e1 = err(64), e2 = err(128), e3 = err(256);
  const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
  EXPECT_NEAR(order1, 4.0, 0.3) << e1 << " " << e2;
  EXPECT_NEAR(order2, 4.0, 0.3) << e2 << " " << e3;
}

TEST(Dynamics, DerivativeMatchesTheEquations) {
  const Airframe a;
  const UavState s{1, 2, 3, 180, 0.1, 0.7};
  const Control u{30000, 2.5, 0.3};
  const UavState d = StateDerivative(s, u, a);
  const double g = a.gravity_mps2, D = 0.5 * 1.29 * 21.5 * 0.08 * 180 * 180;
  EXPECT_DOUBLE_EQ(d.v, g * ((30000 - D) / 5000 - std::sin(0.1)));
  EXPECT_DOUBLE_EQ(d.gamma, g / 180 * (2.5 * std::cos(0.3) - std::cos(0.1)));
  EXPECT_DOUBLE_EQ(d.chi, g * 2.5 * std::sin(0.3) / (180 * std::cos(0.1)));
  EXPECT_DOUBLE_EQ(d.x, 180 * std::cos(0.1) * std::cos(0.7));
  EXPECT_DOUBLE_EQ(d.y, 180 * std::cos(0.1) * std::sin(0.7));
  EXPECT_DOUBLE_EQ(d.z, 180 * std::sin(0.1));
}

}  // namespace
}  // namespace apiary
