// Loading scenarios and presets: the shipped files load, and every rule has its error.
#include <gtest/gtest.h>

#include <filesystem>

#include <fstream>
#include <regex>
#include <sstream>

#include "apiary/config.hpp"
#include "apiary/formation_problem.hpp"

namespace apiary {
namespace {

const std::string kDir = std::string(APIARY_SOURCE_DIR) + "/config/";

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string V5() { return ReadText(kDir + "scenarios/paper_v5.yaml"); }

// Replaces the first occurrence of `from` (which must exist) by `to`.
std::string Edit(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The error text for a scenario document, or "" when it loads.
std::string ScenarioError(const std::string& text) {
  try {
    LoadScenarioString(text, "v5.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioFiles, EveryShippedScenarioLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kDir + "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario s = LoadScenarioFile(e.path().string());
    EXPECT_EQ(s.name, e.path().stem().string());
    EXPECT_NO_THROW(FormationProblem{s});
    ++n;
  }
  EXPECT_GE(n, 9);  // the paper's, line5, triangle7, grid20 and the large swarms
}

TEST(ScenarioFiles, PaperV5IsTable3InSiUnits) {
  const Scenario s = LoadScenarioFile(kDir + "scenarios/paper_v5.yaml");
  ASSERT_EQ(s.num_uavs(), 5);
  EXPECT_EQ(s.dimension(), 76);  // Table 4's Dim
  EXPECT_EQ(s.uavs[s.centre_index].id, 3);
  EXPECT_EQ(s.uavs[0].initial.x, -17000);
  EXPECT_EQ(s.uavs[0].initial.y, -40000);
  EXPECT_EQ(s.uavs[0].initial.z, -4000);
  EXPECT_EQ(s.uavs[4].target_offset_m[1], -20000);
  EXPECT_DOUBLE_EQ(s.uavs[0].initial.chi, M_PI / 2);
  EXPECT_DOUBLE_EQ(s.bounds.upper.roll_rad, M_PI / 2);
  EXPECT_EQ(s.d_safe_m, 5000);
  EXPECT_EQ(s.d_comm_m, 45000);
  EXPECT_EQ(s.objective.sigma1, 1e7);
  EXPECT_EQ(s.objective.sigma3, 1e5);
  EXPECT_EQ(LoadScenarioFile(kDir + "scenarios/paper_v5_dsafe5m.yaml").d_safe_m, 5);
}

TEST(ScenarioFiles, PaperV5MatchAsksForMatchedTerminalVelocities) {
  const Scenario s = LoadScenarioFile(kDir + "scenarios/paper_v5_match.yaml");
  EXPECT_EQ(s.terminal_velocity, TerminalVelocity::kMatch);
  EXPECT_EQ(s.velocity_tolerance_mps, 1);
  EXPECT_EQ(s.objective.velocity_weight_s, 10);
  const Scenario paper = LoadScenarioFile(kDir + "scenarios/paper_v5.yaml");
  EXPECT_EQ(paper.terminal_velocity, TerminalVelocity::kFree);  // the default: the paper's
}

TEST(ScenarioRules, TerminalVelocityIsFreeOrMatchWithAPositiveTolerance) {
  const std::string target = "    - [-20000, -20000, 0]\n";
  EXPECT_EQ(ScenarioError(Edit(V5(), target, target + "  velocity: same\n")),
            "v5.yaml:57: target.velocity = 'same': must be free or match");
  EXPECT_EQ(ScenarioError(
                Edit(V5(), target, target + "  velocity: match\n  velocity_tolerance_mps: 0\n")),
            "v5.yaml:58: target.velocity_tolerance_mps = 0: must be > 0");
  EXPECT_EQ(ScenarioError(Edit(V5(), "  length_unit_m: 1000",
                               "  velocity_weight_s: -1\n  length_unit_m: 1000")),
            "v5.yaml:67: objective.velocity_weight_s = -1: must be > 0");
}

TEST(ScenarioRules, MissingKeyNamesFileLineAndField) {
  // The line is where the enclosing mapping starts.
  EXPECT_EQ(ScenarioError(Edit(V5(), "  d_comm_m: 45000          # Section 4: 45 km\n", "")),
            "v5.yaml:16: constraints.d_comm_m is missing: it is required in constraints");
}

TEST(ScenarioRules, UnknownKeyIsAnError) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "  d_safe_m: 5000\n", "  d_safe_m: 5000\n  d_safe_km: 5\n")),
            "v5.yaml:17: constraints.d_safe_km is not a known key of constraints: did you mean "
            "constraints.d_safe_m? (docs/configuration.md)");
  // Far from every key: the keys are listed.
  EXPECT_EQ(ScenarioError(Edit(V5(), "  d_safe_m: 5000\n", "  d_safe_m: 5000\n  zzzzzzzz: 5\n")),
            "v5.yaml:17: constraints.zzzzzzzz is not a known key of constraints: the keys are "
            "d_safe_m, d_comm_m, formation_tolerance_m (docs/configuration.md)");
}

