// The ground station's JSON vocabulary (planner/apiary-station/sample_json.hpp): no network.
#include <gtest/gtest.h>

#include <limits>

#include "apiary/config.hpp"
#include "sample_json.hpp"
#include "tap.hpp"

namespace apiary::service {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(StationJson, ANanStateIsNullAndFlagged) {
  msg::UavState_ s;
  s.uav_id(2);
  s.seq(7);
  s.v_mps(200);
  s.x_m(kNaN);
  const Json j = ToJson(s);
  EXPECT_EQ(j.dump(), ToJson(s).dump());
  EXPECT_TRUE(j["x_m"].is_number());                            // kept as a number in memory ...
  EXPECT_NE(j.dump().find("\"x_m\":null"), std::string::npos);  // ... and null on the wire
  const auto flags = Flags(s, nullptr);
  ASSERT_EQ(flags.size(), 1u);
  EXPECT_EQ(flags[0], "state of UAV 2 (seq 7): x_m = nan: must be finite");
}

TEST(StationJson, APlanWithSequencesOfDifferentSizesIsFlagged) {
  msg::ControlPlan_ p;
  p.uav_id(1);
  p.thrust_n({1000.0, 2000.0});
  p.load_factor({1.0});
  p.roll_rad({0.0, 0.1});
  p.dt_p_s(10);
  const auto flags = Flags(p, nullptr);
  ASSERT_FALSE(flags.empty());
  EXPECT_EQ(flags[0],
            "thrust_n/load_factor/roll_rad have 2/1/2 values: must have the same number each, at "
            "least 1");
  EXPECT_EQ(ToJson(p)["thrust_n"].size(), 2u);
}

TEST(StationJson, ABatchOfTheWrongSizeAndAnOutOfRangePhaseAreFlagged) {
  msg::EvalBatch_ b;
  b.count(2);
  b.dimension(3);
  b.candidates({1, 2, 3});
  ASSERT_EQ(Flags(b, nullptr).size(), 1u);
  EXPECT_EQ(Flags(b, nullptr)[0], "candidates has 3 values: must have 6 (count x dimension)");
  msg::PlannerStatus_ s;
  s.phase(9);
  s.best_j(std::numeric_limits<double>::infinity());  // before the first evaluation: valid
  ASSERT_EQ(Flags(s, nullptr).size(), 1u);
  EXPECT_EQ(Flags(s, nullptr)[0], "phase = 9: must be 0 to 7");
}

TEST(StationJson, ARequestIsCheckedAgainstTheScenario) {
  const Scenario sc = LoadScenarioFile(APIARY_SOURCE_DIR "/config/scenarios/paper_v5.yaml");
  msg::FormationRequest_ r;
  r.target_offsets_m({1, 2, 3});
  EXPECT_TRUE(Flags(r, nullptr).empty());
  ASSERT_EQ(Flags(r, &sc).size(), 1u);
  EXPECT_EQ(Flags(r, &sc)[0], "target_offsets_m has 3 values: must have 3 per UAV (15) or none");
}

TEST(StationJson, TheHeaderDescribesEveryRecordKind) {
  const Json schema = RecordingSchema();
  for (const char* kind : {"header", "sample", "planned_track", "note", "end"}) {
    EXPECT_TRUE(schema.contains(kind)) << kind;
    EXPECT_TRUE(schema[kind].contains("t_recv_ns")) << kind;
  }
  const Scenario sc = LoadScenarioFile(APIARY_SOURCE_DIR "/config/scenarios/paper_v5.yaml");
  const Json s = ScenarioJson(sc);
  EXPECT_EQ(s["centre_uav_id"], 3);
  EXPECT_EQ(s["uavs"].size(), 5u);
  EXPECT_EQ(s["uavs"][0]["target_offset_m"].size(), 3u);
  EXPECT_EQ(s["terminal_velocity"], "free");
  const Json m =
      ScenarioJson(LoadScenarioFile(APIARY_SOURCE_DIR "/config/scenarios/paper_v5_match.yaml"));
  EXPECT_EQ(m["terminal_velocity"], "match");
  EXPECT_EQ(m["velocity_tolerance_mps"], 1.0);
}

}  // namespace
}  // namespace apiary::service
