// `coverbal perform --target` against a running coverbal-target (emulated CiA 402 drives on
// virtual CAN) over DDS on loopback: START acknowledged, every frame accepted, the robot tracks,
// joint states come back and are measured as in the sim; then SIGTERM stops the target.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "shared/util/json.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/process.hpp"

namespace coverbal::perform {
namespace {

TEST(PerformTarget, PerformsOnCoverbalTargetOverDds) {
  msgs::DdsSettings settings = testing::uniqueDdsSettings();
  testing::tolerantTiming(&settings);
  const auto env = testing::peerEnvironment(settings);
  testing::ChildProcess target({COVERBAL_TARGET_BIN, "--virtual-can"}, env);
  ASSERT_TRUE(target.started());
  ASSERT_TRUE(target.waitForOutput("drives enabled, running", std::chrono::seconds(60)))
      << target.out();
  const std::string out = std::string(COVERBAL_PERFORM_TEST_OUT) + "/target-beat";
  std::filesystem::remove_all(out);
  const auto r = testing::runProcess({COVERBAL_BIN, "perform", "examples/beat.murml", "--target",
                                      "--no-audio", "--quiet", "--wait", "60", "--out", out},
                                     env, std::chrono::seconds(180), true);
  ASSERT_EQ(r.exit_code, 0) << r.out << target.out();
  EXPECT_NE(r.out.find("on coverbal-target '" + settings.partition + "' over DDS"),
            std::string::npos)
      << r.out;
  const json::Value s = json::parseFile(out + "/summary.json");
  const std::int64_t frames = s.at("frames").asInt();
  bool tracked = false;
  for (const auto& e : s.at("supervisor_events").asArray())
    tracked |= e.asString().find("-> TRACKING") != std::string::npos;
  EXPECT_TRUE(tracked) << r.out;
  std::map<std::string, std::string> counters;
  for (const auto& c : s.at("controller_counters").asArray()) {
    const auto eq = c.asString().find('=');
    counters[c.asString().substr(0, eq)] = c.asString().substr(eq + 1);
  }
  EXPECT_EQ(counters["frames_accepted"], std::to_string(frames)) << r.out;
  EXPECT_EQ(counters["frames_rejected"], "0") << r.out;
  // Joint states read back over the utterance (the target publishes them at tens of Hz).
  EXPECT_GT(s.at("trace_rows").asInt(), 50) << r.out;
  ASSERT_EQ(s.at("gestures").asArray().size(), 1u);
  EXPECT_TRUE(std::filesystem::file_size(out + "/joint_states.csv") > 1000);
  // Produced at run time from the robot's joint states: the chunk's blackboard stepped through
  // its whole life cycle while it ran, its stroke onset seen on the joint states.
  EXPECT_TRUE(s.at("runtime").at("on").asBool());
  const json::Value tl = json::parseFile(out + "/timeline.json");
  const auto& states = tl.at("chunks").asArray().at(0).at("states").asArray();
  ASSERT_EQ(states.size(), 7u) << r.out;
  EXPECT_EQ(states.back().at("state").asString(), "Done");
  EXPECT_NE(states.at(5).at("why").asString().find("stroke onset"), std::string::npos);

  // A BML block on the same target: its progress comes on stdout as JSON lines while it runs
  // (issue 22 item 2), the stroke's onset as the joint states show it, the block's end last.
  const std::string bml_out = std::string(COVERBAL_PERFORM_TEST_OUT) + "/target-bml";
  std::filesystem::remove_all(bml_out);
  const auto b = testing::runProcess(
      {COVERBAL_BIN, "perform", "tests/host/murml/fixtures/bml/kitchen_point.bml", "--bind",
       "table=LocLowerChest LocPeripheryRight LocFar", "--target", "--no-audio", "--quiet",
       "--wait", "60", "--out", bml_out},
      env, std::chrono::seconds(180), true);
  ASSERT_EQ(b.exit_code, 0) << b.out << target.out();
  std::vector<json::Value> lines;
  std::istringstream in(b.out);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("{\"bml\": ", 0) == 0) lines.push_back(json::parse(line, "stdout"));
  ASSERT_GE(lines.size(), 10u) << b.out;
  EXPECT_EQ(lines.front().at("id").asString(), "bml1:start");
  EXPECT_EQ(lines.back().at("id").asString(), "bml1:end");
  bool onset = false;
  for (const auto& l : lines)
    if (l.at("id").asString() == "bml1:plate1:strokeStart") {
      onset = l.at("measured").asBool();
      EXPECT_NEAR(l.at("t_s").asNumber(), l.at("planned_s").asNumber(), 0.2) << b.out;
    }
  EXPECT_TRUE(onset) << b.out;
  target.signal(SIGTERM);
  const auto done = target.wait(std::chrono::seconds(60));
  EXPECT_EQ(done.exit_code, 0) << done.out;
}

}  // namespace
}  // namespace coverbal::perform
