// The whole target stack on the reference robot for the RT-loop benchmarks: Controller ->
// Cia402Drives (3 CiA 402 masters) -> virtual CAN buses -> 14 emulated drives (ideal followers),
// fed with an endless gesture-like frame stream of one utterance.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hal/cia402/cia402_drives.hpp"
#include "hal/cia402/emulated_robot.hpp"
#include "shared/config/hardware_config.hpp"
#include "target/rt/controller.hpp"
#include "tests/support/gesture_loop.hpp"

namespace coverbal::bench {

inline constexpr std::int64_t kMsNs = 1'000'000;

// Both arms on slow loops in front of the body (pointing weights), hands switching shape every
// second, gaze moving; frame k at plan time k * 50 ms (the host's 20 Hz stream).
inline frames::TaskFrame streamFrame(std::uint32_t k) {
  frames::TaskFrame f;
  f.utterance_id = 1;
  f.sequence = k + 1;
  f.plan_time_ns = static_cast<std::int64_t>(k) * 50 * kMsNs;
  testing::setGestureLoopArms(f, k);
  const double ph = k * 0.05;
  f.gaze_active = true;
  f.p_WG = Eigen::Vector3d(1.0, 0.4 * std::sin(ph), 0.6);
  return f;
}

struct RobotRig {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel model = config::loadRobot(config::referenceUrdfPath(), hw);
  std::vector<double> rest = config::restPose(model, hw);
  cia402::EmulatedRobot robot{model, hw, {}, rest};
  cia402::Cia402Drives drives{model, hw, robot.masterBuses()};
  target::Controller ctl{model, hw, drives};
  std::int64_t now_ns = 1000 * kMsNs;  // controller time base (the utterance epoch's)
  std::int64_t epoch_ns = 0;
  std::uint32_t next_frame = 0;

  // Frames up to 200 ms ahead of plan time: what the DDS bridge would have delivered.
  void feed() {
    while (static_cast<std::int64_t>(next_frame) * 50 * kMsNs < now_ns - epoch_ns + 200 * kMsNs)
      if (!ctl.pushFrame(streamFrame(next_frame++))) break;
  }
  // One tick of the controller and then of the drives (the drives answer on the bus as real
  // ones would in the same period), then the clock moves on.
  void tickAll() {
    feed();
    ctl.tick(now_ns);
    robot.step(now_ns);
    now_ns += kMsNs;
  }
  // Boots the drives (NMT, state machine), starts the utterance and settles into tracking (the
  // arms travel from rest to the stream first). Throws if the stack does not get there.
  void startTracking() {
    for (int i = 0; i < 5000 && ctl.state() == target::SupervisorState::kStarting; ++i) tickAll();
    if (ctl.state() == target::SupervisorState::kStarting)
      throw std::runtime_error("robot_rig: drives did not become ready within 5 s");
    epoch_ns = now_ns + 5 * kMsNs;
    msgs::UtteranceCommand start;
    start.kind = msgs::CommandKind::kStart;
    start.utterance_id = 1;
    start.epoch_realtime_ns = epoch_ns;
    ctl.pushCommand(start);
    for (int i = 0; i < 3000; ++i) tickAll();
    if (ctl.state() != target::SupervisorState::kTracking)
      throw std::runtime_error(std::string("robot_rig: controller is ") +
                               target::toString(ctl.state()) + ", not TRACKING, after 3 s");
  }
};

}  // namespace coverbal::bench
