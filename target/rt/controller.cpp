#include "target/rt/controller.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "shared/ik/tracking_step.hpp"
#include "shared/msgs/idl/coverbal.h"

namespace coverbal::target {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The IK's bounds sit just inside the limiter's, so the limiter never has to cut an IK step.
ik::IkConfig trackingConfig(ik::IkConfig c, const model::RobotModel& m,
                            const std::vector<double>& rest) {
  c = ik::withRestPosture(std::move(c), m, rest);
  c.position_margin_rad = std::max(c.position_margin_rad, 0.0);
  return c;
}

}  // namespace

const char* toString(SupervisorState s) {
  switch (s) {
    case SupervisorState::kStarting:
      return "starting";
    case SupervisorState::kIdle:
      return "idle";
    case SupervisorState::kTracking:
      return "tracking";
    case SupervisorState::kStopping:
      return "stopping";
    case SupervisorState::kHolding:
      return "holding";
    case SupervisorState::kResting:
      return "resting";
    case SupervisorState::kFault:
      return "fault";
  }
  return "?";
}

std::uint8_t toWire(SupervisorState s) {
  switch (s) {
    case SupervisorState::kStarting:
      return coverbal_msgs_SUPERVISOR_STARTING;
    case SupervisorState::kTracking:
      return coverbal_msgs_SUPERVISOR_TRACKING;
    case SupervisorState::kStopping:
      return coverbal_msgs_SUPERVISOR_STOPPING;
    case SupervisorState::kFault:
      return coverbal_msgs_SUPERVISOR_FAULT;
    case SupervisorState::kIdle:
    case SupervisorState::kHolding:
    case SupervisorState::kResting:
      return coverbal_msgs_SUPERVISOR_IDLE;
  }
  return coverbal_msgs_SUPERVISOR_FAULT;
}

Controller::Controller(const model::RobotModel& model, const config::HardwareConfig& hw,
                       hal::JointDrives& drives, ControllerConfig config)
    : model_(model),
      drives_(drives),
      config_(std::move(config)),
      dt_s_(config_.rate_hz > 0 ? 1.0 / config_.rate_hz : 0.0),
      limiter_(model, config_.position_margin_rad, config_.velocity_scale),
      ik_(model, trackingConfig(config_.ik, model, config::restPose(model, hw))),
      ikd_(model),
      n_(model.numJoints()),
      monotonic_clock_(config_.monotonic_clock ? config_.monotonic_clock
                                               : &default_monotonic_clock_) {
  if (!(config_.rate_hz > 0.0 && config_.rate_hz <= 20000.0))
    throw std::invalid_argument("ControllerConfig: rate_hz must be in (0, 20000]");
  if (config_.stream_timeout_ns <= 0 || config_.rest_delay_ns < 0)
    throw std::invalid_argument(
        "ControllerConfig: stream_timeout_ns must be > 0, rest_delay_ns >= 0");
  if (!(config_.rest_speed_rad_s > 0.0))
    throw std::invalid_argument("ControllerConfig: rest_speed_rad_s must be > 0");
  if (drives.numJoints() != n_)
    throw std::invalid_argument("Controller: the drives have " +
                                std::to_string(drives.numJoints()) + " joints, the model " +
                                std::to_string(n_));
  if (ik_.config().position_margin_rad < config_.position_margin_rad)
    throw std::invalid_argument(
        "ControllerConfig: ik.position_margin_rad must be >= position_margin_rad");
  const std::vector<double> rest = config::restPose(model, hw);
  for (int i = 0; i < n_; ++i) {
    const JointLimit& l = limiter_.limit(i);
    rest_[static_cast<std::size_t>(i)] =
        std::clamp(rest[static_cast<std::size_t>(i)], l.lower_rad, l.upper_rad);
  }
  hand_preset_ = {hw.hand_presets.open_rad, hw.hand_presets.closed_rad,
                  hw.hand_presets.pointing_rad};
  for (int a = 0; a < model::kNumArms; ++a) {
    hand_joint_[static_cast<std::size_t>(a)] = model.handJoint(static_cast<model::Side>(a));
    if (hand_joint_[static_cast<std::size_t>(a)] >= 0)
      hand_mask_ |= std::uint32_t{1} << hand_joint_[static_cast<std::size_t>(a)];
  }
  q_send_.fill(kNaN);
  cmd_.n = n_;
  publish(0);
}

