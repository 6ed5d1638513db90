// The optimisers: convergence on small problems, determinism, evaluator independence.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "apiary/config.hpp"

#include "../common/core/src/algorithms.hpp"
#include "apiary/benchmark_functions.hpp"
#include "apiary/formation_problem.hpp"
#include "apiary/optimizer.hpp"
#include "test_support.hpp"

namespace apiary {
namespace {

// The paper's parameters with populations small enough for a unit test.
OptimizerSettings SmallSettings() {
  OptimizerSettings s;
  s.abc.food_sources = 20;
  s.abc.onlookers = 20;
  s.abc.limit = 50;
  s.pso.particles = 30;
  // The paper's w = 0.8, c1 = c2 = 2.01 lie outside PSO's convergence region
  // (c1 + c2 < 2 (1 + w)) and settle only through the velocity clamp, slowly; for a
  // test of the mechanics, use coefficients inside it.
  s.pso.inertia = 0.6;
  s.pso.c1 = s.pso.c2 = 1.5;
  s.ga.population = 40;
  s.ga.expected_cycles = 400;
  s.hpsoga.pso = s.pso;
  s.hpsoga.ga = s.ga;
  s.cmaes.max_restarts = 2;         // batches of at most 4 lambda
  s.hybrid.abc_evaluations = 2000;  // switch to CMA-ES early in these short runs
  return s;
}

RunResult RunOne(const std::string& name, const Problem& p, std::uint64_t seed, Budget budget,
                 BatchEvaluator& ev, OptimizerSettings s = SmallSettings()) {
  auto opt = MakeOptimizer(name, s, p, seed);
  return Minimize(*opt, p, ev, budget, seed);
}

// Two UAVs over three short segments: a formation problem quick enough to run many times.
Scenario SmallFormation() {
  Scenario s = testing::TwoUavScenario();
  s.cptd.segments = 3;
  s.cptd.substeps = 10;
  s.cptd.dt_max_s = 100;
  return s;
}

class EachOptimizer : public ::testing::TestWithParam<std::string> {};

TEST_P(EachOptimizer, ReachesNearTheOptimumOfA3dSphere) {
  const TestFunctionProblem sphere(TestFunction::kSphere, 3);
  SerialEvaluator ev;
  const RunResult r = RunOne(GetParam(), sphere, 11, Budget::Cycles(600), ev);
  // A uniform point of [-100, 100]^3 has E[f] = 3 * 100^2 / 3 = 1e4.
  EXPECT_LT(r.best.J, 1e-2) << GetParam();
}

TEST_P(EachOptimizer, ReachesNearTheOptimumOfA3dAckley) {
  // Ackley's local minima sit near integer points with f >= ~2.6 in 3-D; < 0.5 is the
  // global basin.
  const TestFunctionProblem ackley(TestFunction::kAckley, 3);
  SerialEvaluator ev;
  const RunResult r = RunOne(GetParam(), ackley, 5, Budget::Cycles(600), ev);
  EXPECT_LT(r.best.J, 0.5) << GetParam();
}

TEST_P(EachOptimizer, IsBitIdenticalForTheSameSeed) {
  const TestFunctionProblem f(TestFunction::kSchwefel, 8);
  SerialEvaluator ev;
  const RunResult a = RunOne(GetParam(), f, 42, Budget::Cycles(30), ev);
  const RunResult b = RunOne(GetParam(), f, 42, Budget::Cycles(30), ev);
  const RunResult c = RunOne(GetParam(), f, 43, Budget::Cycles(30), ev);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best.J, b.best.J);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t k = 0; k < a.trace.size(); ++k) EXPECT_EQ(a.trace[k].best.J, b.trace[k].best.J);
  EXPECT_NE(a.best_x, c.best_x);  // and the seed matters
}

TEST_P(EachOptimizer, SerialAndThreadPoolEvaluatorsGiveIdenticalRuns) {
  const FormationProblem p(SmallFormation());
  SerialEvaluator serial;
  ThreadPoolEvaluator pool(3);
  const RunResult a = RunOne(GetParam(), p, 7, Budget::Cycles(15), serial);
  const RunResult b = RunOne(GetParam(), p, 7, Budget::Cycles(15), pool);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.best.J, b.best.J);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

