// The plan file: what `apiary plan` writes and `apiary evaluate` reads back.
#include <gtest/gtest.h>

#include <cmath>

#include "apiary/app/result_json.hpp"
#include "apiary/config.hpp"
#include "test_support.hpp"

namespace apiary {
namespace {

using nlohmann::json;

struct Planned {
  FormationProblem problem;
  RunResult run;
};

Planned SmallPlan() {
  Planned p{FormationProblem(LoadScenarioFile(std::string(APIARY_SOURCE_DIR) +
                                              "/config/scenarios/paper_v5.yaml")),
            {}};
  OptimizerSettings s;
  s.abc.food_sources = 10;
  s.abc.onlookers = 10;
  auto opt = MakeOptimizer("mabc", s, p.problem, 4);
  SerialEvaluator ev;
  p.run = Minimize(*opt, p.problem, ev, Budget::Cycles(5), 4);
  return p;
}

TEST(PlanJson, HoldsEveryPartAndRoundTripsTheObjectiveExactly) {
  const Planned p = SmallPlan();
  const json doc =
      json::parse(app::PlanToJson(p.problem, p.run, {"v5.yaml", Budget::Cycles(5), 1}).dump());
  EXPECT_EQ(doc["format"], "apiary.plan/1");
  EXPECT_EQ(doc["scenario"], "paper_v5");
  EXPECT_EQ(doc["seed"], 4);
  EXPECT_EQ(doc["optimizer"], "mabc");
  ASSERT_EQ(doc["decision_vector"].size(), 76u);
  EXPECT_EQ(doc["controls"].size(), 5u);
  EXPECT_EQ(doc["controls"][0]["segments"].size(), 5u);
  EXPECT_EQ(doc["trajectories"].size(), 5u);
  EXPECT_EQ(doc["trajectories"][2]["uav"], 3);
  EXPECT_EQ(doc["convergence"]["cycle"].size(), 6u);  // cycles 0..5
  for (const char* k : {"J", "J1", "J2", "J3", "T"})
    EXPECT_TRUE(doc["objective"][k].is_number()) << k;

  // Reading the vector back and evaluating it gives the very same objective.
  const Eigen::VectorXd x = app::DecisionVectorFromJson(doc, p.problem, "plan.json");
  EXPECT_EQ(x, p.run.best_x);
  const Objective o = p.problem.Evaluate(x.data());
  EXPECT_EQ(app::ObjectiveToJson(o), doc["objective"]);
  // The trajectory's samples run to the last whole step inside the model.
  const double h = o.T / (5 * 20);
  EXPECT_NEAR(doc["trajectories"][0]["t_s"].back().get<double>(), o.time_in_model_s, h);
}

std::string VectorError(const json& doc) {
  const Planned p = SmallPlan();
  try {
    app::DecisionVectorFromJson(doc, p.problem, "c.json");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(PlanJson, BadDecisionVectorsAreClearErrors) {
  std::vector<double> ok(76, 1.0);
  ok[75] = 10;
  EXPECT_EQ(VectorError(json{{"x", 1}}),
            "c.json: decision_vector is missing: the file must be a JSON object holding it");
  EXPECT_EQ(VectorError(json{{"decision_vector", "abc"}}),
            "c.json: decision_vector must be an array of numbers");
  EXPECT_EQ(
      VectorError(json{{"decision_vector", std::vector<double>(75, 1.0)}}),
      "c.json: decision_vector has 75 values: scenario 'paper_v5' needs 76 (3 * N * n_p + 1)");
  json bad = json{{"decision_vector", ok}};
  bad["decision_vector"][3] = nullptr;  // how JSON writers often encode NaN
  EXPECT_EQ(VectorError(bad), "c.json: decision_vector[3] = null: must be a number");
  bad["decision_vector"][3] = 1e300 * 1e300;
  EXPECT_EQ(VectorError(bad), "c.json: decision_vector[3] = inf: must be finite");
  bad["decision_vector"][3] = 1.0;
  bad["decision_vector"][75] = 0.5;
  EXPECT_EQ(VectorError(bad), "c.json: decision_vector[75] = 0.5: must lie in [1.0, 100.0]");
  EXPECT_EQ(VectorError(json{{"decision_vector", ok}}), "");
}

}  // namespace
}  // namespace apiary