TEST(ScenarioRules, ATypoIsReportedAsATypoNotAsAMissingKey) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "  d_comm_m: 45000", "  d_com_m: 45000")),
            "v5.yaml:17: constraints.d_com_m is not a known key of constraints: did you mean "
            "constraints.d_comm_m? (docs/configuration.md)");
  EXPECT_EQ(ScenarioError(Edit(V5(), "segments: 5 ", "segmens: 5 ")),
            "v5.yaml:58: cptd.segmens is not a known key of cptd: did you mean cptd.segments? "
            "(docs/configuration.md)");
}

// The minimal scenario of docs/configuration.md: the optional keys take the paper's values.
const char* kMinimal = R"(name: minimal
constraints: {d_safe_m: 5000, d_comm_m: 45000}
centre_uav: 3
uavs:
  - {id: 1, position_m: [-17000, -40000, -4000], speed_mps: 200, heading_deg: 90}
  - {id: 2, position_m: [-15000, -20000, -2000], speed_mps: 200, heading_deg: 90}
  - {id: 3, position_m: [0, 0, 0], speed_mps: 200, heading_deg: 90}
  - {id: 4, position_m: [15000, -20000, 2000], speed_mps: 200, heading_deg: 90}
  - {id: 5, position_m: [15000, -40000, 4000], speed_mps: 200, heading_deg: 90}
target:
  offsets_m: [[-20000, 20000, 0], [-10000, 10000, 0], [0, 0, 0], [-10000, -10000, 0],
              [-20000, -20000, 0]]
)";

TEST(ScenarioFiles, AMinimalScenarioTakesThePapersDefaults) {
  const Scenario m = LoadScenarioString(kMinimal, "minimal.yaml");
  const Scenario v5 = LoadScenarioFile(kDir + "scenarios/paper_v5.yaml");
  // Everything but the name and description is paper_v5's.
  EXPECT_EQ(m.airframe.weight_n, v5.airframe.weight_n);
  EXPECT_EQ(m.airframe.drag_coefficient, v5.airframe.drag_coefficient);
  EXPECT_EQ(m.bounds.upper.thrust_n, v5.bounds.upper.thrust_n);
  EXPECT_DOUBLE_EQ(m.bounds.lower.roll_rad, v5.bounds.lower.roll_rad);
  EXPECT_EQ(m.formation_tolerance_m, v5.formation_tolerance_m);
  EXPECT_EQ(m.cptd.segments, v5.cptd.segments);
  EXPECT_EQ(m.cptd.dt_min_s, v5.cptd.dt_min_s);
  EXPECT_EQ(m.cptd.dt_max_s, v5.cptd.dt_max_s);
  EXPECT_EQ(m.cptd.substeps, v5.cptd.substeps);
  EXPECT_EQ(m.cptd.max_step_s, v5.cptd.max_step_s);
  EXPECT_EQ(m.cptd.reference_step_s, v5.cptd.reference_step_s);
  EXPECT_EQ(m.objective.sigma3, v5.objective.sigma3);
  EXPECT_EQ(m.objective.length_unit_m, v5.objective.length_unit_m);
  EXPECT_NEAR(m.objective.limits.gamma_max_rad, v5.objective.limits.gamma_max_rad, 1e-5);
  EXPECT_EQ(m.objective.nonphysical_mode, v5.objective.nonphysical_mode);
  EXPECT_EQ(m.objective.nonphysical_penalty, v5.objective.nonphysical_penalty);
  EXPECT_EQ(m.uavs[0].initial.gamma, 0.0);
  EXPECT_EQ(m.terminal_velocity, TerminalVelocity::kFree);
}

