// The service roles without a network: what the worker answers, how the planner reads a
// formation request, the demo's verdict and the station's lines.
#include <gtest/gtest.h>

#include "apiary/config.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary/rng.hpp"
#include "demo.hpp"
#include "planner.hpp"
#include "station.hpp"
#include "tracker.hpp"
#include "worker.hpp"

namespace apiary::service {
namespace {

using namespace apiary::dds;

Scenario V5() {
  return LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/paper_v5.yaml");
}

msg::EvalBatch_ BatchOf(const FormationProblem& p, std::uint32_t job, int count) {
  msg::EvalBatch_ b;
  b.job_id(job);
  b.batch_id(4);
  b.first_index(10);
  b.count(static_cast<std::uint32_t>(count));
  b.dimension(static_cast<std::uint32_t>(p.dimension()));
  std::vector<double> c;
  for (int k = 0; k < count; ++k) {
    for (int j = 0; j < p.dimension(); ++j) {
      c.push_back(p.lower()[j] + (p.upper()[j] - p.lower()[j]) * (0.3 + 0.1 * k));
    }
  }
  b.candidates(c);
  return b;
}

TEST(WorkerRole, EvaluatesABatchExactlyAsTheCoreDoes) {
  Worker w({"w1", 0, "loopback", "", 1, ""});
  const Scenario s = V5();
  ASSERT_TRUE(w.OnProblem(ProblemToMsg(s, 77, Kernel::kScalar)));
  EXPECT_EQ(w.job_id(), 77u);
  const FormationProblem p(s, Kernel::kScalar);
  const auto r = w.OnBatch(BatchOf(p, 77, 3));
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->worker(), "w1");
  EXPECT_EQ(r->batch_id(), 4u);
  EXPECT_EQ(r->first_index(), 10u);
  EXPECT_EQ(CheckResult(*r), "");
  const msg::EvalBatch_ b = BatchOf(p, 77, 3);
  for (int k = 0; k < 3; ++k) {
    const Objective want = p.Evaluate(b.candidates().data() + k * p.dimension());
    EXPECT_EQ(ResultAt(*r, k).J, want.J);
  }
  EXPECT_EQ(w.evaluated(), 3u);
}

TEST(WorkerRole, RejectsAndCountsBadSamples) {
  Worker w({"w1", 0, "loopback", "", 1, ""});
  const Scenario s = V5();
  const FormationProblem p(s, Kernel::kScalar);
  EXPECT_FALSE(w.OnBatch(BatchOf(p, 77, 1)).has_value());  // no problem held yet
  msg::EvalProblem_ bad = ProblemToMsg(s, 78, Kernel::kScalar);
  bad.d_safe_m(-1);
  EXPECT_FALSE(w.OnProblem(bad));
  ASSERT_TRUE(w.OnProblem(ProblemToMsg(s, 79, Kernel::kScalar)));
  EXPECT_FALSE(w.OnBatch(BatchOf(p, 78, 1)).has_value());  // another job's batch
  EXPECT_EQ(w.rejected(), 3u);
  EXPECT_EQ(w.Announcement(0).rejected_samples(), 3u);
  EXPECT_THROW(Worker({"bad name", 0, "loopback", "", 1, ""}), std::invalid_argument);
}

TEST(PlannerRole, AppliesAValidRequestAndNamesTheRuleOfABadOne) {
  const Scenario base = V5();  // d_safe 5000 m, d_comm 45000 m
  msg::FormationRequest_ r;
  Scenario s = base;
  r.d_safe_m(6000);
  EXPECT_EQ(ApplyFormationRequest(r, s), "");
  EXPECT_EQ(s.d_safe_m, 6000);
  s = base;
  r.target_offsets_m({1, 2, 3});
  EXPECT_EQ(ApplyFormationRequest(r, s),
            "target_offsets_m has 3 values: must have 3 per UAV (15) or none");
  s = base;
  r.target_offsets_m({});
  r.d_comm_m(5500);
  EXPECT_EQ(ApplyFormationRequest(r, s),
            "constraints.d_comm_m = 5500: must be > constraints.d_safe_m = 6000");
  s = base;
  r.d_comm_m(0);
  r.optimizer("de");
  EXPECT_EQ(ApplyFormationRequest(r, s), "optimizer = 'de': not a known optimizer");
}

TEST(PlannerRole, RequestsCannotLoosenTheSeparationOrExceedTheBudgetLimit) {
  const Scenario base = V5();
  msg::FormationRequest_ r;
  Scenario s = base;
  r.d_safe_m(1);  // the forged request of issue 12
  EXPECT_EQ(ApplyFormationRequest(r, s),
            "d_safe_m = 1: must be >= the scenario's 5000 m (a request may tighten the "
            "separation, never loosen it)");
  EXPECT_EQ(s.d_safe_m, base.d_safe_m);
  r.d_safe_m(0);
  r.d_comm_m(1e9);
  EXPECT_EQ(ApplyFormationRequest(r, s),
            "d_comm_m = 1000000000: must be <= the scenario's 45000 m (a request may tighten "
            "the range, never loosen it)");
  r.d_comm_m(0);
  r.budget_evaluations(1'000'000'000'000ULL);
  RequestLimits limits;
  limits.max_evaluations = 2'000'000;
  EXPECT_EQ(ApplyFormationRequest(r, s, limits),
            "budget_evaluations = 1000000000000: must be <= this planner's limit of 2000000 "
            "(--max-request-evals)");
  r.budget_evaluations(2'000'000);
  EXPECT_EQ(ApplyFormationRequest(r, s, limits), "");
}

TEST(DemoRole, SucceedsOnlyWhenEveryAgentArrivedWithoutBreach) {
  DemoOutcome o;
  o.num_uavs = 2;
  EXPECT_FALSE(o.ok());  // no plan
  o.done = msg::PlannerStatus_{};
  o.arrived[1] = msg::AgentReport_{};
  EXPECT_FALSE(o.ok());  // one agent missing
  o.arrived[2] = msg::AgentReport_{};
  EXPECT_TRUE(o.ok());
  o.breaches.push_back(msg::AgentReport_{});
  EXPECT_FALSE(o.ok());
}

// With matched terminal velocities the true terminal velocity difference is part of the
// verdict; with free ones (the paper's) it is reported only.
TEST(DemoRole, WithMatchedVelocitiesTheTrueVelocityErrorMustBeWithinTheTolerance) {
  DemoOutcome o;
  o.num_uavs = 2;
  o.done = msg::PlannerStatus_{};
  o.arrived[1] = msg::AgentReport_{};
  o.arrived[2] = msg::AgentReport_{};
  o.true_velocity_error_mps = {{1, 0.0}, {2, 3.5}};
  EXPECT_TRUE(o.ok());
  o.velocity_match = true;
  o.velocity_tolerance_mps = 1;
  EXPECT_FALSE(o.ok());
  o.true_velocity_error_mps[2] = 0.2;
  EXPECT_TRUE(o.ok());
}

TEST(PlannerTracker, PredictsAFlyingUavAlongItsPlanAndSmoothsTheNoise) {
  const Scenario s = V5();
  const std::vector<Control> u(5, {60000, 1.2, 0.2});
  const TimedPlan plan{11, 0.0, 12.0, u};
  // The truth: UAV index 1 flies the plan from t = 0.
  UavFlight truth(s, 1, s.uavs[1].initial, -5.0);
  truth.Schedule(plan);
  StateTracker exact(s, 10.0), noisy(s, 10.0);
  exact.AddPlan(1, plan);
  noisy.AddPlan(1, plan);
  Rng rng(5);
  double next = -5.0;
  truth.AdvanceTo(30.0, [&](double t, const UavState& x) {
    if (t + 1e-9 < next) return;
    next += 0.1;
    const bool flying = truth.active() != nullptr;
    exact.Add(1, {t, x, flying ? 11u : 0u, flying});
    UavState z = x;
    z.x += 10 * rng.Normal();
    z.y += 10 * rng.Normal();
    z.z += 10 * rng.Normal();
    noisy.Add(1, {t, z, flying ? 11u : 0u, flying});
  });
  UavFlight ahead = truth;
  ahead.AdvanceExactlyTo(45.0);
  const UavState want = ahead.state();
  const UavState got = exact.Predict(1, 45.0);
  EXPECT_LT(std::hypot(got.x - want.x, got.y - want.y, got.z - want.z), 1e-6);
  const UavState est = noisy.Predict(1, 45.0);
  // 10 m of noise per axis, 100 samples: a few metres (one sample alone: ~17 m).
  EXPECT_LT(std::hypot(est.x - want.x, est.y - want.y, est.z - want.z), 8.0);
  // A plan this planner did not send: no prediction.
  StateTracker stranger(s, 10.0);
  stranger.Add(1, {30.0, want, 99, true});
  EXPECT_THROW(stranger.Predict(1, 40.0), std::runtime_error);
}

TEST(StationRole, LinesNameThePhaseAndTheMessage) {
  msg::PlannerStatus_ s;
  s.job_id(3);
  s.phase(kDone);
  s.message("plan 3 published");
  const std::string line = FormatStatus(s);
  EXPECT_NE(line.find("status job 3 done (revision 0):"), std::string::npos) << line;
  EXPECT_NE(line.find(": plan 3 published"), std::string::npos) << line;
  EXPECT_STREQ(PhaseName(kOptimising), "optimising");
}

}  // namespace
}  // namespace apiary::service
