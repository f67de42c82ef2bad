// What the DDS bridge (target/dds/bridge.hpp) needs from the RT loop: the two ends of its
// lock-free handoffs that live on non-RT threads. The RT loop's controller implements it over its
// frame handoff (host -> RT) and state mailbox (RT -> host); the bridge never touches the RT
// thread otherwise, and DDS never runs on it.
// Threading contract: pushFrame and pushCommand are called only from the bridge's reader thread
// (single producer), pollState only from its state thread (single consumer). Every call is
// non-blocking and allocation-free, so an implementation may be a bounded SPSC queue and a
// seqlock/triple-buffer mailbox.
#pragma once

#include <array>
#include <cstdint>

#include "shared/frames/task_frame.hpp"
#include "shared/msgs/control_msg.hpp"

namespace coverbal::target {

inline constexpr int kMaxStateJoints = 32;

// One snapshot of the RT loop, as its mailbox holds it. Joint vectors in RobotModel::joints()
// order.
struct RtState {
  std::int64_t stamp_realtime_ns = 0;  // CLOCK_REALTIME of the tick that produced it
  std::uint8_t supervisor_state = 0;   // coverbal_msgs_SUPERVISOR_*
  std::uint64_t utterance_id = 0;      // 0: none
  std::uint32_t last_sequence = 0;
  std::int64_t plan_time_ns = 0;
  std::uint64_t rt_ticks = 0;
  std::uint64_t rt_overruns = 0;
  std::uint8_t fault_kind = 0;  // hal::FaultKind
  std::int32_t fault_joint = -1;
  // The first frame the RT loop accepted for the newest START's utterance (0: none yet).
  std::uint64_t first_frame_utterance_id = 0;
  std::int64_t first_frame_realtime_ns = 0;   // tick time (stamp clock)
  std::int64_t first_frame_monotonic_ns = 0;  // CLOCK_MONOTONIC (ControllerConfig's clock)
  std::int32_t num_joints = 0;
  std::array<double, kMaxStateJoints> q_rad{};
  std::array<double, kMaxStateJoints> qd_rad_s{};
};

class RtPort {
 public:
  virtual ~RtPort() = default;
  // Validated frame into the RT loop's handoff. false: handoff full (the frame is dropped).
  virtual bool pushFrame(const frames::TaskFrame& frame) = 0;
  // Validated command (or the bridge's kStreamTimeout). false: queue full (dropped).
  virtual bool pushCommand(const msgs::UtteranceCommand& command) = 0;
  // true: *out holds a state newer than the one returned last time.
  virtual bool pollState(RtState* out) = 0;
};

}  // namespace coverbal::target
