// A stand-in for the target's RT loop behind RtPort, for DDS tests: it records what the bridge
// hands over and answers every pollState with a fresh state that echoes the newest frame
// (q[0] = its sequence, q[1] = its left wrist x, m) and a supervisor state driven by the commands
// (START -> TRACKING, stream timeout / CANCEL / STOP -> STOPPING, END keeps TRACKING).
// A test double: it uses a mutex, which the real RT loop's handoffs must not.
#pragma once

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "shared/msgs/idl/coverbal.h"
#include "target/dds/rt_port.hpp"

namespace coverbal::testing {

class FakeRtLoop : public target::RtPort {
 public:
  explicit FakeRtLoop(int num_joints = 14) : num_joints_(num_joints) {}

  bool pushFrame(const frames::TaskFrame& frame) override {
    std::lock_guard lock(mutex_);
    if (refuse_frames_) return false;
    frames_.push_back(frame);
    return true;
  }
  bool pushCommand(const msgs::UtteranceCommand& command) override {
    // A slow handoff on START (set by a test): the bridge's reader thread is held up here.
    if (command.kind == msgs::CommandKind::kStart) std::this_thread::sleep_for(start_delay());
    std::lock_guard lock(mutex_);
    commands_.push_back(command);
    switch (command.kind) {
      case msgs::CommandKind::kStart:
        supervisor_ = coverbal_msgs_SUPERVISOR_TRACKING;
        utterance_ = command.utterance_id;
        break;
      case msgs::CommandKind::kEnd:
        break;
      default:
        supervisor_ = coverbal_msgs_SUPERVISOR_STOPPING;
        utterance_ = 0;
    }
    return true;
  }
  bool pollState(target::RtState* out) override {
    std::lock_guard lock(mutex_);
    target::RtState s;
    s.stamp_realtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
    s.supervisor_state = supervisor_;
    s.utterance_id = utterance_;
    s.rt_ticks = ++ticks_;
    s.num_joints = num_joints_;
    if (!frames_.empty()) {
      s.last_sequence = frames_.back().sequence;
      s.plan_time_ns = frames_.back().plan_time_ns;
      s.q_rad[0] = frames_.back().sequence;
      s.q_rad[1] = frames_.back().arm[0].p_WH.x();
    }
    *out = s;
    return true;
  }

  std::vector<frames::TaskFrame> frames() const {
    std::lock_guard lock(mutex_);
    return frames_;
  }
  std::vector<msgs::UtteranceCommand> commands() const {
    std::lock_guard lock(mutex_);
    return commands_;
  }
  int countCommands(msgs::CommandKind kind) const {
    std::lock_guard lock(mutex_);
    int n = 0;
    for (const auto& c : commands_) n += c.kind == kind;
    return n;
  }
  // Every later START blocks the bridge's reader for this long before it is handed over.
  void delayStarts(std::chrono::milliseconds d) {
    std::lock_guard lock(mutex_);
    start_delay_ = d;
  }
  void refuseFrames(bool refuse) {
    std::lock_guard lock(mutex_);
    refuse_frames_ = refuse;
  }

 private:
  mutable std::mutex mutex_;
  int num_joints_;
  std::chrono::milliseconds start_delay() const {
    std::lock_guard lock(mutex_);
    return start_delay_;
  }
  bool refuse_frames_ = false;
  std::chrono::milliseconds start_delay_{0};
  std::vector<frames::TaskFrame> frames_;
  std::vector<msgs::UtteranceCommand> commands_;
  std::uint8_t supervisor_ = coverbal_msgs_SUPERVISOR_IDLE;
  std::uint64_t utterance_ = 0;
  std::uint64_t ticks_ = 0;
};

}  // namespace coverbal::testing
