// IDL <-> core conversions and every sample validation rule (no DDS traffic).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "apiary/config.hpp"
#include "apiary/dds/convert.hpp"
#include "apiary/dds/topics.hpp"
#include "apiary/flight.hpp"
#include "flight.hpp"
#include "test_support.hpp"

namespace apiary::dds {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

Scenario V5() {
  return LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/paper_v5.yaml");
}

TEST(DdsConvert, ProblemRoundTripsEveryField) {
  Scenario s = V5();
  s.objective.nonphysical_mode = NonphysicalMode::kGraded;
  s.terminal_velocity = TerminalVelocity::kMatch;
  s.objective.velocity_weight_s = 7.5;
  const Scenario back = ProblemFromMsg(ProblemToMsg(s, 7, Kernel::kScalar));
  const FormationProblem a(s), b(back);
  EXPECT_EQ(back.name, s.name);
  EXPECT_EQ(back.centre_index, s.centre_index);
  EXPECT_EQ(back.uavs[4].id, 5);
  EXPECT_EQ(back.uavs[4].target_offset_m, s.uavs[4].target_offset_m);
  EXPECT_EQ(back.objective.nonphysical_mode, NonphysicalMode::kGraded);
  EXPECT_EQ(back.terminal_velocity, TerminalVelocity::kMatch);
  EXPECT_EQ(back.objective.velocity_weight_s, 7.5);
  EXPECT_EQ(a.lower(), b.lower());
  EXPECT_EQ(a.upper(), b.upper());
  const Eigen::VectorXd x = 0.5 * (a.lower() + a.upper());
  EXPECT_EQ(a.Evaluate(x.data()).J, b.Evaluate(x.data()).J);  // the same problem, bit for bit
}

TEST(DdsConvert, TheProblemCarriesItsKernel) {
  const msg::EvalProblem_ m = ProblemToMsg(V5(), 3, Kernel::kSse2);
  EXPECT_EQ(m.kernel(), "sse2");
  EXPECT_EQ(FormationProblemFromMsg(m).kernel(), Kernel::kSse2);
  msg::EvalProblem_ bad = m;
  bad.kernel("fastest");
  EXPECT_THROW(FormationProblemFromMsg(bad), std::invalid_argument);
}

TEST(DdsConvert, MalformedProblemsAreRejected) {
  msg::EvalProblem_ m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.initial_states().pop_back();
  EXPECT_THROW(ProblemFromMsg(m), std::invalid_argument);
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.segments(0);
  EXPECT_THROW(ProblemFromMsg(m), std::invalid_argument);
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.d_comm_m(kNaN);
  EXPECT_THROW(ProblemFromMsg(m), ValidationError);
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.nonphysical_mode(3);
  EXPECT_THROW(ProblemFromMsg(m), std::invalid_argument);
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.terminal_velocity(2);
  try {
    ProblemFromMsg(m);
    ADD_FAILURE() << "terminal_velocity = 2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "problem: terminal_velocity = 2: must be 0 (free) or 1 (match)");
  }
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.velocity_weight_s(kNaN);
  EXPECT_THROW(ProblemFromMsg(m), ValidationError);
  // Fuzzing (issue 12): centre_index 2^31-1 overflowed int in the check's message (UBSan).
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.centre_index(0x7fffffffu);
  EXPECT_THROW(ProblemFromMsg(m), ValidationError);
  // Fuzzing (issue 12): a problem of 4500 UAVs x 10000 segments reached the worker, which
  // would have allocated decision vectors of 1.35e8 values per candidate.
  m = ProblemToMsg(V5(), 1, Kernel::kScalar);
  m.segments(10000);
  for (std::uint32_t k = 6; k <= 70; ++k) {  // 70 UAVs: 3 * 70 * 10000 + 1 > 1e6
    m.uav_ids().push_back(k);
    for (int j = 0; j < 6; ++j) m.initial_states().push_back(j == 3 ? 200 : 1000.0 * k);
    for (int j = 0; j < 3; ++j) m.target_offsets_m().push_back(1000.0 * k);
  }
  try {
    ProblemFromMsg(m);
    ADD_FAILURE() << "accepted";
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.field(), "cptd.segments") << e.what();
  }
}

