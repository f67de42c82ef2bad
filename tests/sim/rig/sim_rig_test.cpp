// The rig (plant + emulated servos) driven through JointDrives by joint-space commands.
#include "sim/rig/sim_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "sim/rig/direct_drives.hpp"

namespace coverbal::sim {
namespace {

class RigTest : public ::testing::Test {
 protected:
  RigTest()
      : hw_(config::loadHardwareConfig(config::referenceHardwarePath())),
        model_(config::loadRobot(config::referenceUrdfPath(), hw_)),
        config_(loadSimConfig(defaultSimConfigPath())),
        rig_(model_, config::referenceUrdfPath(), hw_, config_),
        drives_(rig_, config_.command_latency_sync_periods),
        rest_(config::restPose(model_, hw_)) {
    rig_.reset(rest_);
    drives_.reset();
  }

  int joint(const char* name) const { return model_.jointIndex(name); }

  // Runs `ticks` control periods; command(k, q_cmd) fills the command for tick k; each(k) observes.
  void run(int ticks, const std::function<void(int, std::vector<double>&)>& command,
           const std::function<void(int)>& each = {}) {
    std::vector<double> cmd = rest_, act(rest_.size());
    for (int k = 0; k < ticks; ++k) {
      command(k, cmd);
      last_return_ = drives_.cycle(rig_.now_ns(), cmd.data(), act.data());
      rig_.advanceControlPeriod();
      if (each) each(k);
    }
  }