// Hands finished batches back newest first: replies in another order than sent.
class ReversingEvaluator final : public BatchEvaluator {
 public:
  void Evaluate(const Problem& p, const CandidateBatch& X, std::vector<Objective>& out) override {
    serial_.Evaluate(p, X, out);
  }
  std::uint64_t Submit(const Problem& p, const CandidateBatch& X) override {
    held_.push_back({next_++, {}});
    serial_.Evaluate(p, X, held_.back().second);
    most_held_ = std::max(most_held_, held_.size());
    return held_.back().first;
  }
  std::uint64_t WaitAny(std::vector<Objective>& out) override {
    const std::uint64_t t = held_.back().first;
    out = std::move(held_.back().second);
    held_.pop_back();
    return t;
  }
  std::size_t most_held_ = 0;

 private:
  SerialEvaluator serial_;
  std::uint64_t next_ = 1;
  std::vector<std::pair<std::uint64_t, std::vector<Objective>>> held_;
};

TEST_P(EachOptimizer, SideBySideSearchesAreEachTheSearchAlone) {
  const FormationProblem p(SmallFormation());
  const Budget budget = Budget::Evaluations(1234);  // not a whole number of batches
  const std::vector<std::uint64_t> seeds = {7, 8, 9};
  SerialEvaluator serial;
  ThreadPoolEvaluator pool(2);
  ReversingEvaluator reversing;
  for (BatchEvaluator* ev : std::vector<BatchEvaluator*>{&pool, &reversing}) {
    std::vector<std::unique_ptr<Optimizer>> owned;
    std::vector<Optimizer*> opts;
    for (auto seed : seeds) {
      owned.push_back(MakeOptimizer(GetParam(), SmallSettings(), p, seed));
      opts.push_back(owned.back().get());
    }
    long long last_total = 0;
    const std::vector<RunResult> all =
        MinimizeAll(opts, p, *ev, budget, seeds, [&](const TracePoint& t) {
          EXPECT_GE(t.evaluations, last_total);  // progress counts every search
          last_total = t.evaluations;
        });
    ASSERT_EQ(all.size(), seeds.size());
    EXPECT_GT(last_total, budget.amount);  // cycles end inside the last batch or not at all
    EXPECT_LE(last_total, 3 * budget.amount);
    for (std::size_t k = 0; k < seeds.size(); ++k) {
      const RunResult alone = RunOne(GetParam(), p, seeds[k], budget, serial);
      EXPECT_EQ(all[k].seed, seeds[k]);
      EXPECT_EQ(all[k].best_x, alone.best_x) << GetParam() << " search " << k;
      EXPECT_EQ(all[k].best.J, alone.best.J);
      EXPECT_EQ(all[k].evaluations, alone.evaluations);
      ASSERT_EQ(all[k].trace.size(), alone.trace.size());
      for (std::size_t c = 0; c < alone.trace.size(); ++c)
        EXPECT_EQ(all[k].trace[c].evaluations, alone.trace[c].evaluations);
    }
  }
  EXPECT_EQ(reversing.most_held_, seeds.size());  // all three were in flight at once
}

TEST_P(EachOptimizer, StaysInsideTheBounds) {
  const TestFunctionProblem f(TestFunction::kRosenbrock, 6);
  SerialEvaluator ev;
  auto opt = MakeOptimizer(GetParam(), SmallSettings(), f, 3);
  for (int k = 0; k < 60; ++k) {
    const CandidateBatch& X = opt->Ask();
    for (int c = 0; c < X.cols(); ++c) {
      ASSERT_TRUE(((X.col(c) - f.lower()).array() >= 0).all());
      ASSERT_TRUE(((f.upper() - X.col(c)).array() >= 0).all());
    }
    std::vector<Objective> out;
    ev.Evaluate(f, X, out);
    opt->Tell(out);
  }
}