msg::EvalBatch_ GoodBatch() {
  msg::EvalBatch_ b;
  b.job_id(5);
  b.batch_id(9);
  b.count(2);
  b.dimension(3);
  b.candidates() = {1, 2, 3, 4, 5, 6};
  return b;
}

TEST(DdsConvert, BatchRules) {
  EXPECT_EQ(CheckBatch(GoodBatch(), 5, 3), "");
  EXPECT_EQ(CheckBatch(GoodBatch(), 6, 3),
            "batch 9: job_id = 5: not the job this worker holds (6)");
  EXPECT_EQ(CheckBatch(GoodBatch(), 5, 4), "batch 9: dimension = 3: the problem's is 4");
  msg::EvalBatch_ b = GoodBatch();
  b.candidates().pop_back();
  EXPECT_EQ(CheckBatch(b, 5, 3), "batch 9: candidates has 5 values: must be count x dimension = 6");
  b = GoodBatch();
  b.candidates()[4] = kNaN;
  EXPECT_EQ(CheckBatch(b, 5, 3), "batch 9: candidates[4] = nan: must be finite");
  b = GoodBatch();
  b.count(0);
  EXPECT_EQ(CheckBatch(b, 5, 3), "batch 9: count = 0: must lie in [1, 1000000]");
}

TEST(DdsConvert, ResultRulesAndRoundTrip) {
  std::vector<Objective> objs(2);
  objs[0].J = 3;
  objs[0].in_model = false;
  objs[1].J1 = 0.5;
  objs[1].formation_error_m = 12;
  msg::EvalResult_ r;
  r.worker("w");
  r.batch_id(4);
  FillResult(r, objs);
  EXPECT_EQ(CheckResult(r), "");
  EXPECT_EQ(ResultAt(r, 0).J, 3);
  EXPECT_FALSE(ResultAt(r, 0).in_model);
  EXPECT_EQ(ResultAt(r, 1).J1, 0.5);
  EXPECT_EQ(ResultAt(r, 1).formation_error_m, 12);
  r.j2()[1] = kNaN;
  EXPECT_EQ(CheckResult(r), "result of batch 4 from 'w': j2[1] = nan: must be finite");
  FillResult(r, objs);
  r.t_s().pop_back();
  EXPECT_EQ(CheckResult(r), "result of batch 4 from 'w': t_s has 1 values: must have count = 2");
}

TEST(DdsConvert, StateRules) {
  const UavState s{1, 2, 3, 200, 0.1, 0.2};
  msg::UavState_ m = StateToMsg(3, 8, 1.5, s, 2, kFlying);
  EXPECT_EQ(CheckState(m), "");
  const UavState back = StateFromMsg(m);
  EXPECT_EQ(back.x, 1);
  EXPECT_EQ(back.chi, 0.2);
  m.z_m(kNaN);
  EXPECT_EQ(CheckState(m), "state of UAV 3 (seq 8): z_m = nan: must be finite");
  m = StateToMsg(3, 8, 1.5, s, 2, kFlying);
  m.v_mps(-1);
  EXPECT_EQ(CheckState(m), "state of UAV 3 (seq 8): v_mps = -1: must be > 0");
  m = StateToMsg(3, 8, 1.5, s, 2, kFlying);
  m.gamma_rad(2);
  EXPECT_EQ(CheckState(m), "state of UAV 3 (seq 8): gamma_rad = 2: must lie in (-pi/2, pi/2)");
  m = StateToMsg(3, 8, 1.5, s, 2, 7);
  EXPECT_EQ(CheckState(m), "state of UAV 3 (seq 8): phase = 7: must be 0, 1 or 2");
}

// A certificate that passed (the conversion tests are about the message, not the plan).
const Certificate& PassedCertificate(const Scenario& s) {
  static Certificate c;
  c.in_model = c.controls_in_bounds = true;
  c.terminal_error_m.assign(s.num_uavs(), 0.01);
  c.max_terminal_error_m = 0.01;
  c.tolerance_m = 1;
  c.d_safe_m = s.d_safe_m;
  c.d_comm_m = s.d_comm_m;
  c.min_pair_m = s.d_safe_m + 1;
  c.max_pair_m = s.d_comm_m - 1;
  return c;
}