  config::HardwareConfig hw_;
  model::RobotModel model_;
  SimConfig config_;
  SimRig rig_;
  DirectDrives drives_;
  std::vector<double> rest_;
  hal::DriveReturn last_return_ = hal::DriveReturn::kOk;
};

TEST_F(RigTest, ClockAdvancesInExactControlPeriods) {
  run(1000, [](int, std::vector<double>&) {});
  EXPECT_EQ(rig_.now_ns(), 1'000'000'000);
  EXPECT_EQ(rig_.plant().stepCount(), 1000 * rig_.servosPerControl());
}

TEST_F(RigTest, RestPoseIsHeldAgainstGravity) {
  run(2000, [](int, std::vector<double>&) {});
  for (int j = 0; j < model_.numJoints(); ++j)
    EXPECT_NEAR(rig_.plant().position_rad(j), rest_[static_cast<std::size_t>(j)], 0.02)
        << model_.joints()[static_cast<std::size_t>(j)].name;
}

TEST_F(RigTest, CommandTakesEffectOneSyncLater) {
  const int elbow = joint("r_elbow");
  // Tick 10 (t = 10 ms) is a SYNC instant (500 Hz): the command sent then is applied at the next
  // SYNC (12 ms).
  run(
      14,
      [&](int k, std::vector<double>& cmd) {
        cmd[static_cast<std::size_t>(elbow)] =
            k >= 10 ? -0.5 : rest_[static_cast<std::size_t>(elbow)];
      },
      [&](int k) {
        const double target = rig_.servo(elbow).target_rad();
        const double expected = k < 12 ? rest_[static_cast<std::size_t>(elbow)] : -0.5;
        EXPECT_DOUBLE_EQ(target, expected) << "tick " << k;
      });
}

TEST_F(RigTest, CommandsPastTheLimitsNeverMoveAJointPastItsLimit) {
  double worst_excess = 0.0;
  run(
      3000,
      [&](int k, std::vector<double>& cmd) {
        // Alternate between 0.5 rad beyond each end of every joint's range, every 0.5 s.
        for (int j = 0; j < model_.numJoints(); ++j) {
          const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
          cmd[static_cast<std::size_t>(j)] =
              (k / 500) % 2 ? lim.lower_rad - 0.5 : lim.upper_rad + 0.5;
        }
      },
      [&](int) {
        for (int j = 0; j < model_.numJoints(); ++j) {
          const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
          const double q = rig_.plant().position_rad(j);
          worst_excess = std::max({worst_excess, q - lim.upper_rad, lim.lower_rad - q});
        }
      });
  EXPECT_LE(worst_excess, 0.0);
  // The joints did reach their ends (the command was not simply ignored).
  EXPECT_NEAR(rig_.plant().position_rad(joint("head_pan")),
              model_.joints()[static_cast<std::size_t>(joint("head_pan"))].limits.lower_rad, 0.05);
}

TEST_F(RigTest, InjectedDriveFaultStopsEveryJointAndHoldsIt) {
  const int pitch = joint("l_shoulder_pitch");
  const int pan = joint("head_pan");
  std::vector<double> q_at_stop;
  run(
      1500,
      [&](int k, std::vector<double>& cmd) {
        const double t = 1e-3 * k;
        // A brisk gesture-like motion: 1 rad/s peaks on the shoulder and the head.
        cmd[static_cast<std::size_t>(pitch)] = -0.6 * (1.0 - std::cos(1.6 * t));
        cmd[static_cast<std::size_t>(pan)] = 0.6 * std::sin(1.6 * t);
        if (k == 700) drives_.injectFault(joint("r_elbow"));
        if (k == 1000) {
          q_at_stop.resize(cmd.size());
          rig_.plant().positions(q_at_stop.data());
        }
      },
      [&](int k) {
        if (k > 700) {
          EXPECT_EQ(last_return_, hal::DriveReturn::kFault);
        }
        for (int j = 0; j < model_.numJoints(); ++j) {
          const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
          ASSERT_LE(rig_.plant().position_rad(j), lim.upper_rad);
          ASSERT_GE(rig_.plant().position_rad(j), lim.lower_rad);
        }
      });
  EXPECT_EQ(drives_.fault().kind, hal::FaultKind::kDriveFault);
  EXPECT_EQ(drives_.fault().joint, joint("r_elbow"));
  for (int j = 0; j < model_.numJoints(); ++j) {
    EXPECT_NE(rig_.servo(j).mode(), ServoMode::kTracking);
    // At rest up to the servo's dither of a few encoder counts.
    EXPECT_LT(std::abs(rig_.plant().velocity_rad_s(j)), 0.05)
        << model_.joints()[static_cast<std::size_t>(j)].name;
    // Held: no drift in the last half second beyond the settling of the hold (the servos'
    // integral torque is frozen at the stop, when it still held part of the motion's following
    // error: a joint settles ~1 mrad onto its hold equilibrium).
    EXPECT_NEAR(rig_.plant().position_rad(j), q_at_stop[static_cast<std::size_t>(j)], 2e-3)
        << model_.joints()[static_cast<std::size_t>(j)].name;
  }
}

// Lag of the joint behind a smooth command, by cross-correlation over candidate delays.
TEST_F(RigTest, PlantLagsItsCommand) {
  const int pitch = joint("r_shoulder_pitch");
  std::vector<double> cmd_log, q_log;
  run(
      4000,
      [&](int k, std::vector<double>& cmd) {
        cmd[static_cast<std::size_t>(pitch)] =
            -0.5 + 0.4 * std::sin(6.283185307179586 * 0.5 * 1e-3 * k);
        cmd_log.push_back(cmd[static_cast<std::size_t>(pitch)]);
      },
      [&](int) { q_log.push_back(rig_.plant().position_rad(pitch)); });
  int best_lag = 0;
  double best_err = 1e300;
  for (int lag = 0; lag < 300; ++lag) {
    double err = 0.0;
    for (std::size_t k = 1000; k < cmd_log.size(); ++k) {
      const double d = q_log[k] - cmd_log[k - static_cast<std::size_t>(lag)];
      err += d * d;
    }
    if (err < best_err) best_err = err, best_lag = lag;
  }
  // The servos' integral action removes the steady following error of a PD loop on a smooth
  // command: what is left is the SYNC latency, interpolation and transient error (~12 ms).
  EXPECT_GE(best_lag, 5);    // ms
  EXPECT_LE(best_lag, 150);  // ms
}

TEST_F(RigTest, SameCommandsGiveBitIdenticalRuns) {
  auto motion = [&](int k, std::vector<double>& cmd) {
    for (int j = 0; j < model_.numJoints(); ++j) {
      const auto& lim = model_.joints()[static_cast<std::size_t>(j)].limits;
      const double mid = 0.5 * (lim.lower_rad + lim.upper_rad);
      cmd[static_cast<std::size_t>(j)] =
          mid + 0.3 * (lim.upper_rad - lim.lower_rad) * std::sin(1e-3 * k * (1.0 + 0.1 * j));
    }
  };
  std::vector<double> first;
  run(1500, motion, [&](int) {
    for (int j = 0; j < model_.numJoints(); ++j) first.push_back(rig_.plant().position_rad(j));
  });
  rig_.reset(rest_);
  drives_.reset();
  std::size_t i = 0;
  bool identical = true;
  run(1500, motion, [&](int) {
    for (int j = 0; j < model_.numJoints(); ++j)
      identical = identical && first[i++] == rig_.plant().position_rad(j);
  });
  EXPECT_TRUE(identical);
}

}  // namespace
}  // namespace coverbal::sim