TEST_P(EachOptimizer, AnEvaluationBudgetIsNeverExceeded) {
  // 1003 is no multiple of any batch size here; 7 is smaller than every first batch; and a
  // first batch of 5000 candidates (issue 12: onlookers far above the budget) is cut too.
  const TestFunctionProblem f(TestFunction::kSphere, 4);
  SerialEvaluator ev;
  OptimizerSettings wide = SmallSettings();
  wide.abc.food_sources = wide.abc.onlookers = wide.pso.particles = wide.ga.population = 5000;
  wide.hpsoga.pso = wide.pso;
  wide.hpsoga.ga = wide.ga;
  for (const auto& [budget, settings] :
       {std::pair{1003LL, SmallSettings()}, std::pair{7LL, SmallSettings()},
        std::pair{2000LL, wide}}) {
    const RunResult r = RunOne(GetParam(), f, 1, Budget::Evaluations(budget), ev, settings);
    EXPECT_EQ(r.evaluations, budget) << GetParam();
    EXPECT_EQ(r.trace.back().evaluations, r.evaluations) << GetParam();
    EXPECT_TRUE(std::isfinite(r.best.J)) << GetParam() << ": the best is an evaluated candidate";
  }
}

TEST(Optimizers, AStateLargerThanTheMachineIsAClearErrorNotABadAlloc) {
  // D = 2,000,000: CMA-ES's covariance alone would be 32 TB.
  const TestFunctionProblem f(TestFunction::kSphere, 2'000'000);
  try {
    MakeOptimizer("cmaes", SmallSettings(), f, 1);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("optimizer 'cmaes' on D = 2000000 decision variables "
                                         "needs about"),
              std::string::npos)
        << e.what();
  }
}

TEST_P(EachOptimizer, TellRejectsAWronglySizedBatch) {
  const TestFunctionProblem f(TestFunction::kSphere, 4);
  auto opt = MakeOptimizer(GetParam(), SmallSettings(), f, 1);
  opt->Ask();
  EXPECT_THROW(opt->Tell(std::vector<Objective>(3)), std::invalid_argument);
}

