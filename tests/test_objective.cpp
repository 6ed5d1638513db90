// Objective parts on hand-built cases, and finiteness over the whole box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "apiary/formation_problem.hpp"
#include "apiary/rng.hpp"
#include "test_support.hpp"

namespace apiary {
namespace {

TEST(Objective, TwoUavsPassingInsideDSafeGiveTheClosedFormJ1) {
  // A flies +y from the origin; B flies -y on a parallel track offset by a < d_safe.
  // With u = Y0 - 2 v t, d = sqrt(a^2 + u^2) and the breach lasts while |u| < b,
  // b = sqrt(d_safe^2 - a^2):  integral (d_safe - d) dt = (b d_safe - a^2 ln((b + d_safe) / a)) /
  // (2 v).
  Scenario s = testing::TwoUavScenario();
  const double v = 200, a = 2000, Y0 = 20000, ds = s.d_safe_m;
  s.uavs[1].initial = {a, Y0, 0, v, 0, -M_PI / 2};
  s.cptd.substeps = 20000;
  const FormationProblem p(s);
  const double T = 100;  // they meet at t = 50 s; the breach lasts 2 b / (2 v) ~ 23 s
  const Objective o =
      p.Evaluate(testing::UniformPlan(p, testing::TrimThrust(s, v), 1, 0, T).data());
  const double b = std::sqrt(ds * ds - a * a);
  const double expected_m_s = (b * ds - a * a * std::log((b + ds) / a)) / (2 * v);
  EXPECT_TRUE(o.in_model);
  EXPECT_NEAR(o.J1, expected_m_s / s.objective.length_unit_m, 1e-6 * expected_m_s / 1000);
  EXPECT_EQ(o.J2, 0);
  EXPECT_DOUBLE_EQ(o.T, T);
  EXPECT_GT(o.J, s.objective.sigma1 * o.J1);
}

TEST(Objective, ParallelFlightBeyondDCommGivesJ2OfExcessTimesDuration) {
  Scenario s = testing::TwoUavScenario();
  s.uavs[1].initial.x = 50000;  // 5 km beyond d_comm, for the whole manoeuvre
  const FormationProblem p(s);
  const double T = 120;
  const Objective o =
      p.Evaluate(testing::UniformPlan(p, testing::TrimThrust(s, 200), 1, 0, T).data());
  EXPECT_NEAR(o.J2, 5.0 * T, 1e-9);  // km * s
  EXPECT_EQ(o.J1, 0);
}

TEST(Objective, FormationAlreadyAtItsTargetHasZeroJ3) {
  Scenario s = testing::TwoUavScenario();
  const FormationProblem p(s);
  const Objective o =
      p.Evaluate(testing::UniformPlan(p, testing::TrimThrust(s, 200), 1, 0, 80).data());
  EXPECT_NEAR(o.J3, 0, 1e-18);
  EXPECT_NEAR(o.formation_error_m, 0, 1e-6);
  EXPECT_TRUE(o.feasible());
  EXPECT_NEAR(o.J, 80, 1e-9);  // J = T when every penalty is zero
}

TEST(Objective, J3IsTheSquaredOffsetErrorInLengthUnits) {
  Scenario s = testing::TwoUavScenario();
  s.uavs[1].target_offset_m = {13000, 4000, 0};  // the pair stays at (10000, 0, 0)
  const FormationProblem p(s);
  const Objective o =
      p.Evaluate(testing::UniformPlan(p, testing::TrimThrust(s, 200), 1, 0, 30).data());
  EXPECT_NEAR(o.J3, 3.0 * 3.0 + 4.0 * 4.0, 1e-9);  // km^2
  EXPECT_NEAR(o.formation_error_m, 5000, 1e-6);
  EXPECT_NEAR(o.J, s.objective.sigma3 * 25 + 30, 1e-3);
}

// Matched terminal velocities (scenario.hpp): J3 gains |tau (V_i - V_m)|^2 in length units,
// nothing else changes. Two UAVs on trims whose headings differ by 0.1 rad.
TEST(Objective, MatchedTerminalVelocitiesAddTauDvSquaredToJ3) {
  Scenario s = testing::TwoUavScenario();
  s.uavs[1].initial.chi = M_PI / 2 + 0.1;
  const FormationProblem free_p(s);
  s.terminal_velocity = TerminalVelocity::kMatch;
  s.objective.velocity_weight_s = 10;
  const FormationProblem match_p(s);
  const Eigen::VectorXd x = testing::UniformPlan(free_p, testing::TrimThrust(s, 200), 1, 0, 30);
  const Objective a = free_p.Evaluate(x.data()), b = match_p.Evaluate(x.data());
  const double dv = 2 * 200 * std::sin(0.05);  // |V_1 - V_0| (m/s): both keep 200 m/s
  const double term = std::pow(10 * dv / s.objective.length_unit_m, 2);
  EXPECT_NEAR(b.J3 - a.J3, term, 1e-6 * term);
  EXPECT_NEAR(b.J - a.J, s.objective.sigma3 * (b.J3 - a.J3), 1e-6 * b.J);
  EXPECT_EQ(a.formation_error_m, b.formation_error_m);
  EXPECT_EQ(a.J1, b.J1);
}

TEST(Objective, LeavingTheModelGetsTheFlatPenalty) {
  Scenario s = testing::TwoUavScenario();
  const FormationProblem p(s);
  // n = 20 pulls gamma past the limit within a second.
  const Objective o = p.Evaluate(testing::UniformPlan(p, 1000, 20, 0, 100).data());
  EXPECT_FALSE(o.in_model);
  EXPECT_FALSE(o.feasible());
  EXPECT_LT(o.time_in_model_s, 5);
  EXPECT_EQ(o.J, s.objective.nonphysical_penalty);
}

TEST(Objective, GradedPenaltyFallsWithTimeInsideTheModel) {
  Scenario s = testing::TwoUavScenario();
  s.objective.nonphysical_mode = NonphysicalMode::kGraded;
  const FormationProblem p(s);
  const Objective early = p.Evaluate(testing::UniformPlan(p, 1000, 20, 0, 100).data());
  const Objective late = p.Evaluate(testing::UniformPlan(p, 1000, 3, 0, 100).data());
  ASSERT_FALSE(early.in_model);
  ASSERT_FALSE(late.in_model);
  ASSERT_GT(late.time_in_model_s, early.time_in_model_s);
  EXPECT_LT(late.J, early.J);
  EXPECT_GE(late.J, s.objective.nonphysical_penalty);
}

TEST(Objective, GradedPenaltyIsMonotoneAndHasNoPlateaus) {
  // Same T for all: the longer a rollout stays inside the model, the less it costs, and
  // the exit time is interpolated within the failing step, so J varies continuously.
  for (Kernel k : {Kernel::kScalar, FastestKernel()}) {
    Scenario s = testing::TwoUavScenario();
    s.cptd.segments = 5;
    s.cptd.substeps = 20;
    s.cptd.dt_max_s = 100;
    s.objective.nonphysical_mode = NonphysicalMode::kGraded;
    const FormationProblem p(s, k);
    std::vector<std::pair<double, double>> tj;  // (time inside, J)
    std::set<int> steps;
    for (int m = 0; m <= 400; ++m) {
      const double n = 2.0 + 18.0 * m / 400.0;  // pull-ups of growing load factor
      const Objective o = p.Evaluate(testing::UniformPlan(p, 20000, n, 0.1, 40).data());
      ASSERT_FALSE(o.in_model) << n;
      ASSERT_TRUE(std::isfinite(o.J));
      ASSERT_GE(o.J, s.objective.nonphysical_penalty);
      ASSERT_LE(o.J, 2 * s.objective.nonphysical_penalty);
      tj.emplace_back(o.time_in_model_s, o.J);
      steps.insert(static_cast<int>(o.time_in_model_s / (40.0 / 20)));
    }
    std::sort(tj.begin(), tj.end());
    for (std::size_t i = 1; i < tj.size(); ++i) EXPECT_LE(tj[i].second, tj[i - 1].second) << i;
    std::set<double> distinct;
    for (const auto& [t, J] : tj) distinct.insert(J);
    EXPECT_GT(distinct.size(), 3 * steps.size()) << "graded J should vary within a step";
  }
}

TEST(Objective, EveryCandidateInsideTheBoundsHasAFiniteCost) {
  Scenario s = testing::TwoUavScenario();
  s.cptd.segments = 5;
  s.cptd.substeps = 20;
  s.cptd.dt_max_s = 100;
  const FormationProblem p(s);
  Rng rng(3);
  Eigen::VectorXd x(p.dimension());
  int left = 0;
  for (int c = 0; c < 3000; ++c) {
    for (int j = 0; j < p.dimension(); ++j) {
      // Mix interior points with points on the faces of the box.
      const double u = rng.Uniform();
      x[j] = u < 0.1   ? p.lower()[j]
             : u > 0.9 ? p.upper()[j]
                       : rng.Uniform(p.lower()[j], p.upper()[j]);
    }
    const Objective o = p.Evaluate(x.data());
    ASSERT_TRUE(std::isfinite(o.J) && std::isfinite(o.J1) && std::isfinite(o.J2) &&
                std::isfinite(o.J3) && std::isfinite(o.T) && std::isfinite(o.formation_error_m))
        << "candidate " << c;
    left += o.in_model ? 0 : 1;
  }
  EXPECT_GT(left, 0);  // the sample did exercise the non-physical path
}

TEST(Objective, DecodeAndEncodeAreInverse) {
  Scenario s = testing::TwoUavScenario();
  s.cptd.segments = 3;
  const FormationProblem p(s);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(p.dimension(), 1, 50);
  const ControlPlan plan = p.Decode(x);
  EXPECT_EQ(plan.controls.size(), 2u);
  EXPECT_EQ(plan.controls[1].size(), 3u);
  EXPECT_EQ(plan.controls[1][2].roll_rad, x[p.index(1, 2, 2)]);
  EXPECT_EQ(plan.dt_p_s, x[p.dimension() - 1]);
  EXPECT_DOUBLE_EQ(plan.duration_s(), 3 * x[p.dimension() - 1]);
  EXPECT_EQ(p.Encode(plan), x);
  EXPECT_THROW(p.Decode(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(Objective, SimulateAgreesWithEvaluate) {
  Scenario s = testing::TwoUavScenario();
  s.uavs[1].initial = {2000, 20000, 0, 200, 0, -M_PI / 2};
  const FormationProblem p(s);
  const Eigen::VectorXd x = testing::UniformPlan(p, testing::TrimThrust(s, 200), 1.0, 0.0, 150);
  const Objective a = p.Evaluate(x.data());
  const Trajectory t = p.Simulate(x);
  EXPECT_EQ(a.J, t.objective.J);
  EXPECT_EQ(a.J1, t.objective.J1);
  EXPECT_EQ(t.time_s.size(), 201u);
  EXPECT_LT(t.min_pair_distance_m, s.d_safe_m);
}

}  // namespace
}  // namespace apiary
