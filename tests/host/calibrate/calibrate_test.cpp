// coverbal calibrate on the simulated plant: the shipped calibration of the reference robot is
// what its default plant measures now; plants that lag more measure more lag; the last pass puts
// the test strokes on their affiliates; which calibration a run picks.
#include "host/calibrate/calibrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "host/calibrate/calibration_lookup.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::calibrate {
namespace {

namespace fs = std::filesystem;

fs::path outDir(const std::string& name) {
  const fs::path d = fs::path(COVERBAL_CALIBRATE_TEST_OUT) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string writeFile(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// The reference plant with the arm's drives changed (sim config JSON, every other field default).
std::string armVariant(const fs::path& dir, const std::string& name, const std::string& arm,
                       int latency_sync_periods = 1) {
  return writeFile(dir / (name + ".json"), "{\"drives\": {\"command_latency_sync_periods\": " +
                                               std::to_string(latency_sync_periods) +
                                               ", \"arm\": " + arm + "}}");
}

void print(const CalibrateResult& r) {
  std::printf("%s", calibrationReport(r).c_str());
}

// What the last pass shows: every test stroke measured, and (the point of it) on its affiliate.
void expectValidated(const CalibrateResult& r) {
  const auto& c = r.calibration;
  EXPECT_EQ(c.passes, 3);
  EXPECT_TRUE(c.servo.valid()) << "no response model identified";
  EXPECT_EQ(c.strokes, 12);
  EXPECT_EQ(c.moving_residual.samples + c.rest_residual.samples, c.strokes) << "a stroke missed";
  EXPECT_LE(std::abs(c.moving_residual.median_s), 0.005);
  EXPECT_LE(std::abs(c.rest_residual.median_s), 0.005);
  EXPECT_GE(c.within_bound, c.strokes - 1);
}

// The reference robot's calibration file, shipped beside its hardware file, is what
// `coverbal calibrate` measures on the default plant at this commit (the sim is deterministic:
// to the bit; a change of the plant, the drives or the planner that moves it fails here, and
// `coverbal calibrate` writes the new one).
TEST(Calibrate, ShippedCalibrationIsWhatTheDefaultPlantMeasures) {
  const std::string shipped = scheduler::simCalibrationPath(config::referenceHardwarePath());
  ASSERT_TRUE(fs::exists(shipped)) << shipped;
  const scheduler::ForwardCalibration file = scheduler::loadCalibration(shipped);
  CalibrateOptions o;
  o.work_dir = outDir("default").string();
  const CalibrateResult r = calibrate(o);
  print(r);
  EXPECT_EQ(file.plant, simPlantName(""));
  EXPECT_EQ(file.robot, r.calibration.robot);
  EXPECT_NEAR(r.calibration.servo_lag_s, file.servo_lag_s, 1e-9);
  EXPECT_NEAR(r.calibration.rest_arrival_early_s, file.rest_arrival_early_s, 1e-9);
  // A position servo lags its command: tens of ms on this plant, not zero and not seconds.
  EXPECT_GT(r.calibration.servo_lag_s, 0.005);
  EXPECT_LT(r.calibration.servo_lag_s, 0.2);
  expectValidated(r);
}

// A plant whose arm servos are slower (3 Hz closed-loop, no velocity feed-forward) and whose
// commands wait 5 SYNC periods lags far more: calibration measures it, and with its figures the
// test strokes are on their affiliates again.
TEST(Calibrate, ASlowerPlantMeasuresMoreLag) {
  const fs::path dir = outDir("slow");
  const std::string slow =
      armVariant(dir, "slow",
                 "{\"bandwidth_hz\": 3.0, \"damping_ratio\": 1.0, \"velocity_feedforward\": 0.0, "
                 "\"integral_hz\": 1.0, \"torque_limit_scale\": 1.0}",
                 5);
  CalibrateOptions o;
  o.sim_config_path = slow;
  o.work_dir = (dir / "runs").string();
  const CalibrateResult r = calibrate(o);
  print(r);
  const scheduler::ForwardCalibration reference =
      scheduler::loadCalibration(scheduler::simCalibrationPath(config::referenceHardwarePath()));
  // Following a ramp a critically damped servo without feed-forward lags 2 zeta / w_n: 106 ms at
  // 3 Hz, against ~37 ms at 6 Hz with 0.3 feed-forward; 4 more SYNC periods add 8 ms.
  EXPECT_GT(r.calibration.servo_lag_s, reference.servo_lag_s + 0.04);
  EXPECT_EQ(r.calibration.plant, simPlantName(slow));
  // With its figures the postures are on their affiliates in the median. (A slow arm lags a
  // moving stroke's path by more than the onset radius: most of those miss their start, and the
  // few that enter do so late; the sync benchmark reports them.)
  const auto& c = r.calibration;
  EXPECT_TRUE(c.servo.valid());
  EXPECT_EQ(c.rest_residual.samples, 6);
  EXPECT_LE(std::abs(c.rest_residual.median_s), 0.015);
}

TEST(CalibrationLookup, PicksTheFileOfThisRobotAndPlant) {
  const fs::path dir = outDir("lookup");
  const std::string plant_a = writeFile(dir / "plant_a.json", "{}");  // the default plant
  const std::string plant_b =
      armVariant(dir, "plant_b",
                 "{\"bandwidth_hz\": 4.0, \"damping_ratio\": 1.0, \"velocity_feedforward\": 0.3, "
                 "\"integral_hz\": 1.0, \"torque_limit_scale\": 1.0}");
  const std::string robot =
      config::loadRobot(config::referenceUrdfPath(),
                        config::loadHardwareConfig(config::referenceHardwarePath()))
          .name();
  scheduler::ForwardCalibration b;
  b.robot = robot;
  b.plant = simPlantName(plant_b);
  b.servo_lag_s = 0.077;
  scheduler::writeCalibration(calibrationPathFor(plant_b, "", robot, false), b);
  EXPECT_EQ(calibrationPathFor(plant_b, "", robot, false),
            (dir / ("plant_b." + robot + ".calibration.json")).string());

  CalibrationRequest rq;
  rq.calibrate_if_missing = false;
  rq.sim_config_path = plant_b;
  CalibrationChoice c = chooseCalibration(rq);
  ASSERT_TRUE(c.calibration);
  EXPECT_EQ(c.calibration->servo_lag_s, 0.077);

  // plant_a (the default plant's parameters) has no file beside it: the reference robot's own,
  // measured on the same parameters, is found beside the hardware file.
  rq.sim_config_path = plant_a;
  c = chooseCalibration(rq);
  ASSERT_TRUE(c.calibration);
  EXPECT_EQ(c.calibration->source, scheduler::simCalibrationPath(config::referenceHardwarePath()));

  // A file measured on another plant is not taken for this one.
  b.plant = simPlantName(plant_a);
  scheduler::writeCalibration(calibrationPathFor(plant_b, "", robot, false), b);
  rq.sim_config_path = plant_b;
  c = chooseCalibration(rq);
  EXPECT_FALSE(c.calibration);
  ASSERT_FALSE(c.notes.empty());
  EXPECT_NE(c.notes.back().find("uncalibrated"), std::string::npos) << c.notes.back();

  // none: uncalibrated, whatever exists.
  rq.explicit_path = "none";
  c = chooseCalibration(rq);
  EXPECT_FALSE(c.calibration);
  scheduler::ForwardModelConfig f;
  f.servo_lag_s = 0.5;
  applyChoice(c, f);
  EXPECT_EQ(f.servo_lag_s, 0.0);

  // An explicit file of another robot is an error naming it.
  b.robot = "another_robot";
  const std::string other = (dir / "other.calibration.json").string();
  scheduler::writeCalibration(other, b);
  rq.explicit_path = other;
  try {
    chooseCalibration(rq);
    FAIL() << "accepted another robot's calibration";
  } catch (const scheduler::CalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("another_robot"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace coverbal::calibrate
