#include "sim/controllers/target_sim_controller.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace coverbal::sim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

target::ControllerConfig atHardwareRate(target::ControllerConfig c,
                                        const config::HardwareConfig& hw) {
  c.rate_hz = hw.control_rate_hz;
  return c;
}

double checkedEpoch(double epoch_s, std::uint64_t utterance_id) {
  if (!(epoch_s > 0.0) || !std::isfinite(epoch_s))
    throw std::invalid_argument(
        "TargetSimController: epoch_s must be > 0 s of sim time (the controller ignores a START "
        "with epoch <= 0); got " +
        std::to_string(epoch_s));
  if (utterance_id == 0)
    throw std::invalid_argument("TargetSimController: utterance_id must be non-zero");
  return epoch_s;
}

void poseOf(const ik::ArmTarget& t, frames::ArmGoal& g) {
  g.p_WH = t.p_WH;
  g.R_WH = t.R_WH;
  g.w_position = t.w_position;
  g.w_orientation_H = t.w_orientation_H;
}

}  // namespace

TargetSimController::RecordingDrives::RecordingDrives(hal::JointDrives& inner) : inner_(inner) {
  if (inner.numJoints() > target::kMaxJoints)
    throw std::invalid_argument("TargetSimController: " + std::to_string(inner.numJoints()) +
                                " joints; the target supports at most " +
                                std::to_string(target::kMaxJoints));
  q_command_rad.fill(kNaN);
  q_actual_rad.fill(kNaN);
}

hal::DriveReturn TargetSimController::RecordingDrives::cycle(std::int64_t now_ns,
                                                             const double* q_command,
                                                             double* q_actual) {
  last = inner_.cycle(now_ns, q_command, q_actual);
  const int n = inner_.numJoints();
  for (int i = 0; i < n; ++i) {
    q_command_rad[static_cast<std::size_t>(i)] = q_command[i];
    q_actual_rad[static_cast<std::size_t>(i)] = q_actual[i];
  }
  return last;
}

TargetSimController::TargetSimController(const model::RobotModel& model,
                                         const config::HardwareConfig& hw, hal::JointDrives& drives,
                                         double epoch_s, std::uint64_t utterance_id,
                                         target::ControllerConfig config)
    : model_(model),
      utterance_id_(utterance_id),
      epoch_ns_(std::llround(checkedEpoch(epoch_s, utterance_id) * 1e9)),
      drives_(drives),
      controller_(model, hw, drives_, atHardwareRate(std::move(config), hw)) {
  msgs::UtteranceCommand start;
  start.kind = msgs::CommandKind::kStart;
  start.utterance_id = utterance_id_;
  start.epoch_realtime_ns = epoch_ns_;
  sendCommand(start);
}

std::string TargetSimController::describe() const {
  std::ostringstream s;
  s << "target::Controller (target/rt) at " << 1.0 / controller_.dt() << " Hz, utterance "
    << utterance_id_ << ", epoch " << 1e-9 * static_cast<double>(epoch_ns_) << " s";
  return s.str();
}

void TargetSimController::deliver(const frames::TaskFrame& frame) {
  // A refusal is counted by the controller itself (frames_dropped_queue_full), as on the robot.
  (void)controller_.pushFrame(frame);
}

void TargetSimController::tick(std::int64_t now_ns) {
  controller_.tick(now_ns);
}

void TargetSimController::endOfStream() {
  msgs::UtteranceCommand end;
  end.kind = msgs::CommandKind::kEnd;
  end.utterance_id = utterance_id_;
  sendCommand(end);
}

void TargetSimController::sendCommand(const msgs::UtteranceCommand& c) {
  msgs::UtteranceCommand cmd = c;
  if (cmd.command_seq == 0) cmd.command_seq = ++command_seq_;
  if (!controller_.pushCommand(cmd))
    throw std::runtime_error(
        "TargetSimController: the controller's command handoff is full (tick the controller "
        "between commands)");
}

void TargetSimController::record(TickRecord& out) const {
  const target::SupervisorState state = controller_.state();
  const bool sampled =
      state != target::SupervisorState::kStarting && state != target::SupervisorState::kFault;
  const target::Reference& ref = controller_.reference();
  out.have_reference = sampled && ref.valid;
  frames::TaskFrame& f = out.reference;
  if (out.have_reference) {
    f.utterance_id = controller_.frameBuffer().utterance();
    f.sequence = controller_.frameBuffer().lastSequence();
    f.plan_time_ns = controller_.planTimeNs();
    for (std::size_t a = 0; a < f.arm.size(); ++a) {
      f.arm[a].active = ref.arm_active[a];
      f.arm[a].hand = ref.hand[a];
      poseOf(ref.arm[a], f.arm[a]);
    }
    f.gaze_active = ref.gaze.active;
    f.p_WG = ref.gaze.p_WG;
  } else {
    f = frames::TaskFrame{};
    f.plan_time_ns = controller_.planTimeNs();
  }
  const bool tracking = state == target::SupervisorState::kTracking;
  const auto n = static_cast<std::size_t>(model_.numJoints());
  for (std::size_t i = 0; i < n && i < out.q_ik.size(); ++i) {
    out.q_ik[i] = tracking ? controller_.jointTarget()[i] : kNaN;
    out.q_command[i] = drives_.q_command_rad[i];
    out.q_measured[i] = drives_.q_actual_rad[i];
  }
  out.supervisor = target::toString(state);
  out.drive_return = static_cast<int>(drives_.last);
}

}  // namespace coverbal::sim
