// The calibration file (host/scheduler/calibration.hpp): written and read back exactly, bad
// figures refused with file:line, the path beside a hardware file.
#include "host/scheduler/calibration.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace coverbal::scheduler {
namespace {

namespace fs = std::filesystem;

ForwardCalibration sample() {
  ForwardCalibration c;
  c.robot = "bot";
  c.plant = "sim {\"a\":1}";
  c.urdf_path = "/x/bot.urdf";
  c.hardware_path = "/x/bot.hardware.json";
  c.measured_at_utc = "2026-12-21T00:00:00Z";
  c.servo_lag_s = 0.0312345678901234;
  c.rest_arrival_early_s = -0.0123;
  c.moving_raw = {6, 0.031, 0.02, 0.04};
  c.rest_raw = {6, 0.043, 0.03, 0.05};
  c.moving_residual = {6, 0.001, -0.004, 0.006};
  c.rest_residual = {5, -0.002, -0.01, 0.003};
  c.passes = 2;
  c.within_bound = 11;
  c.strokes = 12;
  return c;
}

TEST(Calibration, RoundTripsExactly) {
  const ForwardCalibration c = sample();
  const ForwardCalibration d = parseCalibration(calibrationJson(c), "mem.json");
  EXPECT_EQ(d.robot, c.robot);
  EXPECT_EQ(d.plant, c.plant);
  EXPECT_EQ(d.hardware_path, c.hardware_path);
  EXPECT_EQ(d.servo_lag_s, c.servo_lag_s);  // bit for bit
  EXPECT_EQ(d.rest_arrival_early_s, c.rest_arrival_early_s);
  EXPECT_EQ(d.rest_residual.samples, 5);
  EXPECT_EQ(d.moving_raw.max_s, 0.04);
  EXPECT_EQ(d.within_bound, 11);
  EXPECT_EQ(d.strokes, 12);
  EXPECT_EQ(d.source, "mem.json");

  const fs::path dir = fs::temp_directory_path() / "coverbal-calibration-test";
  fs::remove_all(dir);
  const std::string path = (dir / "sub" / "bot.calibration.json").string();
  writeCalibration(path, c);
  const ForwardCalibration e = loadCalibration(path);
  EXPECT_EQ(e.servo_lag_s, c.servo_lag_s);
  EXPECT_EQ(e.source, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  fs::remove_all(dir);
}

TEST(Calibration, AppliesToTheForwardModel) {
  ForwardModelConfig f;
  EXPECT_EQ(f.servo_lag_s, 0.0);  // uncalibrated
  EXPECT_EQ(f.rest_arrival_early_s, 0.0);
  applyCalibration(sample(), f);
  EXPECT_EQ(f.servo_lag_s, sample().servo_lag_s);
  EXPECT_EQ(f.rest_arrival_early_s, sample().rest_arrival_early_s);
}

void expectRefused(const std::string& text, const std::string& expect) {
  try {
    parseCalibration(text, "cal.json");
    FAIL() << "accepted: " << text;
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cal.json:"), std::string::npos) << e.what();
  }
}

TEST(Calibration, BadFilesAreRefusedWithTheirPosition) {
  const std::string good = calibrationJson(sample());
  expectRefused("{", "cal.json");
  expectRefused("{\"servo_lag_s\": 0.02, \"rest_arrival_early_s\": 0}", "coverbal-calibration-1");
  std::string s = good;
  s.replace(s.find("\"servo_lag_s\": "), 15, "\"servo_lag_s\": 7, \"x\": ");
  expectRefused(s, "servo_lag_s: expected seconds in [0, 1]");
  s = good;
  s.replace(s.find("\"rest_arrival_early_s\": "), 24, "\"rest_arrival_early_s\": -3, \"y\": ");
  expectRefused(s, "rest_arrival_early_s");
  s = good;
  s.replace(s.find("\"servo_lag_s\": "), 15, "\"servo_lag_s\": \"fast\", \"x\": ");
  expectRefused(s, "servo_lag_s");
  s = good;
  const auto at = s.find("\"servo_lag_s\"");
  s.erase(at, s.find('\n', at) - at + 1);
  expectRefused(s, "servo_lag_s");
  try {
    loadCalibration("/nonexistent/robot.calibration.json");
    FAIL();
  } catch (const CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("coverbal calibrate"), std::string::npos);
  }
}

// A response model that is not one (unstable, no gain of 1, a negative delay) is refused with
// its position; one that is comes back exactly.
TEST(Calibration, BadResponseModelsAreRefused) {
  ForwardCalibration c = sample();
  c.servo.dt_s = 0.005;
  c.servo.delay_samples = 2;
  c.servo.a = {1.5, -0.6};
  c.servo.b = {0.1, 0.0, 0.0};  // 1 − Σa = 0.1: unit gain, stable poles
  ASSERT_TRUE(servoModelUsable(c.servo));
  const std::string good = calibrationJson(c);
  const ForwardCalibration back = parseCalibration(good, "cal.json");
  EXPECT_EQ(back.servo.a, c.servo.a);
  EXPECT_EQ(back.servo.b, c.servo.b);
  EXPECT_EQ(back.servo.delay_samples, 2);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    return s;
  };
  expectRefused(with("\"a\": [1.5, -0.59999999999999998]", "\"a\": [2.5, -0.5]"),
                "stable unit-gain response model");  // unstable (and not of unit gain)
  expectRefused(with("\"delay_samples\": 2", "\"delay_samples\": -1"), "delay_samples");
  expectRefused(with("\"dt_s\": 0.0050000000000000001", "\"dt_s\": 0"), "servo_model");
}

TEST(Calibration, TheFileSitsBesideTheHardwareFile) {
  EXPECT_EQ(defaultCalibrationPath("/r/bot.hardware.json"), "/r/bot.calibration.json");
  EXPECT_EQ(defaultCalibrationPath("hw.json"), "hw.json.calibration.json");
  EXPECT_EQ(simCalibrationPath("/r/bot.hardware.json"), "/r/bot.sim.calibration.json");
}

}  // namespace
}  // namespace coverbal::scheduler
