// The rig driven through JointDrives by the HAL's Cia402Drives over the emulated CAN buses: the
// code path of the real robot, with the plant behind the drive emulators.
#include "sim/bus/drive_coupling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "hal/cia402/cia402_drives.hpp"

namespace coverbal::sim {
namespace {

cia402::EmulatedRobotOptions externalPhysics() {
  cia402::EmulatedRobotOptions o;
  o.follow = cia402::FollowMode::kExternal;
  return o;
}

// The rig, the emulated robot, the coupling and the target side's drives in lock-step.
// latency: the coupling's command_latency_sync_periods; nullopt builds it without the argument.
struct CouplingLoop {
  explicit CouplingLoop(std::optional<int> latency = std::nullopt)
      : hw_(config::loadHardwareConfig(config::referenceHardwarePath())),
        model_(config::loadRobot(config::referenceUrdfPath(), hw_)),
        config_(loadSimConfig(defaultSimConfigPath())),
        rest_(config::restPose(model_, hw_)),
        rig_(model_, config::referenceUrdfPath(), hw_, config_),
        robot_(model_, hw_, externalPhysics(), rest_),
        coupling_(latency ? DriveCoupling(rig_, robot_, *latency) : DriveCoupling(rig_, robot_)),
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

  // A target in rad as it reaches the drive: through the joint's counts.
  double onTheWire(int joint, double q_rad) const {
    return robot_.scaling(joint).toRad(robot_.scaling(joint).toCounts(q_rad));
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

class DriveCouplingTest : public ::testing::Test, protected CouplingLoop {};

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
  EXPECT_NE(rig_.servo(elbow).target_rad(), onTheWire(elbow, goal));
  tick();
  tick();  // the next SYNC applied it
  EXPECT_DOUBLE_EQ(rig_.servo(elbow).target_rad(), onTheWire(elbow, goal));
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

// drives.command_latency_sync_periods = N: the target the master sends in the cycle of a SYNC
// reaches the servo exactly N SYNC periods later, never a tick earlier or later. A new target
// every SYNC on three joints of two buses; N = 1 is the one-SYNC timing of the test above.
class DriveCouplingLatency : public ::testing::TestWithParam<int> {};

TEST_P(DriveCouplingLatency, ServoTargetTrailsTheCommandByExactlyTheLatency) {
  const int latency = GetParam();
  CouplingLoop loop(latency);
  ASSERT_EQ(loop.enable(), hal::DriveReturn::kOk);
  const std::vector<int> joints{loop.model_.jointIndex("l_elbow"),
                                loop.model_.jointIndex("r_shoulder_pitch"),
                                loop.model_.jointIndex("head_pan")};
  const std::int64_t period_ns = loop.rig_.controlPeriod_ns();
  const std::int64_t sync_ticks = loop.rig_.syncPeriod_ns(joints[0]) / period_ns;
  ASSERT_EQ(sync_ticks, 2);  // 500 Hz SYNC under the 1 kHz loop: a tick without SYNC in between
  for (int j : joints) ASSERT_EQ(loop.rig_.syncPeriod_ns(j), sync_ticks * period_ns);
  while ((loop.rig_.now_ns() / period_ns) % sync_ticks != 0) loop.tick();  // a SYNC instant

  const int syncs = 40;
  const auto ticks = static_cast<std::size_t>(syncs * sync_ticks);
  const auto delay = static_cast<std::size_t>(latency * sync_ticks);
  // sent[i][k]: joint i's target (on the wire) the master holds in tick k; got[i][k]: its
  // servo's target after tick k.
  std::vector<std::vector<double>> sent(joints.size()), got(joints.size());
  for (std::size_t k = 0; k < ticks; ++k) {
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const auto j = static_cast<std::size_t>(joints[i]);
      if (k % static_cast<std::size_t>(sync_ticks) == 0) {
        // 1 mrad more per SYNC (about 42 counts), towards the middle of the joint's range.
        const auto& lim = loop.model_.joints()[j].limits;
        const double towards = 0.5 * (lim.lower_rad + lim.upper_rad) > loop.rest_[j] ? 1.0 : -1.0;
        loop.command_[j] =
            loop.rest_[j] +
            towards * 1e-3 * static_cast<double>(k / static_cast<std::size_t>(sync_ticks) + 1);
      }
    }
    loop.tick();
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const auto j = static_cast<std::size_t>(joints[i]);
      sent[i].push_back(loop.onTheWire(joints[i], loop.command_[j]));
      got[i].push_back(loop.rig_.servo(joints[i]).target_rad());
    }
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const std::string& name = loop.model_.joints()[static_cast<std::size_t>(joints[i])].name;
    for (std::size_t k = 0; k < delay; ++k)
      EXPECT_NE(got[i][k], sent[i][0]) << name << ": the first new target arrived at tick " << k;
    for (std::size_t k = delay; k < ticks; ++k)
      ASSERT_DOUBLE_EQ(got[i][k], sent[i][k - delay]) << name << " at tick " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(SyncPeriods, DriveCouplingLatency, ::testing::Values(1, 2, 3, 5),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return "Latency" + std::to_string(p.param);
                         });

// Latency 1 is the coupling's default: built with 1 or without the argument, the servos get the
// same targets and the plant moves the same, bit for bit, through boot, enabling and motion.
TEST(DriveCouplingLatencyOne, IsTheDefaultBitForBit) {
  CouplingLoop plain, one(1);
  const int n = plain.model_.numJoints();
  for (int k = 0; k < 2500; ++k) {
    for (int j = 0; j < n; ++j) {
      const auto u = static_cast<std::size_t>(j);
      const auto& lim = plain.model_.joints()[u].limits;
      const double towards = 0.5 * (lim.lower_rad + lim.upper_rad) > plain.rest_[u] ? 1.0 : -1.0;
      const double t_s = 1e-3 * k;
      plain.command_[u] = one.command_[u] =
          plain.rest_[u] + (t_s < 1.0 ? 0.0 : towards * 0.2 * (1.0 - std::cos(3.0 * (t_s - 1.0))));
    }
    ASSERT_EQ(plain.tick(), one.tick()) << "tick " << k;
    for (int j = 0; j < n; ++j) {
      ASSERT_EQ(plain.rig_.servo(j).target_rad(), one.rig_.servo(j).target_rad())
          << plain.model_.joints()[static_cast<std::size_t>(j)].name << " at tick " << k;
      ASSERT_EQ(plain.rig_.plant().position_rad(j), one.rig_.plant().position_rad(j))
          << plain.model_.joints()[static_cast<std::size_t>(j)].name << " at tick " << k;
    }
  }
  // The comparison saw motion: the drives enabled and the joints followed the cosine.
  const int elbow = plain.model_.jointIndex("l_elbow");
  EXPECT_GT(std::abs(plain.rig_.plant().position_rad(elbow) -
                     plain.rest_[static_cast<std::size_t>(elbow)]),
            0.1);
}

TEST(DriveCouplingLatencyZero, IsRefusedNamingTheField) {
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel model = config::loadRobot(config::referenceUrdfPath(), hw);
  const SimConfig c = loadSimConfig(defaultSimConfigPath());
  const std::vector<double> rest = config::restPose(model, hw);
  SimRig rig(model, config::referenceUrdfPath(), hw, c);
  cia402::EmulatedRobot robot(model, hw, externalPhysics(), rest);
  try {
    DriveCoupling coupling(rig, robot, 0);
    FAIL() << "latency 0 was accepted";
  } catch (const SimConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("drives.command_latency_sync_periods = 0"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace coverbal::sim
