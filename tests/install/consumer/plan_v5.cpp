// Plans a scenario with the installed Apiary core: plan_v5 SCENARIO [EVALUATIONS]
#include <apiary/certificate.hpp>
#include <apiary/config.hpp>
#include <apiary/formation_problem.hpp>
#include <apiary/optimizer.hpp>
#include <apiary/refine.hpp>
#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const apiary::Scenario scenario = apiary::LoadScenarioFile(argv[1]);
  const apiary::FormationProblem problem(scenario);
  auto optimizer = apiary::MakeOptimizer("best", {}, problem, /*seed=*/1);
  apiary::SerialEvaluator evaluator;
  const long long evals = argc > 2 ? std::stoll(argv[2]) : 20000;
  const apiary::RunResult run =
      apiary::Minimize(*optimizer, problem, evaluator, apiary::Budget::Evaluations(evals), 1);
  const apiary::RefineResult refined =
      apiary::Refine(scenario, run.best_x, apiary::RefineSettingsFor(scenario));
  const apiary::Certificate c =
      apiary::Certify(scenario, refined.improved ? refined.x : run.best_x);
  std::printf("T = %.3f s, worst terminal error %.4g m, certificate %s\n", c.objective.T,
              c.max_terminal_error_m, c.passed() ? "passed" : "FAILED");
  return c.passed() ? 0 : 1;
}
