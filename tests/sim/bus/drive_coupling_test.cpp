// The rig driven through JointDrives by the HAL's Cia402Drives over the emulated CAN buses: the
// code path of the real robot, with the plant behind the drive emulators.
#include "sim/bus/drive_coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hal/cia402/cia402_drives.hpp"

namespace coverbal::sim {
namespace {

cia402::EmulatedRobotOptions externalPhysics() {
  cia402::EmulatedRobotOptions o;
  o.follow = cia402::FollowMode::kExternal;
  return o;
}

class DriveCouplingTest : public ::testing::Test {
 protected:
  DriveCouplingTest()
      : hw_(config::loadHardwareConfig(config::referenceHardwarePath())),
        model_(config::loadRobot(config::referenceUrdfPath(), hw_)),
        config_(loadSimConfig(defaultSimConfigPath())),
        rest_(config::restPose(model_, hw_)),
        rig_(model_, config::referenceUrdfPath(), hw_, config_),
        robot_(model_, hw_, externalPhysics(), rest_),
        coupling_(rig_, robot_),
        drives_(model_, hw_, robot_.masterBuses()),
        command_(rest_),
        actual_(rest_.size()) {
    rig_.reset(rest_);
    coupling_.start();
  }

  // One lock-step tick: the target side's drives cycle, then the drive emulators, the plant and
  // the encoders.
  hal::DriveReturn tick() {
    const std::int64_t now = rig_.now_ns();
    const hal::DriveReturn r = drives_.cycle(now, command_.data(), actual_.data());
    coupling_.drivesStep(now);
    rig_.advanceControlPeriod();
    coupling_.publishActuals();
    return r;
  }

  hal::DriveReturn enable() {
    hal::DriveReturn r = hal::DriveReturn::kNotReady;
    for (int k = 0; k < 3000 && r != hal::DriveReturn::kOk; ++k) r = tick();
    return r;
  }

  config::HardwareConfig hw_;
  model::RobotModel model_;
  SimConfig config_;
  std::vector<double> rest_;
  SimRig rig_;
  cia402::EmulatedRobot robot_;
  DriveCoupling coupling_;
  cia402::Cia402Drives drives_;
  std::vector<double> command_, actual_;
};

TEST_F(DriveCouplingTest, DrivesBootAndEnableWithoutMovingTheRobot) {
  ASSERT_EQ(enable(), hal::DriveReturn::kOk);
  for (int j = 0; j < model_.numJoints(); ++j) {
    EXPECT_TRUE(robot_.operationEnabled(j));
    EXPECT_NEAR(rig_.plant().position_rad(j), rest_[static_cast<std::size_t>(j)], 0.02);
    // Position actual as the target sees it: the encoder, through TPDO1 and the scaling.
    EXPECT_NEAR(actual_[static_cast<std::size_t>(j)], rig_.servo(j).measured_rad(), 1e-3);
  }
}

TEST_F(DriveCouplingTest, CommandsReachTheServoOneSyncLaterAndMoveTheJoint) {
  ASSERT_EQ(enable(), hal::DriveReturn::kOk);
  while ((rig_.now_ns() / rig_.controlPeriod_ns()) % 2 != 0) tick();  // a SYNC instant (500 Hz)
  const int elbow = model_.jointIndex("l_elbow");
  const double goal = -0.9;
  command_[static_cast<std::size_t>(elbow)] = goal;
  tick();  // SYNC + RPDO with the new target
  EXPECT_NE(rig_.servo(elbow).target_rad(),
            robot_.scaling(elbow).toRad(robot_.scaling(elbow).toCounts(goal)));
  tick();
  tick();  // the next SYNC applied it
  EXPECT_DOUBLE_EQ(rig_.servo(elbow).target_rad(),
                   robot_.scaling(elbow).toRad(robot_.scaling(elbow).toCounts(goal)));
  for (int k = 0; k < 1500; ++k) tick();
  // The servo's integral action holds the goal against the forearm's weight (a PD loop sagged
  // ~0.02 rad here).
  EXPECT_NEAR(rig_.plant().position_rad(elbow), goal, 0.003);
  EXPECT_NEAR(actual_[static_cast<std::size_t>(elbow)], rig_.plant().position_rad(elbow), 1e-4);
}

TEST_F(DriveCouplingTest, DriveFaultStopsEveryDriveOnEveryBusAndTheRobotHolds) {
  ASSERT_EQ(enable(), hal::DriveReturn::kOk);
  const int pitch = model_.jointIndex("r_shoulder_pitch");
  hal::DriveReturn r = hal::DriveReturn::kOk;
  for (int k = 0; k < 600; ++k) {
    command_[static_cast<std::size_t>(pitch)] =
        rest_[static_cast<std::size_t>(pitch)] - 0.5 * (1.0 - std::cos(2.0 * 1e-3 * k));
    if (k == 300) coupling_.injectFault(model_.jointIndex("l_wrist"));
    r = tick();
  }
  EXPECT_EQ(r, hal::DriveReturn::kFault);
  EXPECT_EQ(drives_.fault().kind, hal::FaultKind::kEmergency);
  EXPECT_EQ(drives_.fault().joint, model_.jointIndex("l_wrist"));
  EXPECT_TRUE(robot_.allStopped());
  std::vector<double> before(rest_.size());
  rig_.plant().positions(before.data());
  for (int k = 0; k < 100; ++k) tick();
  for (int j = 0; j < model_.numJoints(); ++j) {
    EXPECT_NE(rig_.servo(j).mode(), ServoMode::kTracking);
    // Held: over 100 ms nothing moved by more than a few encoder counts of dither.
    EXPECT_NEAR(rig_.plant().position_rad(j), before[static_cast<std::size_t>(j)], 2e-4)
        << model_.joints()[static_cast<std::size_t>(j)].name;
  }
}

}  // namespace
}  // namespace coverbal::sim
