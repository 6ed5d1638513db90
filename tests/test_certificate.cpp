// The certificate (a plan is true only on the accuracy reference) and the refinement stage
// (the least time on the accurate model).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "apiary/certificate.hpp"
#include "apiary/config.hpp"
#include "apiary/construct.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"
#include "apiary/refine.hpp"
#include "test_support.hpp"

namespace apiary {
namespace {

Scenario V5() {
  return LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/paper_v5.yaml");
}

// Two UAVs head-on on parallel tracks 3 m apart, d_safe = 5 m, a reference step of 0.1 s:
// they close at 400 m/s, 40 m per step, and pass each other half-way between two steps,
// where no grid point sees them (20.2 m apart at the nearest points).
Scenario HeadOn() {
  Scenario s = testing::TwoUavScenario();
  s.d_safe_m = 5;
  s.d_comm_m = 45000;
  s.uavs[0].initial = {0, 0, 0, 200, 0, M_PI / 2};
  s.uavs[1].initial = {3, 420, 0, 200, 0, -M_PI / 2};
  s.uavs[1].target_offset_m = {3, -420, 0};
  s.cptd.max_step_s = 0.1;
  s.cptd.reference_step_s = 0.1;
  return s;
}

TEST(Certificate, CatchesAPairThatCrossesBetweenTwoIntegrationPoints) {
  const Scenario s = HeadOn();
  const FormationProblem p(s, Kernel::kScalar);
  const Eigen::VectorXd x = testing::UniformPlan(p, testing::TrimThrust(s, 200), 1, 0, 2.1);
  // The grid alone never sees them closer than 20 m ...
  const Trajectory grid = p.Simulate(x, ReferenceSteps(s, 2.1));
  EXPECT_GT(grid.min_pair_distance_m, 20);
  // ... the certificate bounds the distance between the points and finds the 3 m pass.
  const Certificate c = Certify(s, x);
  EXPECT_EQ(c.steps_per_segment, 21);
  EXPECT_LT(c.min_pair_m, 3.01);
  EXPECT_GT(c.min_pair_m, 2.9);
  EXPECT_NEAR(c.min_pair_time_s, 1.05, 1e-6);
  EXPECT_FALSE(c.feasible());
  EXPECT_NE(c.failure(s).find("UAVs 1 and 2 come within"), std::string::npos) << c.failure(s);
}

// Two UAVs in place at T but on headings 0.01 rad apart: the paper's problem (free terminal
// velocities) is met; with matched velocities the certificate fails and says by how much.
TEST(Certificate, WithMatchedVelocitiesAFormationFlyingApartFails) {
  Scenario s = testing::TwoUavScenario();
  const double T = 30, v = 200, chi1 = M_PI / 2 + 0.01;
  s.uavs[1].initial.chi = chi1;
  s.uavs[1].target_offset_m = {10000 + v * T * std::cos(chi1), v * T * (std::sin(chi1) - 1), 0};
  s.velocity_tolerance_mps = 1;
  const FormationProblem p(s, Kernel::kScalar);
  const Eigen::VectorXd x = testing::UniformPlan(p, testing::TrimThrust(s, v), 1, 0, T);
  const Certificate free_c = Certify(s, x);
  EXPECT_TRUE(free_c.passed()) << free_c.failure(s);
  EXPECT_LT(free_c.max_terminal_error_m, 1e-6);
  const double dv = 2 * v * std::sin(0.005);  // ~2.0 m/s
  EXPECT_NEAR(free_c.max_terminal_velocity_error_mps, dv, 1e-6);
  s.terminal_velocity = TerminalVelocity::kMatch;
  const Certificate match_c = Certify(s, x);
  EXPECT_TRUE(match_c.feasible());
  EXPECT_FALSE(match_c.passed());
  EXPECT_NE(match_c.failure(s).find("terminal velocity error 1.99"), std::string::npos)
      << match_c.failure(s);
  s.velocity_tolerance_mps = 2.5;
  EXPECT_TRUE(Certify(s, x).passed());
}

TEST(Certificate, StepsPerSegmentAreTheFewestWithinTheBound) {
  EXPECT_EQ(StepsPerSegment(1.0, 0.1), 10);
  EXPECT_EQ(StepsPerSegment(1.05, 0.1), 11);
  EXPECT_EQ(StepsPerSegment(0.01, 0.1), 1);
}

// The global search on its coarse model (20 RK4 steps per segment, ~1 s steps) exploits its
// error: the plan it finds is centimetres from the V there and hundreds of metres on the
// reference (measured: 0.016 m vs 673 m). The certificate says so; the refinement on the
// accurate model turns it into a plan that passes.
TEST(Certificate, ACoarseOnlyPlanFailsAndItsRefinementPasses) {
  const Scenario s = V5();
  const FormationProblem p(s);
  SerialEvaluator ev;
  auto opt = MakeOptimizer("best", OptimizerSettings{}, p, 1);
  const RunResult r = Minimize(*opt, p, ev, Budget::Evaluations(54000), 1);
  ASSERT_LT(r.best.formation_error_m, 1.0);  // the V, in the search's own model
  const Certificate before = Certify(s, r.best_x);
  EXPECT_FALSE(before.passed());
  EXPECT_GT(before.max_terminal_error_m, 100)
      << "coarse " << r.best.formation_error_m << " m, reference " << before.max_terminal_error_m
      << " m";

  RefineSettings rs;
  rs.h_max_s = s.cptd.max_step_s;
  rs.polish_h_max_s = s.cptd.max_step_s / 2;
  const RefineResult a = Refine(s, r.best_x, rs);
  ASSERT_TRUE(a.improved) << a.status;
  const Certificate after = Certify(s, a.x);
  EXPECT_TRUE(after.passed()) << after.failure(s);
  EXPECT_LT(after.max_terminal_error_m, 0.05);
  EXPECT_LE(a.T_end, a.T_start);
  for (int j = 0; j < p.dimension(); ++j) {
    EXPECT_GE(a.x[j], p.lower()[j]) << j;
    EXPECT_LE(a.x[j], p.upper()[j]) << j;
  }
  // Deterministic: counts, never the clock, stop it.
  const RefineResult b = Refine(s, r.best_x, rs);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.lm_iterations, b.lm_iterations);
}

// The V5 with matched terminal velocities: the search (its J3 with the velocity term) finds
// the basin, the refinement meets the velocities exactly and lowers T, the certificate
// passes with every UAV's velocity within the tolerance of the centre's.
TEST(Refine, MatchedTerminalVelocitiesAreMetAndCertified) {
  const Scenario s =
      LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/paper_v5_match.yaml");
  ASSERT_EQ(s.terminal_velocity, TerminalVelocity::kMatch);
  const FormationProblem p(s);
  SerialEvaluator ev;
  auto opt = MakeOptimizer("best", OptimizerSettings{}, p, 1);
  const RunResult r = Minimize(*opt, p, ev, Budget::Evaluations(54000), 1);
  const RefineResult a = Refine(s, r.best_x, RefineSettingsFor(s));
  ASSERT_TRUE(a.improved) << a.status;
  EXPECT_LT(a.max_velocity_error_mps, 0.01);
  const Certificate c = Certify(s, a.x);
  EXPECT_TRUE(c.passed()) << c.failure(s);
  EXPECT_LT(c.max_terminal_velocity_error_mps, s.velocity_tolerance_mps);
  EXPECT_LT(c.max_terminal_error_m, s.formation_tolerance_m);
  // Holding after arrival (trimmed straight flight, as the agents fly it) for 300 s: the
  // formation keeps its shape to the velocity error; the paper's plan (free velocities)
  // would not.
  auto holding_error = [&](const Scenario& sc, const Eigen::VectorXd& x) {
    const FormationProblem fp(sc, Kernel::kScalar);
    const Trajectory tr = fp.Simulate(x, ReferenceSteps(sc, x[x.size() - 1]));
    std::vector<UavState> st;
    for (const auto& u : tr.states) st.push_back(u.back());
    const Airframe& af = sc.airframe;
    double worst = 0;
    for (int step = 0; step < 3000; ++step) {
      for (UavState& q : st) {
        const Control trim{af.drag_factor() * q.v * q.v + af.weight_n * std::sin(q.gamma),
                           std::cos(q.gamma), 0};
        q = Rk4Step(q, trim, af, 0.1);
      }
      const UavState& m = st[sc.centre_index];
      for (int i = 0; i < sc.num_uavs(); ++i) {
        const auto& off = sc.uavs[i].target_offset_m;
        worst = std::max(worst, std::hypot(st[i].x - m.x - off[0], st[i].y - m.y - off[1],
                                           st[i].z - m.z - off[2]));
      }
    }
    return worst;
  };
  const double held = holding_error(s, a.x);
  EXPECT_LT(held, s.formation_tolerance_m + 300 * c.max_terminal_velocity_error_mps + 0.1);
  Scenario paper = s;
  paper.terminal_velocity = TerminalVelocity::kFree;
  const RefineResult f = Refine(paper, r.best_x, RefineSettingsFor(paper));
  ASSERT_TRUE(f.improved) << f.status;
  const double held_free = holding_error(paper, f.x);
  EXPECT_GT(held_free, 1000);
  std::printf(
      "300 s of holding after arrival: formation error %.3g m (matched velocities, T = "
      "%.2f s), %.0f m (free, T = %.2f s)\n",
      held, a.T_end, held_free, f.T_end);
}

TEST(Refine, NeverReturnsWorseThanItsStart) {
  const Scenario s = V5();
  const FormationProblem p(s);
  // Full thrust and the largest load factor: the rollout leaves the model within seconds.
  Eigen::VectorXd x = testing::UniformPlan(p, 200000, 20, 0, 50);
  RefineSettings rs;
  rs.max_lm_total = 50;
  rs.max_lm_start_repair = 20;
  const RefineResult r = Refine(s, x, rs);
  if (!r.improved) {
    EXPECT_EQ(r.x, x);
  } else {
    EXPECT_TRUE(Certify(s, r.x).feasible());
  }
}

Scenario Wedge20Grid() {
  return LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/wedge20_grid.yaml");
}

// Every UAV's terminal error on the construction's own grid is what the solves converged
// to; the certificate is on the reference. A constructed start is not a plan yet (the pairs
// are left to the refinement), but every UAV must be close to its place.
TEST(Construct, PlacesEveryUavOfA20UavSwarmAndDoesNotDependOnTheThreads) {
  const Scenario s = Wedge20Grid();
  ConstructSettings cs;
  cs.threads = 1;
  const ConstructResult a = Construct(s, cs);
  ASSERT_TRUE(a.found) << a.status;
  ASSERT_EQ(a.x.size(), s.dimension());
  EXPECT_GE(a.x[s.dimension() - 1], a.dt_min_s);
  const Certificate c = Certify(s, a.x);
  EXPECT_TRUE(c.in_model);
  EXPECT_TRUE(c.controls_in_bounds);
  EXPECT_LT(c.max_terminal_error_m, 20.0);  // the construction grid (0.5 s) against 0.0125 s
  cs.threads = 2;
  const ConstructResult b = Construct(s, cs);
  EXPECT_EQ(a.x, b.x);  // bit for bit
  EXPECT_EQ(a.lm_iterations, b.lm_iterations);
}

TEST(Construct, ItsSeedMovesThePlacementAndTheStartIsStillFound) {
  const Scenario s = Wedge20Grid();
  ConstructSettings cs;
  cs.threads = 2;
  cs.seed = 0;
  const ConstructResult a = Construct(s, cs);
  cs.seed = 7;
  const ConstructResult b = Construct(s, cs);
  const ConstructResult b2 = Construct(s, cs);
  ASSERT_TRUE(a.found && b.found) << a.status << " " << b.status;
  EXPECT_NE(a.x, b.x);
  EXPECT_EQ(b.x, b2.x);
}

// The refinement repairs the constructed start's pairs and lowers its T; its rollouts on 2
// threads give the same plan bit for bit.
TEST(Construct, RefinedItPassesTheCertificateOnOneOrTwoThreads) {
  const Scenario s = Wedge20Grid();
  ConstructSettings cs;
  cs.threads = 2;
  const ConstructResult c = Construct(s, cs);
  ASSERT_TRUE(c.found) << c.status;
  RefineSettings rs = RefineSettingsFor(s);
  rs.threads = 1;
  const RefineResult r1 = Refine(s, c.x, rs);
  rs.threads = 2;
  const RefineResult r2 = Refine(s, c.x, rs);
  ASSERT_TRUE(r1.improved) << r1.status;
  EXPECT_EQ(r1.x, r2.x);
  EXPECT_LT(r1.T_end, r1.T_start);
  const Certificate cert = Certify(s, r1.x);
  EXPECT_TRUE(cert.passed()) << cert.failure(s);
}

// Matched terminal velocities at 20 UAVs: every UAV is constructed for its place and the
// common velocity (the start's heading, +y at 200 m/s here), then refined and certified.
TEST(Construct, WithMatchedVelocitiesEveryUavEndsWithTheCommonVelocity) {
  Scenario s = Wedge20Grid();
  s.terminal_velocity = TerminalVelocity::kMatch;
  ConstructSettings cs;
  cs.threads = 2;
  const ConstructResult c = Construct(s, cs);
  ASSERT_TRUE(c.found) << c.status;
  EXPECT_NEAR(c.velocity_goal_mps[0], 0, 1e-9);
  EXPECT_NEAR(c.velocity_goal_mps[1], 200, 1e-9);
  EXPECT_LT(Certify(s, c.x).max_terminal_velocity_error_mps, 2.0);  // its own 0.5 s grid
  RefineSettings rs = RefineSettingsFor(s);
  rs.threads = 2;
  const RefineResult r = Refine(s, c.x, rs);
  ASSERT_TRUE(r.improved) << r.status;
  const Certificate cert = Certify(s, r.x);
  EXPECT_TRUE(cert.passed()) << cert.failure(s);
  EXPECT_LT(cert.max_terminal_velocity_error_mps, 0.01);
}

// With no dt_p at which every UAV can reach its place (here: T <= 6 s for moves of
// kilometres), the construction says so and hands on every UAV's trim, deterministically.
TEST(Construct, AnUnreachableFormationIsReportedNotFound) {
  Scenario s = Wedge20Grid();
  s.cptd.dt_max_s = 1.2;
  ConstructSettings cs;
  cs.threads = 2;
  const ConstructResult a = Construct(s, cs);
  EXPECT_FALSE(a.found);
  EXPECT_EQ(a.status, "no_dt");
  ASSERT_EQ(a.x.size(), s.dimension());
  EXPECT_EQ(a.x[s.dimension() - 1], 1.2);
  EXPECT_FALSE(Certify(s, a.x).passed());
}

}  // namespace
}  // namespace apiary
