// The target's real-time controller: one deterministic tick turns the frames and commands that
// arrived through lock-free handoffs into one safe joint command for the drives.
//
// Per tick (tick(now_ns)):
//   1. commands (START with epoch, CANCEL, STOP, END, stream timeout) from the command queue;
//   2. frames from the frame queue, checked and stored (rejects counted by reason);
//   3. the safety supervisor's state machine (below), from the stream and the drives' last status;
//   4. TRACKING: the stored frames interpolated at plan time t = now - epoch, DLS IK per arm
//      (with joint-limit and self-collision avoidance), gaze for the head, hand presets; other
//      states: brake / hold / slow move to rest;
//   5. joint limits (position with margin, velocity, acceleration against the previous command);
//   6. JointDrives::cycle with the command; the state snapshot published.
//
// Supervisor: STARTING (drives not ready: nothing is commanded) -> HOLDING once the drives report
// ok (command := actual). HOLDING/RESTING/IDLE -> TRACKING while an utterance has frames to
// follow. TRACKING -> STOPPING when the reference runs out for longer than the stream timeout
// (default 100 ms; also a stream-timeout command from the DDS bridge), on STOP, on CANCEL of the
// running utterance, or after END once its last frame is past. STOPPING decelerates every joint
// within its acceleration limit -> HOLDING; after rest_delay -> RESTING (slow move to the rest
// pose; CANCEL goes there without the delay) -> IDLE at rest. Any drive fault or bus error ->
// FAULT: JointDrives::stopAll(), nothing commanded, latched until the drives are ok again and a
// STOP acknowledges it. Drives falling back to not-ready -> STARTING (re-synchronised from the
// actual positions when they return).
//
// Threads: pushFrame and pushCommand each from one producer thread (may be the same one, e.g. the
// DDS bridge's reader); pollState from one consumer thread; status() from any thread; tick() from
// the RT thread only. None of them blocks, allocates or throws. The constructor (configure time)
// allocates and throws std::invalid_argument / model errors with a message.
#pragma once

#include <array>
#include <cstdint>

#include "hal/drives/joint_drives.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/ik/dls_ik.hpp"
#include "shared/ik/tracking_config.hpp"
#include "shared/msgs/control_msg.hpp"
#include "shared/rt/seqlock.hpp"
#include "shared/rt/spsc_ring.hpp"
#include "target/dds/rt_port.hpp"
#include "target/rt/frame_buffer.hpp"
#include "shared/limits/joint_limiter.hpp"
#include "target/rt/rt_thread.hpp"

namespace coverbal::target {

using limits::JointLimit;
using limits::JointLimiter;
using limits::kMaxJoints;
using limits::LimiterState;

enum class SupervisorState : std::uint8_t {
  kStarting = 0,
  kIdle,
  kTracking,
  kStopping,
  kHolding,
  kResting,
  kFault,
};
const char* toString(SupervisorState s);
// The wire value (coverbal_msgs_SUPERVISOR_*): HOLDING and RESTING report as IDLE.
std::uint8_t toWire(SupervisorState s);

// The IK configuration the RT loop tracks with (shared with the host's forward model).
using ik::trackingIkConfig;

struct ControllerConfig {
  double rate_hz = 1000.0;  // tick rate; dt = 1/rate is used for every step
  std::int64_t stream_timeout_ns = 100'000'000;
  std::int64_t rest_delay_ns = 2'000'000'000;  // hold this long after a stop before resting
  double rest_speed_rad_s = 0.3;               // joint speed cap of the move to rest
  double position_margin_rad = limits::kDefaultPositionMarginRad;  // inside the URDF limits
  double velocity_scale = 1.0;  // fraction of the URDF velocity limits
  FrameLimits frame_limits;
  ik::IkConfig ik = trackingIkConfig();  // preferred posture defaults to the rest pose
  // Stamps the first accepted frame of each utterance (ControllerStatus::first_frame_*), read
  // once per utterance on the RT thread; nullptr: CLOCK_MONOTONIC. Not owned; must outlive the
  // controller. Only the status sees it: control never depends on it.
  const Clock* monotonic_clock = nullptr;
};

// Counters since start (monotonic).
struct ControllerCounters {
  std::uint64_t ticks = 0;
  std::uint64_t frames_accepted = 0;
  std::array<std::uint64_t, static_cast<int>(FrameCheck::kCount)> frames_rejected{};
  std::uint64_t frames_dropped_queue_full = 0;  // pushFrame refused (producer side)
  std::uint64_t commands = 0;
  std::uint64_t commands_ignored = 0;  // e.g. CANCEL of another utterance
  std::uint64_t starts = 0, stops = 0, cancels = 0, ends = 0;
  std::uint64_t stream_timeouts = 0;  // detected by the loop or raised by the bridge
  std::uint64_t drive_faults = 0;
  std::uint64_t drive_not_ready = 0;  // ticks with the drives not ready after start-up
  std::uint64_t limited_ticks = 0;    // ticks where a limit cut an arm's or the head's request
  std::uint64_t ik_invalid = 0;       // IK refused a target (cannot happen after the checks)
  std::uint64_t ik_collision_ticks = 0;
  std::uint64_t rt_overruns = 0;
};

struct ControllerStatus {
  std::int64_t stamp_ns = 0;
  SupervisorState state = SupervisorState::kStarting;
  std::uint64_t utterance_id = 0;
  std::uint32_t last_sequence = 0;
  std::int64_t plan_time_ns = 0;
  hal::DriveFault fault{};
  ControllerCounters counters{};
  // The newest START's utterance and the tick that accepted its first frame: tick time (the
  // stamp clock's time base) and ControllerConfig::monotonic_clock's. Both 0 until that frame;
  // a START resets them. The host compares the monotonic stamp with its own request time to
  // measure request -> first frame (same machine, or clocks synchronised: use the tick time).
  std::uint64_t first_frame_utterance_id = 0;
  std::int64_t first_frame_ns = 0;
  std::int64_t first_frame_monotonic_ns = 0;
  std::int32_t num_joints = 0;
  std::array<double, kMaxJoints> q_command_rad{};
  std::array<double, kMaxJoints> v_command_rad_s{};
  std::array<double, kMaxJoints> q_actual_rad{};
};

class Controller final : public RtPort, public Tickable {
 public:
  static constexpr std::size_t kFrameQueue = 256;
  static constexpr std::size_t kCommandQueue = 64;