bool Controller::pushFrame(const frames::TaskFrame& frame) {
  if (frame_q_.tryPush(frame)) return true;
  frames_dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool Controller::pushCommand(const msgs::UtteranceCommand& command) {
  return command_q_.tryPush(command);
}

bool Controller::pollState(RtState* out) {
  ControllerStatus s;
  const std::uint64_t seq = status_.read(s);
  out->stamp_realtime_ns = s.stamp_ns;
  out->supervisor_state = toWire(s.state);
  out->utterance_id = s.utterance_id;
  out->last_sequence = s.last_sequence;
  out->plan_time_ns = s.plan_time_ns;
  out->rt_ticks = s.counters.ticks;
  out->rt_overruns = s.counters.rt_overruns;
  out->fault_kind = static_cast<std::uint8_t>(s.fault.kind);
  out->fault_joint = s.fault.joint;
  out->first_frame_utterance_id = s.first_frame_utterance_id;
  out->first_frame_realtime_ns = s.first_frame_ns;
  out->first_frame_monotonic_ns = s.first_frame_monotonic_ns;
  out->num_joints = std::min(s.num_joints, kMaxStateJoints);
  for (int i = 0; i < out->num_joints; ++i) {
    out->q_rad[static_cast<std::size_t>(i)] = s.q_actual_rad[static_cast<std::size_t>(i)];
    out->qd_rad_s[static_cast<std::size_t>(i)] = s.v_command_rad_s[static_cast<std::size_t>(i)];
  }
  const bool fresh = seq != polled_seq_;
  polled_seq_ = seq;
  return fresh;
}

void Controller::enterStopping(bool rest_without_delay) {
  frames_.clear();
  ended_ = false;
  rest_without_delay_ = rest_without_delay;
  if (state_ == SupervisorState::kTracking || state_ == SupervisorState::kResting ||
      state_ == SupervisorState::kHolding || state_ == SupervisorState::kIdle)
    state_ = SupervisorState::kStopping;
}

void Controller::handleCommand(const msgs::UtteranceCommand& c, std::int64_t now_ns) {
  ++counters_.commands;
  switch (c.kind) {
    case msgs::CommandKind::kStart:
      if (c.utterance_id == 0 || c.epoch_realtime_ns <= 0) {
        ++counters_.commands_ignored;
        return;
      }
      ++counters_.starts;
      frames_.begin(c.utterance_id);
      epoch_ns_ = c.epoch_realtime_ns;
      ended_ = false;
      first_frame_utterance_ = c.utterance_id;
      first_frame_pending_ = true;
      first_frame_ns_ = 0;
      first_frame_monotonic_ns_ = 0;
      return;
    case msgs::CommandKind::kCancel:
      if (!frames_.running() || c.utterance_id != frames_.utterance()) {
        ++counters_.commands_ignored;
        return;
      }
      ++counters_.cancels;
      enterStopping(true);
      return;
    case msgs::CommandKind::kStop:
      ++counters_.stops;
      if (state_ == SupervisorState::kFault) {
        fault_ack_ = true;
        return;
      }
      enterStopping(false);
      hold_since_ns_ = now_ns;  // a stop while holding restarts the hold
      return;
    case msgs::CommandKind::kEnd:
      if (!frames_.running() || c.utterance_id != frames_.utterance()) {
        ++counters_.commands_ignored;
        return;
      }
      ++counters_.ends;
      ended_ = true;
      return;
    case msgs::CommandKind::kStreamTimeout:
      if (!frames_.running()) {
        ++counters_.commands_ignored;
        return;
      }
      ++counters_.stream_timeouts;
      enterStopping(false);
      return;
  }
  ++counters_.commands_ignored;
}

void Controller::tick(std::int64_t now_ns) {
  tick(now_ns, TickTiming{});
}

void Controller::tick(std::int64_t now_ns, const TickTiming& timing) {
  ++counters_.ticks;
  counters_.rt_overruns = timing.overruns;

  msgs::UtteranceCommand c;
  while (command_q_.tryPop(c)) handleCommand(c, now_ns);
  plan_ns_ = now_ns - epoch_ns_;  // after the commands: a START sets the epoch
  frames::TaskFrame f;
  while (frame_q_.tryPop(f)) {
    const FrameCheck r = frames_.insert(f, plan_ns_, config_.frame_limits);
    if (r == FrameCheck::kOk) {
      ++counters_.frames_accepted;
      if (first_frame_pending_ && f.utterance_id == first_frame_utterance_) {
        first_frame_pending_ = false;
        first_frame_ns_ = now_ns;
        first_frame_monotonic_ns_ = monotonic_clock_->nowNs();
      }
    } else
      ++counters_.frames_rejected[static_cast<std::size_t>(r)];
  }
  counters_.frames_dropped_queue_full = frames_dropped_.load(std::memory_order_relaxed);

  // Drive status of the last cycle.
  if (last_drive_ == hal::DriveReturn::kFault || last_drive_ == hal::DriveReturn::kBusError) {
    if (state_ != SupervisorState::kFault) {
      drives_.stopAll();
      fault_ = drives_.fault();
      ++counters_.drive_faults;
      frames_.clear();
      state_ = SupervisorState::kFault;
      fault_ack_ = false;
    }
  } else if (last_drive_ == hal::DriveReturn::kNotReady) {
    if (state_ != SupervisorState::kStarting) {
      ++counters_.drive_not_ready;
      if (state_ != SupervisorState::kFault) state_ = SupervisorState::kStarting;
    }
  } else if (state_ == SupervisorState::kStarting ||
             (state_ == SupervisorState::kFault && fault_ack_)) {
    // Drives ok: start from where the joints actually are.
    limiter_.reset(q_actual_.data(), cmd_);
    fault_ = hal::DriveFault{};
    fault_ack_ = false;
    state_ = SupervisorState::kHolding;
    hold_since_ns_ = now_ns;
  }

  // Stream supervision.
  if (state_ != SupervisorState::kStarting && state_ != SupervisorState::kFault) {
    frames_.sample(plan_ns_, ref_, static_cast<std::int64_t>(std::llround(dt_s_ * 1e9)));
    const bool starved = ref_.starved_ns > config_.stream_timeout_ns;
    if (state_ == SupervisorState::kTracking && (!frames_.running() || !ref_.valid || starved)) {
      if (!ended_) ++counters_.stream_timeouts;
      enterStopping(false);
    } else if (state_ != SupervisorState::kTracking && state_ != SupervisorState::kStopping &&
               frames_.running() && ref_.valid && !starved) {
      state_ = SupervisorState::kTracking;
    }
  }

  int limited = 0;
  switch (state_) {
    case SupervisorState::kStarting:
    case SupervisorState::kFault:
      // Nothing is commanded: the drives keep (or, after a fault, are held at) their position.
      q_send_.fill(kNaN);
      break;
    case SupervisorState::kTracking: {
      track(plan_ns_);
      // A hand's preset step is slewed by design (approach): only the arms' and head's
      // requests cut by a limit count as limited.
      std::uint32_t changed = 0;
      limiter_.step(target_.data(), dt_s_, cmd_, 0.0, hand_mask_, &changed);
      limited = std::popcount(changed & ~hand_mask_);
      break;
    }
    case SupervisorState::kStopping:
      limiter_.brake(dt_s_, cmd_);
      if (JointLimiter::stopped(cmd_)) {
        state_ = SupervisorState::kHolding;
        hold_since_ns_ = now_ns;
      }
      break;
    case SupervisorState::kHolding:
      limiter_.brake(dt_s_, cmd_);
      if (rest_without_delay_ || now_ns - hold_since_ns_ >= config_.rest_delay_ns) {
        rest_without_delay_ = false;
        state_ = SupervisorState::kResting;
      }
      break;
    case SupervisorState::kResting: {
      limited = limiter_.step(rest_.data(), dt_s_, cmd_, config_.rest_speed_rad_s,
                              JointLimiter::kApproachAll);
      bool at_rest = JointLimiter::stopped(cmd_);
      for (int i = 0; i < n_ && at_rest; ++i)
        at_rest = std::abs(cmd_.q_rad[static_cast<std::size_t>(i)] -
                           rest_[static_cast<std::size_t>(i)]) < 1e-9;
      if (at_rest) state_ = SupervisorState::kIdle;
      break;
    }
    case SupervisorState::kIdle:
      limiter_.brake(dt_s_, cmd_);
      break;
  }
  if (limited > 0) ++counters_.limited_ticks;
  if (state_ != SupervisorState::kStarting && state_ != SupervisorState::kFault)
    for (int i = 0; i < n_; ++i)
      q_send_[static_cast<std::size_t>(i)] = cmd_.q_rad[static_cast<std::size_t>(i)];

  last_drive_ = drives_.cycle(now_ns, q_send_.data(), q_actual_.data());
  publish(now_ns);
}

void Controller::track(std::int64_t plan_ns) {
  (void)plan_ns;
  const std::array<ik::IkStatus, model::kNumArms> st = ik::trackingStep(
      ik_, cmd_.q_rad.data(), ref_.arm_active, ref_.arm, ref_.gaze, dt_s_, ikd_, target_.data());
  for (int a = 0; a < model::kNumArms; ++a) {
    const std::size_t as = static_cast<std::size_t>(a);
    if (!ref_.arm_active[as]) continue;
    if (st[as] == ik::IkStatus::kInvalidTarget) ++counters_.ik_invalid;
    if (st[as] == ik::IkStatus::kCollisionLimited) ++counters_.ik_collision_ticks;
    const int hj = hand_joint_[as];
    if (hj >= 0)
      target_[static_cast<std::size_t>(hj)] = hand_preset_[static_cast<std::size_t>(ref_.hand[as])];
  }
}

void Controller::publish(std::int64_t now_ns) {
  ControllerStatus s;
  s.stamp_ns = now_ns;
  s.state = state_;
  s.utterance_id = frames_.running() ? frames_.utterance() : 0;
  s.last_sequence = frames_.lastSequence();
  s.plan_time_ns = plan_ns_;
  s.fault = fault_;
  s.counters = counters_;
  s.first_frame_utterance_id = first_frame_utterance_;
  s.first_frame_ns = first_frame_ns_;
  s.first_frame_monotonic_ns = first_frame_monotonic_ns_;
  s.num_joints = n_;
  for (int i = 0; i < n_; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    s.q_command_rad[k] = cmd_.q_rad[k];
    s.v_command_rad_s[k] = cmd_.v_rad_s[k];
    s.q_actual_rad[k] = q_actual_[k];
  }
  status_.write(s);
}

}  // namespace coverbal::target
