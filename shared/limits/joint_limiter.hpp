// Joint limit enforcement for the commanded positions (like ros2_control's joint_limits, with the
// previous command as reference): each tick, the new command q of joint i satisfies
//   lower_i + margin <= q <= upper_i - margin            (position, rad)
//   |q - q_prev| / dt <= v_max_i                          (velocity, rad/s)
//   |(q - q_prev)/dt - v_prev| / dt <= a_max_i            (acceleration, rad/s^2)
// and, so that the position bound can always be honoured without breaking the acceleration
// bound, the velocity toward a position bound is limited to what can still be braked to zero
// before it: q_prev + v dt + v^2 / (2 a_max) <= bound. This invariant carries from tick to tick,
// so the three limits hold together at every tick for any requested target, NaN included
// (a non-finite target is treated as "hold": decelerate to a stop).
// Model/Data split: JointLimiter is configuration, LimiterState the previous command. RT-safe.
// The target's RT loop applies it (target::Controller); the host's planner runs it where it
// predicts the target's commands (motor::MotorPlanner::trackedWrists).
#pragma once

#include <array>
#include <cstdint>

#include "shared/model/robot_model.hpp"

namespace coverbal::limits {

inline constexpr int kMaxJoints = 32;
// The target's default: commands stay this far inside the URDF's position limits (rad).
inline constexpr double kDefaultPositionMarginRad = 0.02;

struct JointLimit {
  double lower_rad = 0.0;  // with the margin applied
  double upper_rad = 0.0;
  double velocity_rad_s = 0.0;
  double acceleration_rad_s2 = 0.0;
};

struct LimiterState {
  int n = 0;
  std::array<double, kMaxJoints> q_rad{};    // previous command
  std::array<double, kMaxJoints> v_rad_s{};  // previous command velocity
};

class JointLimiter {
 public:
  // Throws std::invalid_argument when the margin leaves no range or a limit is not positive.
  // velocity_scale in (0, 1] scales every velocity limit (a slower robot for commissioning).
  JointLimiter(const model::RobotModel& model, double position_margin_rad,
               double velocity_scale = 1.0);

  int numJoints() const { return n_; }
  const JointLimit& limit(int i) const { return limits_[static_cast<std::size_t>(i)]; }

  // Starts from measured positions (zero velocity). Positions outside the limits are kept (the
  // limiter then only moves them inward).
  void reset(const double* q_rad, LimiterState& s) const;

  // One tick of dt_s toward target_rad (per joint; non-finite: hold). velocity_cap_rad_s (<= 0:
  // none) caps every joint's speed further, e.g. for the slow move to rest. Joints whose bit is
  // set in approach_mask treat their target as a point to stop at (braking in time, no overshoot
  // of a static target such as a hand preset or the rest pose); leave it clear for a moving
  // reference such as the IK's output. Writes the new command into s (q and v). Returns the
  // number of joints whose request was changed by a limit; changed_mask (if given) gets their
  // bits.
  static constexpr std::uint32_t kApproachAll = ~std::uint32_t{0};
  int step(const double* target_rad, double dt_s, LimiterState& s, double velocity_cap_rad_s = 0.0,
           std::uint32_t approach_mask = 0, std::uint32_t* changed_mask = nullptr) const;

  // Decelerates every joint to zero velocity within its acceleration limit (hold).
  void brake(double dt_s, LimiterState& s) const;

  static bool stopped(const LimiterState& s);

 private:
  int n_ = 0;
  std::array<JointLimit, kMaxJoints> limits_{};
};

}  // namespace coverbal::limits
