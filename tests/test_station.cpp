// The ground station's JSON vocabulary (planner/apiary-station/sample_json.hpp) and how it
// explains a silence (station.hpp: SilenceWatch, SilenceHint): no network.
#include <gtest/gtest.h>

#include <limits>

#include "apiary/config.hpp"
#include "live_server.hpp"
#include "sample_json.hpp"
#include "station.hpp"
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

StationOptions Plain(int domain) {
  StationOptions o;
  o.domain = domain;
  return o;
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(StationSilence, TheHintComesAfterSilenceSThenAt4xAnd16xAndEndsOnce) {
  SilenceWatch w(Plain(7), "the planner's status");
  int looks = 0;
  DomainSight sight;  // nobody there
  const auto look = [&] {
    ++looks;
    return sight;
  };
  EXPECT_FALSE(w.Update(0.0, 0, look));
  EXPECT_FALSE(w.Update(4.9, 0, look));
  EXPECT_EQ(looks, 0);  // nothing to say yet: the domain is not even looked at
  auto said = w.Update(5.0, 0, look);
  ASSERT_TRUE(said);
  EXPECT_TRUE(said->warning);
  EXPECT_TRUE(Has(said->text, "nothing received on domain 7 after 5 s")) << said->text;
  EXPECT_TRUE(w.silent());
  EXPECT_EQ(w.hint(), said->text);
  for (double t = 5.05; t < 20; t += 0.05) {  // the same finding: quiet until 4 x 5 s
    EXPECT_FALSE(w.Update(t, 0, look)) << t;
  }
  EXPECT_LE(looks, 17);  // at most once a second
  said = w.Update(20.0, 0, look);
  ASSERT_TRUE(said);
  EXPECT_TRUE(Has(said->text, "still nothing received on domain 7 after 20 s")) << said->text;
  // A participant appears: said again, but never within 5 s of the last time.
  sight.participants = {"planner", "agent1"};
  EXPECT_FALSE(w.Update(22.0, 0, look));
  said = w.Update(25.5, 0, look);
  ASSERT_TRUE(said);
  EXPECT_TRUE(Has(said->text, "2 other DDS participants were found there (agent1, planner)"))
      << said->text;
  EXPECT_FALSE(w.Update(60.0, 0, look));
  EXPECT_TRUE(w.Update(80.0, 0, look));  // 16 x 5 s
  // Samples come: said once, as information; then never again, whatever follows.
  said = w.Update(81.0, 3, look);
  ASSERT_TRUE(said);
  EXPECT_FALSE(said->warning);
  EXPECT_EQ(said->text, "receiving samples now, after 81 s of silence");
  EXPECT_FALSE(w.silent());
  EXPECT_TRUE(w.hint().empty());
  EXPECT_FALSE(w.Update(400.0, 3, look));
  EXPECT_FALSE(w.Update(2000.0, 3, look));
}

TEST(StationSilence, NothingIsSaidWhenSamplesComeFirstOrWithSilenceSZero) {
  const auto look = [] { return DomainSight{}; };
  SilenceWatch w(Plain(7), "x");
  EXPECT_FALSE(w.Update(1.0, 2, look));  // heard before the first hint: no end message either
  EXPECT_FALSE(w.Update(100.0, 2, look));
  StationOptions off = Plain(7);
  off.silence_s = 0;
  SilenceWatch never(off, "x");
  for (double t : {0.0, 5.0, 100.0, 1e5}) EXPECT_FALSE(never.Update(t, 0, look));
}

TEST(StationSilence, TheHintNamesTheLikelyCausesAndTheirOptions) {
  const StationOptions plain = Plain(42);
  // Nobody found: no swarm, another domain, another host; and security, last.
  const std::string nobody = SilenceHint(plain, "the planner's status", 5, {}, false);
  for (const char* part :
       {"nothing received on domain 42 after 5 s", "network loopback", "DDS Security off",
        "no other DDS participant was found", "no swarm is running", "--domain",
        "--network default", "--security DEPLOY/station", "--silence-s 0"}) {
    EXPECT_TRUE(Has(nobody, part)) << part << "\n" << nobody;
  }
  EXPECT_LT(nobody.find("no swarm is running"), nobody.find("DDS Security:"));
  // Participants but no writer matched, the station in plain mode: most likely security, first.
  DomainSight seen;
  seen.participants = {"worker1", "planner", "agent1", "agent1"};
  const std::string unmatched = SilenceHint(plain, "the planner's status", 5, seen, false);
  for (const char* part :
       {"4 other DDS participants were found there (agent1 (2), planner, worker1)",
        "none of their writers matches", "the swarm is secured", "has no credentials",
        "--security DEPLOY/station", "APIARY_SECURITY_DIR", "scripts/apiary-security.sh create",
        "apiary-demo --security DEPLOY", "--security off", "docs/security.md",
        "what this station reads (the planner's status)"}) {
    EXPECT_TRUE(Has(unmatched, part)) << part << "\n" << unmatched;
  }
  EXPECT_LT(unmatched.find("DDS Security:"), unmatched.find("none of them publishes"));
  // A secured station: the swarm may be plain, or of another deployment.
  StationOptions secure = Plain(42);
  secure.security = "deploy/station";
  const std::string other = SilenceHint(secure, "x", 5, seen, false);
  for (const char* part : {"DDS Security on with the identity in deploy/station",
                           "a swarm in plain mode", "another deployment", "drop --security"}) {
    EXPECT_TRUE(Has(other, part)) << part << "\n" << other;
  }
  EXPECT_FALSE(Has(other, "has no credentials"));
  // Writers matched but quiet.
  seen.matched_writers = 3;
  const std::string quiet = SilenceHint(plain, "x", 20, seen, true);
  EXPECT_TRUE(Has(quiet, "still nothing received on domain 42 after 20 s")) << quiet;
  EXPECT_TRUE(Has(quiet, "3 writers of 4 other participants")) << quiet;
  EXPECT_TRUE(Has(quiet, "quiet")) << quiet;
  // Another network: what keeps multicast discovery apart.
  StationOptions net = Plain(42);
  net.network = "default";
  EXPECT_TRUE(Has(SilenceHint(net, "x", 5, {}, false), "multicast")) << "default network";
}

TEST(StationSilence, TheLivePageIsToldWhetherTheStationIsSilent) {
  SilenceWatch w(Plain(9), "x");
  const auto look = [] { return DomainSight{}; };
  Json j = StationJson(w, 0);
  EXPECT_EQ(j["silent"], false);
  EXPECT_TRUE(j["since_s"].is_null());
  EXPECT_EQ(j["hint"], "");
  ASSERT_TRUE(w.Update(5.0, 0, look));
  j = StationJson(w, 5.0);
  EXPECT_EQ(j["silent"], true);
  EXPECT_EQ(j["since_s"], 5.0);
  EXPECT_TRUE(Has(j["hint"].get<std::string>(), "nothing received on domain 9"));
  ASSERT_TRUE(w.Update(6.0, 1, look));
  EXPECT_EQ(StationJson(w, 6.0)["silent"], false);
  EXPECT_EQ(IdList({1, 2, 3}), "1, 2, 3");
  EXPECT_EQ(IdList({}), "none");
}

}  // namespace
}  // namespace apiary::service