TEST(ScenarioFiles, ValuesThatLookLikeTheWrongUnitWarn) {
  std::vector<std::string> w;
  LoadScenarioString(std::string(kMinimal) + "control_bounds: {roll_deg: [-1.57, 1.57]}\n",
                     "m.yaml", &w);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0],
            "m.yaml:13: control_bounds.roll_deg = [-1.57, 1.57] looks like radians: the key is "
            "in degrees (the paper's bounds are [-90, 90])");
  w.clear();
  LoadScenarioString(kMinimal, "m.yaml", &w);
  EXPECT_TRUE(w.empty());
}

TEST(ScenarioFiles, CheckListsEveryProblem) {
  // Two unknown keys (each with its suggestion) and nothing else: the rules are checked too.
  std::string bad = Edit(V5(), "  d_safe_m: 5000\n", "  d_safe_mm: 5000\n  d_safe_m: 5000\n");
  bad = Edit(bad, "  segments: 5 ", "  segmentz: 5\n  segments: 5 ");
  const ScenarioCheck c = CheckScenarioString(bad, "v5.yaml");
  ASSERT_EQ(c.problems.size(), 2u);
  EXPECT_NE(c.problems[0].find("constraints.d_safe_mm is not a known key"), std::string::npos);
  EXPECT_NE(c.problems[1].find("cptd.segmentz is not a known key"), std::string::npos);
  // Every broken rule, not only the first.
  std::string rules = Edit(V5(), "weight_n: 5000", "weight_n: -5");
  rules = Edit(rules, "segments: 5 ", "segments: 0 ");
  const ScenarioCheck r = CheckScenarioString(rules, "v5.yaml");
  ASSERT_EQ(r.problems.size(), 2u) << r.problems[0];
  EXPECT_EQ(r.problems[0], "v5.yaml:10: airframe.weight_n = -5: must be > 0");
  EXPECT_EQ(r.problems[1], "v5.yaml:58: cptd.segments = 0: must lie in [1, 10000]");
  EXPECT_TRUE(CheckScenarioString(V5(), "v5.yaml").problems.empty());
}

TEST(ScenarioRules, WrongTypeIsAnError) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "d_safe_m: 5000", "d_safe_m: five")),
            "v5.yaml:16: constraints.d_safe_m = 'five': must be a number");
  EXPECT_EQ(ScenarioError(Edit(V5(), "segments: 5 ", "segments: 2.5 ")),
            "v5.yaml:58: cptd.segments = '2.5': must be an integer");
  EXPECT_EQ(ScenarioError(Edit(V5(), "roll_deg: [-90, 90]", "roll_deg: 90")),
            "v5.yaml:14: control_bounds.roll_deg = '90': must be a list of 2 numbers");
  EXPECT_EQ(ScenarioError(std::string(kMinimal) + "airframe: 3\n"),
            "v5.yaml:13: airframe = '3': must be a mapping");
}

TEST(ScenarioRules, ZeroSegmentsIsOutOfRange) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "segments: 5 ", "segments: 0 ")),
            "v5.yaml:58: cptd.segments = 0: must lie in [1, 10000]");
}

TEST(ScenarioRules, ValueOutOfRangeNamesTheRule) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "weight_n: 5000", "weight_n: -5")),
            "v5.yaml:10: airframe.weight_n = -5: must be > 0");
  EXPECT_EQ(ScenarioError(Edit(V5(), "dt_p_s: [1, 100]", "dt_p_s: [100, 1]")),
            "v5.yaml:59: cptd.dt_p_s[1] = 1: must be > cptd.dt_p_s[0] = 100");
  EXPECT_EQ(ScenarioError(Edit(V5(), "thrust_n: [1, 200000]", "thrust_n: [300000, 200000]")),
            "v5.yaml:12: control_bounds.thrust_n[1] = 200000: must be > control_bounds.thrust_n[0] "
            "= 300000");
}

TEST(ScenarioRules, CommRangeMustExceedSafetyDistance) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "d_comm_m: 45000", "d_comm_m: 4000")),
            "v5.yaml:17: constraints.d_comm_m = 4000: must be > constraints.d_safe_m = 5000");
}

