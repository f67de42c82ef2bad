#include "sim/servo/joint_servo.hpp"

#include <algorithm>
#include <cmath>

namespace coverbal::sim {

void JointServo::configure(const ServoParams& params, double dt_s, double interpolation_s) {
  p_ = params;
  dt_s_ = dt_s;
  interp_steps_ = std::max(1, static_cast<int>(std::lround(interpolation_s / dt_s)));
  alpha_ = 1.0 - std::exp(-6.283185307179586 * p_.velocity_filter_hz * dt_s);
}

void JointServo::reset(double q_rad) {
  const double q = std::clamp(q_rad, p_.lower_rad, p_.upper_rad);
  mode_ = ServoMode::kTracking;
  previous_target_rad_ = target_rad_ = setpoint_rad_ = q;
  steps_since_target_ = interp_steps_;
  setpoint_velocity_rad_s_ = 0.0;
  counts_ = std::llround(q_rad * p_.counts_per_rad);
  measured_rad_ = static_cast<double>(counts_) / p_.counts_per_rad;
  velocity_rad_s_ = 0.0;
  have_sample_ = true;
  torque_Nm_ = 0.0;
  integral_Nm_ = 0.0;
}

void JointServo::setTarget(double q_target_rad) {
  if (mode_ != ServoMode::kTracking || !std::isfinite(q_target_rad)) return;
  // Interpolate from where the setpoint is now, so a target arriving early never jumps it.
  previous_target_rad_ = setpoint_rad_;
  target_rad_ = std::clamp(q_target_rad, p_.lower_rad, p_.upper_rad);
  steps_since_target_ = 0;
}

void JointServo::quickStop() {
  if (mode_ != ServoMode::kTracking) return;
  mode_ = ServoMode::kQuickStop;
  // Hold where the joint is (clamped into range): the PD decelerates it at up to full torque.
  previous_target_rad_ = target_rad_ = setpoint_rad_ =
      std::clamp(measured_rad_, p_.lower_rad, p_.upper_rad);
  steps_since_target_ = interp_steps_;
  setpoint_velocity_rad_s_ = 0.0;
}

void JointServo::fault() {
  quickStop();  // no-op when already stopped: keeps holding the same position
  mode_ = ServoMode::kFault;
}

void JointServo::enable() {
  if (mode_ == ServoMode::kTracking) return;
  mode_ = ServoMode::kTracking;
  previous_target_rad_ = target_rad_ = setpoint_rad_ =
      std::clamp(measured_rad_, p_.lower_rad, p_.upper_rad);
  steps_since_target_ = interp_steps_;
  setpoint_velocity_rad_s_ = 0.0;
  // The integral torque is kept: it still holds the same load.
}

double JointServo::update(double q_true_rad) {
  // Encoder: whole counts (the drive's resolution), then a filtered backward difference.
  const std::int64_t counts = std::llround(q_true_rad * p_.counts_per_rad);
  const double measured = static_cast<double>(counts) / p_.counts_per_rad;
  const double raw_velocity = have_sample_ ? (measured - measured_rad_) / dt_s_ : 0.0;
  velocity_rad_s_ += alpha_ * (raw_velocity - velocity_rad_s_);
  counts_ = counts;
  measured_rad_ = measured;
  have_sample_ = true;

  // CSP interpolation of the setpoint over one SYNC period.
  if (steps_since_target_ < interp_steps_) {
    ++steps_since_target_;
    const double s = static_cast<double>(steps_since_target_) / static_cast<double>(interp_steps_);
    setpoint_rad_ = previous_target_rad_ + (target_rad_ - previous_target_rad_) * s;
    setpoint_velocity_rad_s_ = (target_rad_ - previous_target_rad_) / (dt_s_ * interp_steps_);
  } else {
    setpoint_rad_ = target_rad_;
    setpoint_velocity_rad_s_ = 0.0;
  }
  const double error_rad = setpoint_rad_ - measured_rad_;
  const double pd_Nm =
      p_.kp_Nm_rad * error_rad +
      p_.kd_Nms_rad * (p_.velocity_feedforward * setpoint_velocity_rad_s_ - velocity_rad_s_);
  // Conditional integration: not while the output is saturated in the direction the error
  // would drive the integral (no wind-up through a long saturated move).
  const double unsaturated_Nm = pd_Nm + integral_Nm_;
  const bool saturated = (unsaturated_Nm >= p_.torque_limit_Nm && error_rad > 0.0) ||
                         (unsaturated_Nm <= -p_.torque_limit_Nm && error_rad < 0.0);
  // Stopped (quick stop, fault reaction) the integrator is frozen at its value: the hold is a
  // PD around the stop position plus the load torque found so far, so it settles at once and
  // does not creep afterwards (a real drive engages its brake there).
  if (!saturated && mode_ == ServoMode::kTracking && p_.ki_Nm_rad_s > 0.0)
    integral_Nm_ = std::clamp(integral_Nm_ + p_.ki_Nm_rad_s * error_rad * dt_s_,
                              -p_.torque_limit_Nm, p_.torque_limit_Nm);
  torque_Nm_ = std::clamp(pd_Nm + integral_Nm_, -p_.torque_limit_Nm, p_.torque_limit_Nm);
  return torque_Nm_;
}

}  // namespace coverbal::sim
