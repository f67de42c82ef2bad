// coverbal calibrate on whole plants (the full test moves, three passes): the shipped calibration
// of the reference robot is what its default plant measures now; plants that lag more measure
// more lag; the last pass puts the test strokes on their affiliates. Minutes under a sanitizer
// (labelled sanitizer-slow: the release suite runs them; calibrate_test runs the same code on
// fewer moves under the sanitizers).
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

// What the last pass shows: every test stroke measured, and (the point of it) on its affiliate.
void expectValidated(const CalibrateResult& r) {
  const auto& c = r.calibration;
  EXPECT_EQ(c.passes, 3);
  EXPECT_TRUE(c.servo.valid()) << "no response model identified";
  EXPECT_EQ(c.strokes, 12);
  EXPECT_EQ(c.moving_residual.samples + c.rest_residual.samples, c.strokes) << "a stroke missed";
  EXPECT_LE(std::abs(c.moving_residual.median_s), 0.005);
  EXPECT_LE(std::abs(c.rest_residual.median_s), 0.005);
  // Two of the twelve outside ±20 ms on the default plant (since the response model runs on the
  // emulated commands): test stroke 2 (+89 ms: the left arm held out sideways falls behind its
  // command more than the linear response model, identified over all the moves, says) and
  // stroke 1 (-24 ms: the wrist off its path laterally, towards the stroke start).
  EXPECT_GE(c.within_bound, c.strokes - 2);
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

}  // namespace
}  // namespace coverbal::calibrate