TEST(ScenarioRules, TwoUavsStartingInsideDSafeArePhysicallyImpossible) {
  const std::string e = ScenarioError(
      Edit(V5(), "position_m: [-15000, -20000, -2000]", "position_m: [-16000, -38000, -3000]"));
  EXPECT_EQ(e,
            "v5.yaml:29: uavs[1].position_m = 2449.489742783178 m from UAV 1: UAVs must start at "
            "least constraints.d_safe_m = 5000 m apart");
}

TEST(ScenarioRules, TargetListMustMatchTheUavCount) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "    - [-20000, -20000, 0]\n", "")),
            "v5.yaml:52: target.offsets_m has 4 entries: must have one per UAV of uavs (5), in the "
            "same order");
}

TEST(ScenarioRules, CentreUavMustExist) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "centre_uav: 3", "centre_uav: 9")),
            "v5.yaml:19: centre_uav = 9: must be the id of one of the UAVs in uavs");
}

TEST(ScenarioRules, CentreTargetOffsetMustBeZero) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "    - [0, 0, 0]\n", "    - [0, 1000, 0]\n")),
            "v5.yaml:54: target.offsets_m[2] = [0, 1000, 0]: the centre UAV's target offset must "
            "be [0, 0, 0]");
}

TEST(ScenarioRules, TargetPlacesMustRespectTheDistances) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "    - [-10000, 10000, 0]\n", "    - [-19000, 19000, 0]\n")),
            "v5.yaml:53: target.offsets_m[1] = 1414.213562373095 m from the place of UAV 1: target "
            "places must lie [d_safe_m, d_comm_m] = [5000, 45000] m apart");
}

TEST(ScenarioRules, DuplicateIdsAreAnError) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "- id: 2", "- id: 1")),
            "v5.yaml:28: uavs[1].id = 1: ids must be unique");
}

TEST(ScenarioRules, InitialSpeedMustBeInsideTheModel) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "speed_mps: 200", "speed_mps: 0.5")),
            "v5.yaml:25: uavs[0].speed_mps = 0.5: must be > objective.model_limits.v_min_mps = 1");
}

TEST(ScenarioRules, UnknownPenaltyModeIsAnError) {
  EXPECT_EQ(ScenarioError(Edit(V5(), "mode: graded", "mode: steep")),
            "v5.yaml:72: objective.nonphysical.mode = 'steep': must be flat or graded");
}

