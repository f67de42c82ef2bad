// coverbal calibrate on the simulated plant, small enough for the sanitizer presets (two test
// utterances; the whole plants are calibrate_plant_test), and which calibration a run picks.
#include "host/calibrate/calibrate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/calibrate/calibration_lookup.hpp"
#include "tests/host/calibrate/calibrate_test_support.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::calibrate {
namespace {

namespace fs = std::filesystem;

using testing::armVariant;
using testing::outDir;
using testing::print;
using testing::writeFile;

// coverbal calibrate on two test utterances, two passes (the same code as on the full set, small
// enough for the sanitizer presets): a response model and a lag a position servo shows.
TEST(Calibrate, TwoTestUtterancesIdentifyTheRobot) {
  CalibrateOptions o;
  o.moves_path = "tests/host/calibrate/fixtures/two_moves.murml";
  o.passes = 2;
  o.work_dir = outDir("two").string();
  const CalibrateResult r = calibrate(o);
  print(r);
  const auto& c = r.calibration;
  EXPECT_EQ(c.passes, 2);
  EXPECT_EQ(c.strokes, 4);
  EXPECT_TRUE(c.servo.valid());
  EXPECT_GT(c.servo_lag_s, 0.005);
  EXPECT_LT(c.servo_lag_s, 0.2);
  EXPECT_EQ(c.plant, simPlantName(""));
  // Written and read back as the planner will read it.
  const std::string file = (outDir("two-file") / "r.calibration.json").string();
  scheduler::writeCalibration(file, c);
  const scheduler::ForwardCalibration back = scheduler::loadCalibration(file);
  EXPECT_EQ(back.servo.a, c.servo.a);
  EXPECT_EQ(back.servo.b, c.servo.b);
  EXPECT_EQ(back.servo.delay_samples, c.servo.delay_samples);
  EXPECT_EQ(back.entry_bias_rest_s, c.entry_bias_rest_s);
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