// Walks the registry: an optimiser registered in optimizer_registry.cpp is tested here
// with no change to this file.
INSTANTIATE_TEST_SUITE_P(All, EachOptimizer, ::testing::ValuesIn(OptimizerNames()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

TEST(Abc, ModificationRateRunsFromMrMinForTheBestToMrMaxForTheWorst) {
  const double D = 76;
  EXPECT_DOUBLE_EQ(detail::Abc::ModificationRate(10, 10, 1000, 1 / D, 2 / D), 1 / D);
  EXPECT_DOUBLE_EQ(detail::Abc::ModificationRate(1000, 10, 1000, 1 / D, 2 / D), 2 / D);
  // Eq. 24: log10(100 / 10) / log10(1000 / 10) = 1/2.
  EXPECT_DOUBLE_EQ(detail::Abc::ModificationRate(100, 10, 1000, 1 / D, 2 / D), 1.5 / D);
  // All equal: MR = 1/D.
  EXPECT_DOUBLE_EQ(detail::Abc::ModificationRate(5, 5, 5, 1 / D, 2 / D), 1 / D);
  // Non-positive objectives are shifted so that the best is 1.
  EXPECT_DOUBLE_EQ(detail::Abc::ModificationRate(-10, -10, 89, 0.1, 0.3), 0.1);
  EXPECT_DOUBLE_EQ(detail::Abc::ModificationRate(89, -10, 89, 0.1, 0.3), 0.3);
  EXPECT_NEAR(detail::Abc::ModificationRate(-1, -10, 89, 0.1, 0.3), 0.2, 1e-12);
}

TEST(Abc, OneCycleIsEmployedThenOnlookerBatches) {
  const TestFunctionProblem f(TestFunction::kSphere, 3);
  OptimizerSettings s = SmallSettings();
  s.abc.food_sources = 7;
  s.abc.onlookers = 11;
  auto opt = MakeOptimizer("mabc", s, f, 1);
  SerialEvaluator ev;
  std::vector<Objective> out;
  const int sizes[] = {7, 7, 11, 7, 11};
  const int cycles_after[] = {0, 0, 1, 1, 2};
  for (int k = 0; k < 5; ++k) {
    const CandidateBatch& X = opt->Ask();
    EXPECT_EQ(X.cols(), sizes[k]) << k;
    ev.Evaluate(f, X, out);
    opt->Tell(out);
    EXPECT_EQ(opt->cycles(), cycles_after[k]) << k;
  }
  EXPECT_EQ(opt->evaluations(), 7 + 7 + 11 + 7 + 11);
}

TEST(Abc, SequentialBatchesSplitEachPhase) {
  const TestFunctionProblem f(TestFunction::kSphere, 3);
  OptimizerSettings s = SmallSettings();
  s.abc.food_sources = 7;
  s.abc.onlookers = 11;
  s.abc.batch_synchronous = false;
  s.abc.sequential_batch = 4;
  auto opt = MakeOptimizer("mabc", s, f, 1);
  SerialEvaluator ev;
  std::vector<Objective> out;
  // init 7; employed 4 + 3; onlookers 4 + 4 + 3; then the next cycle's employed 4 + 3.
  const int sizes[] = {7, 4, 3, 4, 4, 3, 4, 3};
  const int cycles_after[] = {0, 0, 0, 0, 0, 1, 1, 1};
  for (int k = 0; k < 8; ++k) {
    const CandidateBatch& X = opt->Ask();
    EXPECT_EQ(X.cols(), sizes[k]) << k;
    ev.Evaluate(f, X, out);
    opt->Tell(out);
    EXPECT_EQ(opt->cycles(), cycles_after[k]) << k;
  }
}

TEST(Abc, ASequentialBatchAsLargeAsThePhasesIsTheBatchSynchronousRun) {
  const TestFunctionProblem f(TestFunction::kAckley, 6);
  OptimizerSettings sync = SmallSettings(), big = SmallSettings(), small = SmallSettings();
  big.abc.batch_synchronous = small.abc.batch_synchronous = false;
  big.abc.sequential_batch = std::max(big.abc.food_sources, big.abc.onlookers);
  small.abc.sequential_batch = 5;
  SerialEvaluator ev;
  const RunResult a = RunOne("mabc", f, 4, Budget::Cycles(100), ev, sync);
  const RunResult b = RunOne("mabc", f, 4, Budget::Cycles(100), ev, big);
  const RunResult c = RunOne("mabc", f, 4, Budget::Cycles(100), ev, small);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_NE(a.best_x, c.best_x);  // smaller batches see earlier updates: another run
}

TEST(Abc, SequentialModeIsDeterministicAndConverges) {
  const TestFunctionProblem f(TestFunction::kSphere, 5);
  OptimizerSettings s = SmallSettings();
  s.abc.batch_synchronous = false;
  SerialEvaluator ev;
  const RunResult a = RunOne("mabc", f, 9, Budget::Cycles(300), ev, s);
  const RunResult b = RunOne("mabc", f, 9, Budget::Cycles(300), ev, s);
  EXPECT_EQ(a.best_x, b.best_x);
  EXPECT_GE(a.evaluations, 20 + 300 * 40);  // plus at most one scout per cycle
  EXPECT_LE(a.evaluations, 20 + 300 * 41);
  EXPECT_LT(a.best.J, 1e-2);
}

TEST(Abc, ScoutReplacesAnExhaustedSource) {
  // A flat function never improves, so trials pile up and scouts appear.
  const TestFunctionProblem f(TestFunction::kSphere, 2);
  OptimizerSettings s = SmallSettings();
  s.abc.limit = 3;
  auto opt = MakeOptimizer("abc", s, f, 2);
  int single = 0;
  for (int k = 0; k < 40; ++k) {
    const CandidateBatch& X = opt->Ask();
    if (X.cols() == 1) ++single;
    std::vector<Objective> out(X.cols());  // every J = 0: nothing ever improves
    opt->Tell(out);
  }
  EXPECT_GT(single, 0);
}

TEST(Cmaes, SolvesRosenbrockAndSphereIn10dToATightTolerance) {
  SerialEvaluator ev;
  for (const char* name : {"cmaes", "best", "hybrid"}) {
    for (TestFunction f : {TestFunction::kRosenbrock, TestFunction::kSphere}) {
      const TestFunctionProblem p(f, 10);
      OptimizerSettings s;
      s.abc.food_sources = 20;  // the hybrid's ABC phase: small colony, 6,000 evaluations
      s.abc.onlookers = 20;
      s.hybrid.abc_evaluations = 6000;
      const RunResult r = RunOne(name, p, 4, Budget::Evaluations(60000), ev, s);
      EXPECT_LT(r.best.J, 1e-10) << name << " on " << p.name();
    }
  }
}

TEST(Cmaes, RestartsWithADoubledPopulation) {
  // Ackley's many local minima stall a small population; IPOP then doubles it.
  const TestFunctionProblem p(TestFunction::kAckley, 10);
  OptimizerSettings s;
  auto opt = MakeOptimizer("cmaes", s, p, 2);
  SerialEvaluator ev;
  std::vector<Objective> out;
  std::set<long> sizes;
  for (int k = 0; k < 6000 && sizes.size() < 2; ++k) {
    const CandidateBatch& X = opt->Ask();
    sizes.insert(X.cols());
    ev.Evaluate(p, X, out);
    opt->Tell(out);
  }
  ASSERT_GE(sizes.size(), 2u);
  EXPECT_EQ(*sizes.rbegin(), 2 * *sizes.begin());  // 4 + 3 ln 10 = 10, then 20
}

TEST(PhysicsAwareInit, PutsTheInitialPopulationInsideTheModel) {
  const FormationProblem p(
      LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/paper_v5.yaml"));
  auto in_model_share = [&](double trim) {
    OptimizerSettings s;
    s.init.trim_fraction = trim;
    auto opt = MakeOptimizer("mabc", s, p, 3);
    const CandidateBatch& X = opt->Ask();  // the initial colony
    SerialEvaluator ev;
    std::vector<Objective> out;
    ev.Evaluate(p, X, out);
    int in = 0;
    for (const auto& o : out) in += o.in_model ? 1 : 0;
    return static_cast<double>(in) / static_cast<double>(out.size());
  };
  // Uniform: almost all leave the model (99.6% in the team's reference measurement). Near
  // trim: most stay inside (70% here; the rest are long manoeuvres whose small load-factor
  // noise bends them into a stall).
  const double none = in_model_share(0.0), all = in_model_share(1.0), half = in_model_share(0.5);
  EXPECT_LT(none, 0.05);
  EXPECT_GT(all, 0.5);
  EXPECT_GT(half, 0.25);
  EXPECT_LT(half, all);
  EXPECT_GT(half, none);
}

TEST(BestPreset, GetsWithinAKilometreOfTheVAtATenthOfThePaperBudget) {
  const FormationProblem p(
      LoadScenarioFile(std::string(APIARY_SOURCE_DIR) + "/config/scenarios/paper_v5.yaml"));
  OptimizerSettings s;
  ThreadPoolEvaluator ev(2);
  const RunResult r = RunOne("best", p, 1, Budget::Evaluations(54000), ev, s);
  EXPECT_LT(r.best.formation_error_m, 1000) << r.best.formation_error_m;
  EXPECT_TRUE(r.best.feasible());
}

TEST(Optimizers, UnknownNameAndBadSettingsAreClearErrors) {
  const TestFunctionProblem f(TestFunction::kSphere, 3);
  try {
    MakeOptimizer("de", OptimizerSettings{}, f, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(
        e.what(),
        "optimizer = 'de': must be one of mabc, abc, pso, ga, hpsoga, cmaes, hybrid, best");
  }
  OptimizerSettings s;
  s.abc.food_sources = 1;
  try {
    MakeOptimizer("mabc", s, f, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "abc.food_sources = 1: must lie in [2, 100000]");
  }
}

TEST(OptimizerRegistry, NamesAreUniqueAndEveryEntryIsComplete) {
  std::set<std::string> seen;
  for (const OptimizerEntry& e : OptimizerRegistry()) {
    EXPECT_TRUE(seen.insert(e.name).second) << e.name;
    EXPECT_FALSE(e.summary.empty()) << e.name;
    EXPECT_NE(e.make, nullptr) << e.name;
  }
  EXPECT_EQ(seen.size(), OptimizerNames().size());
}

TEST(Optimizers, PaperDefaultsAreTheTableValues) {
  const OptimizerSettings s;
  EXPECT_EQ(s.abc.food_sources, 300);
  EXPECT_EQ(s.abc.onlookers, 600);
  EXPECT_EQ(s.abc.limit, 1000);
  EXPECT_EQ(s.pso.particles, 300);
  EXPECT_EQ(s.pso.c1, 2.01);
  EXPECT_EQ(s.pso.inertia, 0.8);
  EXPECT_EQ(s.ga.p_crossover, 0.9);
  EXPECT_EQ(s.ga.p_mutation, 0.05);
  EXPECT_EQ(s.hpsoga.p_breed, 0.5);
}

}  // namespace
}  // namespace apiary