TEST(ScenarioRules, MalformedYamlIsAnError) {
  const std::string e = ScenarioError(Edit(V5(), "d_safe_m: 5000", "d_safe_m: [5000"));
  EXPECT_NE(e.find("v5.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
}

TEST(ScenarioRules, MissingFileIsAnError) {
  try {
    LoadScenarioFile("/nonexistent/x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.yaml: cannot open the file");
  }
}

std::string Paper() { return ReadText(kDir + "optimizers/paper.yaml"); }

std::string PresetError(const std::string& text) {
  try {
    LoadOptimizerPresetString(text, "p.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PresetFiles, TheSequentialPaperPresetDiffersFromThePaperPresetOnlyInTheAbcLoop) {
  const std::string paper = Paper();
  std::string seq = ReadText(kDir + "optimizers/paper-sequential.yaml");
  seq = seq.substr(seq.find("optimizer: mabc"));  // past the header comment
  std::string want = paper.substr(paper.find("optimizer: mabc"));
  const std::string key = "  batch_synchronous: true";
  const auto at = want.find(key);
  ASSERT_NE(at, std::string::npos);
  want = want.substr(0, at) + "  batch_synchronous: false # the textbook sequential loop: one " +
         "candidate at a time" + want.substr(want.find('\n', at));
  EXPECT_EQ(seq, want);
  EXPECT_FALSE(LoadOptimizerPresetFile(kDir + "optimizers/paper-sequential.yaml")
                   .settings.abc.batch_synchronous);
}

TEST(PresetFiles, TheApiaryAndPaperPresetsHoldTheBuiltInParameters) {
  const OptimizerPreset apiary = LoadOptimizerPresetFile(kDir + "optimizers/apiary.yaml");
  EXPECT_EQ(apiary.default_optimizer, "best");
  EXPECT_EQ(apiary.evaluations.value_or(-1), 100000);
  const OptimizerPreset p = LoadOptimizerPresetFile(kDir + "optimizers/paper.yaml");
  const OptimizerSettings d;
  EXPECT_EQ(p.default_optimizer, "mabc");
  EXPECT_EQ(p.settings.cmaes.population, d.cmaes.population);
  EXPECT_EQ(p.settings.cmaes.sigma0, d.cmaes.sigma0);
  EXPECT_EQ(p.settings.cmaes.max_restarts, d.cmaes.max_restarts);
  EXPECT_EQ(p.settings.hybrid.sigma0, d.hybrid.sigma0);
  EXPECT_EQ(p.settings.hybrid.sources, d.hybrid.sources);
  EXPECT_EQ(p.settings.init.trim_fraction, 0.0);  // the paper's uniform initialisation
  EXPECT_EQ(p.settings.init.trim_spread, d.init.trim_spread);
  EXPECT_EQ(p.cycles.value_or(-1), 600);
  EXPECT_FALSE(p.evaluations.has_value());
  EXPECT_EQ(p.settings.abc.food_sources, d.abc.food_sources);
  EXPECT_EQ(p.settings.abc.onlookers, d.abc.onlookers);
  EXPECT_EQ(p.settings.abc.limit, d.abc.limit);
  EXPECT_FALSE(p.settings.abc.mr_min.has_value());
  EXPECT_EQ(p.settings.abc.batch_synchronous, d.abc.batch_synchronous);
  EXPECT_EQ(p.settings.pso.particles, d.pso.particles);
  EXPECT_EQ(p.settings.pso.c1, d.pso.c1);
  EXPECT_EQ(p.settings.pso.inertia, d.pso.inertia);
  EXPECT_EQ(p.settings.pso.velocity_clamp, d.pso.velocity_clamp);
  EXPECT_EQ(p.settings.ga.p_crossover, d.ga.p_crossover);
  EXPECT_EQ(p.settings.ga.p_mutation, d.ga.p_mutation);
  EXPECT_EQ(p.settings.ga.beta, d.ga.beta);
  EXPECT_EQ(p.settings.ga.rho, d.ga.rho);
  EXPECT_EQ(p.settings.hpsoga.p_breed, d.hpsoga.p_breed);
  EXPECT_EQ(p.settings.hpsoga.pso.c2, d.pso.c2);
}

TEST(PresetRules, MrAcceptsANumberOrPaper) {
  const OptimizerPreset p =
      LoadOptimizerPresetString(Edit(Paper(), "mr_max: paper", "mr_max: 0.5"), "p.yaml");
  EXPECT_EQ(p.settings.abc.mr_max.value_or(-1), 0.5);
  EXPECT_EQ(
      PresetError(Edit(Paper(), "mr_max: paper", "mr_max: lots")),
      "p.yaml:13: abc.mr_max = 'lots': must be a number in (0, 1] or 'paper' (Eq. 24: 1/D for "
      "mr_min, 2/D for mr_max)");
  EXPECT_EQ(PresetError(Edit(Paper(), "mr_max: paper", "mr_max: 1.5")),
            "p.yaml:13: abc.mr_max = 1.5: must lie in [1e-300, 1]");
}

TEST(PresetRules, BudgetNeedsExactlyOneKind) {
  EXPECT_EQ(PresetError(Edit(Paper(), "cycles: 600 ", "cycles: 600\n  evaluations: 5 ")),
            "p.yaml:7: budget must give exactly one of cycles or evaluations");
}

TEST(PresetRules, ValuesOutOfRangeAndUnknownOptimizer) {
  EXPECT_EQ(PresetError(Edit(Paper(), "p_crossover: 0.9", "p_crossover: 1.9")),
            "p.yaml:24: ga.p_crossover = 1.9: must lie in [0, 1]");
  EXPECT_EQ(PresetError(Edit(Paper(), "food_sources: 300", "food_sources: 0")),
            "p.yaml:9: abc.food_sources = 0: must lie in [2, 100000]");
  EXPECT_EQ(PresetError(Edit(Paper(), "sequential_batch: 1 ", "sequential_batch: 0 ")),
            "p.yaml:15: abc.sequential_batch = 0: must lie in [1, 100000]");
  EXPECT_EQ(PresetError(Edit(Paper(), "optimizer: mabc", "optimizer: sa")),
            "p.yaml:5: optimizer = 'sa': not a known optimizer");
}

}  // namespace
}  // namespace apiary