msg::ControlPlan_ GoodPlan(const FormationProblem& p) {
  const Eigen::VectorXd x = testing::UniformPlan(p, 40000, 1, 0, 20);
  PlanContext ctx;
  ctx.plan_id = 4;
  ctx.time_scale = 10;
  ctx.certificate = &PassedCertificate(p.scenario());
  return PlanToMsg(p, x, 1, p.Simulate(x), ctx);
}

TEST(DdsConvert, APlanWhoseCertificateFailedIsNeverFlown) {
  const FormationProblem p(V5());
  msg::ControlPlan_ m = GoodPlan(p);
  ASSERT_EQ(CheckPlan(m, p.scenario(), 2), "");
  m.certificate_passed(false);
  m.certified_terminal_error_m(185);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2),
            "plan 4 for UAV 2: certificate_passed = false: the planner's certificate failed "
            "(certified terminal error 185 m), a failed plan is never flown");
}

TEST(DdsConvert, APlanLooserThanTheAgentsOwnSeparationIsRefused) {
  // The forged plan of issue 12 carried d_safe = 1 m; the agent's scenario says 5000 m.
  const FormationProblem p(V5());
  msg::ControlPlan_ m = GoodPlan(p);
  m.d_safe_m(1);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2),
            "plan 4 for UAV 2: d_safe_m = 1: must be >= this agent's d_safe (5000 m): a plan may "
            "tighten the separation, never loosen it");
  m = GoodPlan(p);
  m.d_comm_m(90000);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2),
            "plan 4 for UAV 2: d_comm_m = 90000: must be <= this agent's d_comm (45000 m): a plan "
            "may tighten the range, never loosen it");
  m = GoodPlan(p);
  m.d_safe_m(6000);  // stricter: flown, and checked against 6000 m
  m.d_comm_m(40000);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2), "");
}

TEST(DdsConvert, APlanStartingBeyondTheClocksResolutionIsRefused) {
  // Fuzzing (issue 12): start_sim_time_s = 1e17 made the agent's schedule t += 0.5 stand
  // still (1e17 + 0.5 == 1e17), a hang.
  const FormationProblem p(V5());
  msg::ControlPlan_ m = GoodPlan(p);
  m.start_sim_time_s(1e17);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2),
            "plan 4 for UAV 2: start_sim_time_s = 1e+17: must lie in [-1e12, 1e12]");
  m = GoodPlan(p);
  m.time_scale(1e300);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2),
            "plan 4 for UAV 2: time_scale = 1e+300: must lie in (0, 10000]");
}

TEST(DdsConvert, PlanCarriesTheScheduleAndPasses) {
  const FormationProblem p(V5());
  const msg::ControlPlan_ m = GoodPlan(p);
  EXPECT_EQ(m.uav_id(), 2u);
  EXPECT_EQ(m.thrust_n().size(), 5u);
  EXPECT_EQ(m.centre_uav_id(), 3u);
  EXPECT_EQ(m.target_offset_x_m(), -10000);
  EXPECT_EQ(CheckPlan(m, p.scenario(), 2), "");
}