  Controller(const model::RobotModel& model, const config::HardwareConfig& hw,
             hal::JointDrives& drives, ControllerConfig config = {});

  // --- non-RT side (RtPort) ---
  bool pushFrame(const frames::TaskFrame& frame) override;
  bool pushCommand(const msgs::UtteranceCommand& command) override;
  bool pollState(RtState* out) override;
  ControllerStatus status() const { return status_.read(); }

  // --- RT side ---
  // One tick at now_ns, in the time base of the utterance epochs (CLOCK_REALTIME on the robot,
  // simulated time in the sim). Deterministic: same inputs, same outputs, bit for bit.
  void tick(std::int64_t now_ns);
  void tick(std::int64_t now_ns, const TickTiming& timing) override;

  // Inspection (RT thread, or any thread while the loop is not running).
  SupervisorState state() const { return state_; }
  const LimiterState& command() const { return cmd_; }
  const ControllerCounters& counters() const { return counters_; }
  const JointLimiter& limiter() const { return limiter_; }
  const ik::IkData& ikData() const { return ikd_; }
  double dt() const { return dt_s_; }
  // The reference interpolated at the last tick (sampled outside STARTING and FAULT only).
  const Reference& reference() const { return ref_; }
  // The joint targets (IK, gaze, hand presets) the last TRACKING tick gave the limiter, rad.
  const std::array<double, kMaxJoints>& jointTarget() const { return target_; }
  std::int64_t planTimeNs() const { return plan_ns_; }  // plan time of the last tick
  const FrameBuffer& frameBuffer() const { return frames_; }

 private:
  void handleCommand(const msgs::UtteranceCommand& c, std::int64_t now_ns);
  void enterStopping(bool rest_without_delay);
  void track(std::int64_t plan_ns);
  void publish(std::int64_t now_ns);

  const model::RobotModel& model_;
  hal::JointDrives& drives_;
  ControllerConfig config_;
  double dt_s_;
  JointLimiter limiter_;
  ik::IkSolver ik_;
  ik::IkData ikd_;
  FrameBuffer frames_;
  Reference ref_;
  int n_;
  std::array<double, kMaxJoints> rest_{};
  std::array<double, 3> hand_preset_{};  // open, closed, pointing (HandShape order)
  std::array<int, model::kNumArms> hand_joint_{-1, -1};
  std::uint32_t hand_mask_ = 0;  // hand joints: preset targets, approached without overshoot

  // RT-thread state.
  SupervisorState state_ = SupervisorState::kStarting;
  LimiterState cmd_{};
  std::array<double, kMaxJoints> target_{};
  std::array<double, kMaxJoints> q_actual_{};
  std::array<double, kMaxJoints> q_send_{};
  hal::DriveReturn last_drive_ = hal::DriveReturn::kNotReady;
  hal::DriveFault fault_{};
  bool fault_ack_ = false;
  bool rest_without_delay_ = false;
  bool ended_ = false;
  std::int64_t epoch_ns_ = 0;
  std::int64_t plan_ns_ = 0;
  std::int64_t hold_since_ns_ = 0;
  std::uint64_t first_frame_utterance_ = 0;
  bool first_frame_pending_ = false;  // START taken, its first frame not yet accepted
  std::int64_t first_frame_ns_ = 0;
  std::int64_t first_frame_monotonic_ns_ = 0;
  ControllerCounters counters_{};
  PosixClock default_monotonic_clock_{CLOCK_MONOTONIC};
  const Clock* monotonic_clock_;

  // Handoffs.
  rt::SpscRing<frames::TaskFrame, kFrameQueue> frame_q_;
  rt::SpscRing<msgs::UtteranceCommand, kCommandQueue> command_q_;
  std::atomic<std::uint64_t> frames_dropped_{0};
  rt::SeqLock<ControllerStatus> status_;
  std::uint64_t polled_seq_ = 0;  // pollState's consumer thread only
};

}  // namespace coverbal::target
