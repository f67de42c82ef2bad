#include "sim/bus/drive_coupling.hpp"

#include <string>

namespace coverbal::sim {

DriveCoupling::DriveCoupling(SimRig& rig, cia402::EmulatedRobot& robot,
                             int command_latency_sync_periods)
    : rig_(rig), robot_(robot) {
  if (robot.numJoints() != rig.numJoints())
    throw SimConfigError("sim: the emulated robot has " + std::to_string(robot.numJoints()) +
                         " drives, the plant " + std::to_string(rig.numJoints()) + " joints");
  if (command_latency_sync_periods < 1 || command_latency_sync_periods > 100)
    throw SimConfigError("sim: drives.command_latency_sync_periods = " +
                         std::to_string(command_latency_sync_periods) +
                         ": the CiA 402 drives need 1..100 (a synchronous RPDO is applied at the "
                         "next SYNC at the earliest)");
  const auto n = static_cast<std::size_t>(rig.numJoints());
  last_sync_.assign(n, 0);
  enabled_.assign(n, 0);
  delay_ = command_latency_sync_periods - 1;
  applied_.assign(n * static_cast<std::size_t>(delay_), 0.0);
  head_.assign(n, 0);
  filled_.assign(n, 0);
}

void DriveCoupling::start() {
  for (int j = 0; j < rig_.numJoints(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    last_sync_[k] = robot_.drive(j).stats().sync_count;
    enabled_[k] = 0;
    head_[k] = 0;
    filled_[k] = 0;
    rig_.servo(j).quickStop();  // not enabled: braked
  }
  publishActuals();
}

void DriveCoupling::drivesStep(std::int64_t now_ns) {
  robot_.step(now_ns);
  for (int j = 0; j < rig_.numJoints(); ++j) {
    const auto k = static_cast<std::size_t>(j);
    JointServo& servo = rig_.servo(j);
    const bool enabled = robot_.operationEnabled(j);
    if (enabled && !enabled_[k]) servo.enable();  // the master enabled with target = actual
    if (!enabled && enabled_[k]) servo.quickStop();
    enabled_[k] = enabled ? 1 : 0;
    const std::uint64_t syncs = robot_.drive(j).stats().sync_count;
    if (syncs != last_sync_[k]) {
      if (delay_ == 0) {
        if (enabled) servo.setTarget(robot_.commandedTargetRad(j));
      } else {
        // Every SYNC's applied target enters the ring, enabled or not (a drive that is not
        // enabled applies its position actual), so the servo gets what the drive applied delay_
        // SYNCs ago. The master sends SYNC from its cycle, at most one per control tick, so one
        // SYNC per step is all there is to count.
        double* ring = applied_.data() + k * static_cast<std::size_t>(delay_);
        const int slot = head_[k];
        const double due_rad = ring[slot];
        const bool have_due = filled_[k] == delay_;
        ring[slot] = robot_.commandedTargetRad(j);
        head_[k] = slot + 1 == delay_ ? 0 : slot + 1;
        if (!have_due) ++filled_[k];
        if (enabled && have_due) servo.setTarget(due_rad);
      }
    }
    last_sync_[k] = syncs;
  }
}

void DriveCoupling::publishActuals() {
  for (int j = 0; j < rig_.numJoints(); ++j)
    robot_.setPositionActualRad(j, rig_.servo(j).measured_rad());
}

void DriveCoupling::injectFault(int joint, std::uint16_t emcy_error_code,
                                std::uint8_t error_register) {
  if (joint < 0 || joint >= rig_.numJoints()) return;
  robot_.drive(joint).triggerFault(emcy_error_code, error_register);
  rig_.servo(joint).fault();
}

}  // namespace coverbal::sim