TEST(DdsConvert, MalformedPlansAreRejected) {
  const FormationProblem p(V5());
  const Scenario& s = p.scenario();
  msg::ControlPlan_ m = GoodPlan(p);
  EXPECT_EQ(CheckPlan(m, s, 3), "plan 4 for UAV 2: uav_id = 2: this agent is UAV 3");
  m.roll_rad().pop_back();
  EXPECT_EQ(CheckPlan(m, s, 2),
            "plan 4 for UAV 2: has 5/5/4 thrust/load-factor/roll values: must have the same "
            "number each, 1 to 5 (the scenario's segments)");
  for (auto* v : {&m.thrust_n(), &m.load_factor(), &m.roll_rad()}) v->assign(6, 1.0);
  EXPECT_EQ(CheckPlan(m, s, 2),
            "plan 4 for UAV 2: has 6/6/6 thrust/load-factor/roll values: must have the same "
            "number each, 1 to 5 (the scenario's segments)");
  m = GoodPlan(p);  // a revision: the 2 segments left
  for (auto* v : {&m.thrust_n(), &m.load_factor(), &m.roll_rad()}) v->resize(2);
  EXPECT_EQ(CheckPlan(m, s, 2), "");
  m = GoodPlan(p);
  m.load_factor()[2] = 25;
  EXPECT_EQ(
      CheckPlan(m, s, 2),
      "plan 4 for UAV 2: load_factor[2] = 25: must be finite and in [-10, 20] (control bounds)");
  m = GoodPlan(p);
  m.thrust_n()[0] = kNaN;
  EXPECT_EQ(
      CheckPlan(m, s, 2),
      "plan 4 for UAV 2: thrust_n[0] = nan: must be finite and in [1, 200000] (control bounds)");
  m = GoodPlan(p);
  m.dt_p_s(kNaN);
  EXPECT_EQ(CheckPlan(m, s, 2), "plan 4 for UAV 2: dt_p_s = nan: must be finite");
  m = GoodPlan(p);
  m.dt_p_s(500);
  EXPECT_EQ(CheckPlan(m, s, 2), "plan 4 for UAV 2: dt_p_s = 500: must lie in [1, 100]");
  m = GoodPlan(p);
  m.time_scale(0);
  EXPECT_EQ(CheckPlan(m, s, 2), "plan 4 for UAV 2: time_scale = 0: must lie in (0, 10000]");
}

TEST(DdsTopics, NamesAndWorkerNameRule) {
  EXPECT_EQ(StateTopic(3), "rt/apiary/uav3/state");
  EXPECT_EQ(PlanTopic(12), "rt/apiary/uav12/plan");
  EXPECT_EQ(BatchTopic("w-1"), "rt/apiary/workers/w-1/batch");
  EXPECT_TRUE(IsValidWorkerName("worker_7-b"));
  EXPECT_FALSE(IsValidWorkerName(""));
  EXPECT_FALSE(IsValidWorkerName("a/b"));
  EXPECT_FALSE(IsValidWorkerName(std::string(65, 'a')));
}

TEST(AgentFlight, APlanFlownInContinuousTimeIsTheCertificatesRollout) {
  // Holding from t = -3.3 s, the plan from t = 0: the flight of the plan is the certificate's
  // reference rollout (the same grid, the same arithmetic).
  const FormationProblem p(V5());
  const Eigen::VectorXd x = testing::UniformPlan(p, 60000, 1.3, 0.4, 15);
  const Scenario& s = p.scenario();
  const ControlPlan plan = p.Decode(x);
  const Trajectory ref = p.Simulate(x, ReferenceSteps(s, plan.dt_p_s));
  const UavState& s0 = s.uavs[0].initial;
  // Where holding from t = -3.3 s brings the UAV at t = 0 is its start state 3.3 s later.
  UavFlight hold(s, 0, s0, 0.0);
  hold.AdvanceExactlyTo(3.3);
  EXPECT_NEAR(hold.state().y - s0.y, 200 * 3.3, 1e-6);  // level, heading +y, 200 m/s
  EXPECT_NEAR(hold.state().v, 200, 1e-9);
  UavFlight f(s, 0, s0, -3.3);
  f.Schedule({7, 0.0, plan.dt_p_s, plan.controls[0]});
  f.AdvanceTo(0.0);
  ASSERT_NEAR(f.time(), 0.0, 1e-12);
  EXPECT_NEAR(f.state().y - s0.y, 200 * 3.3, 1e-6);
  // From t = 0 on the plan, from where the UAV really is: shift the reference by the hold.
  f.AdvanceTo(75.0);
  EXPECT_EQ(f.active(), nullptr);  // ended: holding again
  const UavState a = f.state(), b = ref.states[0].back();
  EXPECT_NEAR(a.x - b.x, 0, 1e-6);
  EXPECT_NEAR(a.y - b.y, 200 * 3.3, 1e-6);
  EXPECT_NEAR(a.z - b.z, 0, 1e-6);
  EXPECT_NEAR(a.v, b.v, 1e-9);
}

