// `coverbal calibrate --target` against a running coverbal-target (emulated CiA 402 drives on
// virtual CAN) over DDS on loopback: the test moves are performed on the target, their onsets
// measured from its joint states, and the robot's own calibration file written with a servo lag
// a position-servoed arm shows; perform --target then finds it as the robot's.
#include <gtest/gtest.h>

#include <filesystem>

#include "shared/util/json.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/process.hpp"

namespace coverbal::calibrate {
namespace {

TEST(CalibrateTarget, MeasuresTheTargetOverDds) {
  msgs::DdsSettings settings = testing::uniqueDdsSettings();
  testing::tolerantTiming(&settings);
  const auto env = testing::peerEnvironment(settings);
  testing::ChildProcess target({COVERBAL_TARGET_BIN, "--virtual-can"}, env);
  ASSERT_TRUE(target.started());
  ASSERT_TRUE(target.waitForOutput("drives enabled, running", std::chrono::seconds(60)))
      << target.out();
  const std::string out = std::string(COVERBAL_CALIBRATE_TEST_OUT) + "/target";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const std::string file = out + "/robot.calibration.json";
  const auto r = testing::runProcess(
      {COVERBAL_BIN, "calibrate", "--target", "--no-audio", "--wait", "60", "--passes", "2",
       "--moves", "tests/host/calibrate/fixtures/two_moves.murml", "--keep-runs", out + "/runs",
       "--out", file},
      env, std::chrono::seconds(500), true);
  ASSERT_EQ(r.exit_code, 0) << r.out << target.out();
  EXPECT_NE(r.out.find("wrote " + file), std::string::npos) << r.out;
  const json::Value c = json::parseFile(file);
  EXPECT_EQ(c.at("plant").asString().rfind("target", 0), 0u) << c.at("plant").asString();
  EXPECT_EQ(c.at("robot").asString(), "coverbal_upper_body");
  // The virtual-CAN drives follow their commands with the emulated servo's lag: a few ms to a
  // hundred, never nothing and never seconds.
  const double lag = c.at("servo_lag_s").asNumber();
  EXPECT_GT(lag, 0.0);
  EXPECT_LT(lag, 0.2);
  EXPECT_EQ(c.at("passes").asInt(), 2);
  EXPECT_GE(c.at("strokes").asInt(), 4);
  target.signal(SIGTERM);
  const auto done = target.wait(std::chrono::seconds(60));
  EXPECT_EQ(done.exit_code, 0) << done.out;
}

// No coverbal-target answers on the partition: calibrate stops with exit 1 and says so, and
// writes no calibration file.
TEST(CalibrateTarget, NoTargetIsAnErrorAndWritesNothing) {
  msgs::DdsSettings settings = testing::uniqueDdsSettings();
  const auto env = testing::peerEnvironment(settings);
  const std::string out = std::string(COVERBAL_CALIBRATE_TEST_OUT) + "/no-target";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const std::string file = out + "/robot.calibration.json";
  const auto r = testing::runProcess(
      {COVERBAL_BIN, "calibrate", "--target", "--no-audio", "--wait", "1", "--passes", "2",
       "--moves", "tests/host/calibrate/fixtures/two_moves.murml", "--out", file},
      env, std::chrono::seconds(120), true);
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("no coverbal-target"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(file));
}

}  // namespace
}  // namespace coverbal::calibrate
