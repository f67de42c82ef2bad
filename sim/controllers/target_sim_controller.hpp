// The target's real RT controller (target::Controller, target/rt/controller.hpp) in the sim loop.
// Nothing of the controller is replaced: frames go through its lock-free frame handoff (as the
// DDS bridge's reader would push them), commands through its command handoff, and each sim tick
// calls its tick() with the simulated time, so it cycles the JointDrives it was built on
// (Cia402Drives on the emulated CAN buses, or the direct bridge) exactly as on the robot.
//
// Time base: the controller's time is sim time (ns since the run started). The constructor sends
// START(utterance_id, epoch = epoch_s) so plan time 0 falls at epoch_s of sim time; use the same
// epoch_s as SimRunOptions::epoch_s so the harness delivers frames at the right moments. When the
// frame source is exhausted the harness calls endOfStream(), which sends END (the host's "all
// frames sent"): the supervisor then stops once the last frame is past, without counting a stream
// timeout.
//
// The adapter sees the drives through a thin recording proxy, so the trace gets exactly what the
// controller sent (NaN while it commands nothing: STARTING, FAULT) and what it read back.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "sim/harness/sim_harness.hpp"
#include "target/rt/controller.hpp"

namespace coverbal::sim {

class TargetSimController final : public SimController {
 public:
  // Builds target::Controller on `drives`; sends START(utterance_id, epoch = epoch_s) through the
  // controller's command handoff so plan time 0 is at epoch_s of sim time. config.rate_hz is
  // taken from the hardware file (the rate the harness ticks at). Throws std::invalid_argument
  // for epoch_s <= 0 or utterance_id == 0 (the controller would ignore such a START), and what
  // target::Controller throws for an inconsistent config.
  TargetSimController(const model::RobotModel& model, const config::HardwareConfig& hw,
                      hal::JointDrives& drives, double epoch_s, std::uint64_t utterance_id = 1,
                      target::ControllerConfig config = {});
  std::string describe() const override;
  // -> controller.pushFrame; a refused frame (queue full) is counted by the controller
  // (ControllerCounters::frames_dropped_queue_full).
  void deliver(const frames::TaskFrame& frame) override;
  void tick(std::int64_t now_ns) override;  // -> controller.tick(now_ns)
  // Reference (as interpolated), IK/preset joint targets (NaN outside TRACKING), the command sent
  // and the measured joints, supervisor state, drive return.
  void record(TickRecord& out) const override;
  // The frame source is exhausted: END(utterance_id).
  void endOfStream() override;
  // END / CANCEL / STOP etc. through the command handoff (applied at the next tick). Throws
  // std::runtime_error if the handoff is full (more than Controller::kCommandQueue pending).
  void sendCommand(const msgs::UtteranceCommand& c);
  target::Controller& controller() { return controller_; }
  const target::Controller& controller() const { return controller_; }

 private:
  // Forwards to the harness's drives and keeps what crossed the interface on the last cycle.
  class RecordingDrives final : public hal::JointDrives {
   public:
    explicit RecordingDrives(hal::JointDrives& inner);
    int numJoints() const override { return inner_.numJoints(); }
    hal::DriveReturn cycle(std::int64_t now_ns, const double* q_command_rad,
                           double* q_actual_rad) override;
    void stopAll() override { inner_.stopAll(); }
    hal::DriveFault fault() const override { return inner_.fault(); }

    std::array<double, target::kMaxJoints> q_command_rad{};
    std::array<double, target::kMaxJoints> q_actual_rad{};
    hal::DriveReturn last = hal::DriveReturn::kNotReady;

   private:
    hal::JointDrives& inner_;
  };

  const model::RobotModel& model_;
  std::uint64_t utterance_id_;
  std::int64_t epoch_ns_;
  RecordingDrives drives_;
  target::Controller controller_;
  std::uint32_t command_seq_ = 0;
};

}  // namespace coverbal::sim