TEST(AgentFlight, ARevisionTakesOverAtItsStartWithoutAJump) {
  const Scenario s = V5();
  const UavState s0 = s.uavs[2].initial;
  const double F = 0.5 * s.airframe.drag_factor() * 200 * 200 + 30000;
  UavFlight f(s, 2, s0, 0.0);
  f.Schedule({1, 0.0, 10.0, std::vector<Control>(5, {F, 1.2, 0.3})});
  f.AdvanceTo(20.0);
  ASSERT_NE(f.active(), nullptr);
  EXPECT_EQ(f.active()->key, 1u);
  // Revision 2 from t = 25 s, scheduled before it starts.
  std::vector<std::pair<double, UavState>> steps;
  f.Schedule({2, 25.0, 5.0, std::vector<Control>(3, {F, 1.0, -0.2})});
  f.AdvanceTo(30.0, [&](double t, const UavState& x) { steps.emplace_back(t, x); });
  EXPECT_EQ(f.active()->key, 2u);
  // No jump: every step moves the UAV by at most v h (+ margin), time only forwards.
  for (std::size_t k = 1; k < steps.size(); ++k) {
    const double h = steps[k].first - steps[k - 1].first;
    ASSERT_GT(h, 0);
    const auto &p = steps[k - 1].second, &q = steps[k].second;
    EXPECT_LT(std::hypot(q.x - p.x, q.y - p.y, q.z - p.z), 1.2 * std::max(p.v, q.v) * h + 1e-6);
  }
  // Exactly at 25 s there is a step (the switch) and the flight from there is revision 2 from
  // that state.
  const auto at25 = std::find_if(steps.begin(), steps.end(),
                                 [](const auto& e) { return std::abs(e.first - 25.0) < 1e-9; });
  ASSERT_NE(at25, steps.end());
  UavFlight g(s, 2, at25->second, 25.0);
  g.Schedule({2, 25.0, 5.0, std::vector<Control>(3, {F, 1.0, -0.2})});
  g.AdvanceTo(30.0);
  EXPECT_NEAR(std::hypot(g.state().x - f.state().x, g.state().y - f.state().y), 0, 1e-9);
  // A plan that has already ended cannot be scheduled.
  EXPECT_THROW(f.Schedule({3, 0.0, 1.0, std::vector<Control>(5, {F, 1.0, 0})}),
               std::invalid_argument);
}

TEST(AgentFlight, AConstantWindShiftsTheGroundTrackOnly) {
  const Scenario s = V5();
  UavFlight calm(s, 0, s.uavs[0].initial, 0.0), windy(s, 0, s.uavs[0].initial, 0.0);
  TrueConditions c;
  c.wind = [](double, double) { return std::array<double, 3>{5, -3, 0}; };
  windy.SetConditions(c);
  const std::vector<Control> u(5, {50000, 1.5, 0.5});
  calm.Schedule({1, 1.0, 8.0, u});
  windy.Schedule({1, 1.0, 8.0, u});
  calm.AdvanceTo(50.0);
  windy.AdvanceTo(50.0);
  EXPECT_NEAR(windy.state().x - calm.state().x, 5 * 50, 1e-6);
  EXPECT_NEAR(windy.state().y - calm.state().y, -3 * 50, 1e-6);
  EXPECT_NEAR(windy.state().v, calm.state().v, 1e-9);
}

TEST(AgentFlight, TheAgentsCheckOfARevisionFliesTheCurrentPlanFirstAndLeavesTheTruthAlone) {
  // The agent checks a revision on a nominal copy of its flight (the current plan until the
  // revision's start, then the revision); the copy must not draw from the true gusts.
  const Scenario s = V5();
  agent::Disturbances d;
  d.gust_mps = 2;
  auto fly = [&](bool check) {
    UavFlight f(s, 1, s.uavs[1].initial, 0.0);
    f.SetConditions(agent::MakeTrueConditions(d, 2));
    f.Schedule({1, 1.0, 10.0, std::vector<Control>(5, {70000, 1.5, 0.4})});
    f.AdvanceTo(20.0);
    const TimedPlan revision{2, 30.0, 6.0, std::vector<Control>(5, {50000, 1.0, 0.0})};
    if (check) {
      UavFlight c = f;
      c.SetConditions({});
      c.ForgetLeftModel();
      c.Schedule(revision);
      c.AdvanceTo(revision.end_s());
      EXPECT_FALSE(c.left_model_at().has_value());
      // Nominal: until 30 s the current plan's controls, not holding.
      UavFlight hold(s, 1, f.state(), f.time());
      hold.AdvanceTo(30.0);
      UavFlight cur = f;
      cur.SetConditions({});
      cur.AdvanceTo(30.0);
      EXPECT_GT(std::hypot(cur.state().x - hold.state().x, cur.state().y - hold.state().y), 100);
    }
    f.Schedule(revision);
    f.AdvanceTo(60.0);
    return f.state();
  };
  const UavState a = fly(false), b = fly(true);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.v, b.v);
}

TEST(AgentFlight, DisturbancesAreSeededAndValidated) {
  agent::Disturbances d = agent::Disturbances::Level("moderate");
  d.seed = 7;
  agent::Sensor a(d, 3), b(d, 3), c(d, 4);
  const UavState x{100, 200, 300, 200, 0, 0};
  int same = 0, dropped = 0;
  for (int k = 0; k < 200; ++k) {
    const auto p = a.Measure(x), q = b.Measure(x), r = c.Measure(x);
    ASSERT_EQ(p.has_value(), q.has_value());
    if (p) {
      EXPECT_EQ(p->x, q->x);  // same seed, same UAV: the same draws
    }
    if (p && r && p->x == r->x) ++same;
    if (!p) ++dropped;
  }
  EXPECT_EQ(same, 0);  // another UAV: other draws
  EXPECT_GT(dropped, 0);
  EXPECT_LT(dropped, 40);  // 5% of 200
  d.drop = 1.0;
  try {
    d.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--drop = 1: must be in [0, 1) (a probability)");
  }
  EXPECT_THROW(agent::Disturbances::Level("hurricane"), std::invalid_argument);
  EXPECT_FALSE(agent::Disturbances::Level("none").any());
}

TEST(AgentFlight, RevisionsOnlyGoForwardAndNeverBackInTime) {
  EXPECT_EQ(agent::CheckRevision(0, 0, 5, 1, 10.0, 3.0), "");   // the first plan
  EXPECT_EQ(agent::CheckRevision(5, 1, 5, 2, 20.0, 12.0), "");  // the next revision
  EXPECT_EQ(agent::CheckRevision(5, 2, 7, 1, 20.0, 12.0), "");  // a new job
  EXPECT_EQ(agent::CheckRevision(5, 2, 5, 1, 20.0, 12.0),
            "job 5 revision 1 is stale: this UAV has job 5 revision 2; revisions only go forward");
  EXPECT_EQ(agent::CheckRevision(5, 2, 5, 2, 20.0, 12.0),
            "job 5 revision 2 is stale: this UAV has job 5 revision 2; revisions only go forward");
  EXPECT_EQ(agent::CheckRevision(5, 2, 5, 3, 11.5, 12.0),
            "job 5 revision 3: its start time t = 11.5 s has passed (this UAV is at t = 12 s): "
            "never back in time");
}

TEST(AgentFlight, BreachMonitorReportsEachBreachOnce) {
  agent::BreachMonitor m(5000, 45000);
  EXPECT_FALSE(m.Observe(2, 10000));
  auto e = m.Observe(2, 4000);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->kind, agent::BreachMonitor::Kind::kSafe);
  EXPECT_EQ(e->other, 2);
  EXPECT_FALSE(m.Observe(2, 3000));  // still the same breach
  EXPECT_FALSE(m.Observe(2, 6000));
  EXPECT_TRUE(m.Observe(2, 4900));  // a new one
  auto c = m.Observe(5, 46000);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->kind, agent::BreachMonitor::Kind::kComm);
  EXPECT_EQ(m.breaches(), 3);
}

}  // namespace
}  // namespace apiary::dds
