// The emulated position servo of one drive, as a cyclic-synchronous-position (CSP) CiA 402 drive
// runs it: each new target (arriving at a SYNC) is clamped into the software position limits and
// linearly interpolated over one SYNC period; a PID law with velocity feed-forward acts on the
// quantised encoder position and a filtered encoder-difference velocity; the torque saturates at
// the joint's effort limit and is held over the servo period (the plant's fixed step). The
// integral action is what a real servo drive's PI velocity loop gives: no steady-state error
// under a constant load (gravity); anti-windup by conditional integration (the integrator holds
// while the torque is saturated in the direction it would grow) and a clamp of the integral
// torque to the torque limit.
//
// Units: rad, rad/s, N m, s. Allocation-free and exception-free after configure().
#pragma once

#include <cstdint>

namespace coverbal::sim {

struct ServoParams {
  double kp_Nm_rad = 0.0;
  double kd_Nms_rad = 0.0;
  double ki_Nm_rad_s = 0.0;           // integral gain (N m per rad s); 0: PD only
  double velocity_feedforward = 0.0;  // 0..1
  double torque_limit_Nm = 0.0;       // > 0
  double counts_per_rad = 0.0;        // encoder resolution at the output, > 0
  double lower_rad = 0.0;             // software position limits (the URDF limits)
  double upper_rad = 0.0;
  double velocity_filter_hz = 150.0;
};

enum class ServoMode : std::uint8_t {
  kTracking = 0,   // operation enabled: follows targets
  kQuickStop = 1,  // holds the position where the stop was commanded, ignores targets
  kFault = 2,      // fault reaction done: holds (brake), ignores targets until reset
};

class JointServo {
 public:
  // dt_s: servo period (= plant step); interpolation_s: the SYNC period over which a target is
  // interpolated. Precondition (checked by the caller at configure time): params valid, dt > 0.
  void configure(const ServoParams& params, double dt_s, double interpolation_s);
  // Starts tracking at q_rad, at rest.
  void reset(double q_rad);
  // A new CSP target (rad) arrives now; non-finite targets are ignored (the drive keeps the last).
  void setTarget(double q_target_rad);
  void quickStop();
  void fault();  // the drive faults: fault reaction = quick stop and hold
  // Back to tracking (operation enabled again), starting from where the joint is.
  void enable();
  // One servo period: samples the encoder on the true position q_true_rad and returns the torque
  // (N m) to apply until the next update.
  double update(double q_true_rad);

  ServoMode mode() const { return mode_; }
  std::int64_t encoderCounts() const { return counts_; }
  double measured_rad() const { return measured_rad_; }  // quantised position the drive reports
  double measuredVelocity_rad_s() const { return velocity_rad_s_; }
  double setpoint_rad() const { return setpoint_rad_; }
  double target_rad() const { return target_rad_; }
  double torque_Nm() const { return torque_Nm_; }
  const ServoParams& params() const { return p_; }

 private:
  ServoParams p_;
  double dt_s_ = 1e-3;
  int interp_steps_ = 1;
  double alpha_ = 1.0;  // velocity filter coefficient per servo period
  ServoMode mode_ = ServoMode::kTracking;
  double previous_target_rad_ = 0.0;
  double target_rad_ = 0.0;
  int steps_since_target_ = 0;
  double setpoint_rad_ = 0.0;
  double setpoint_velocity_rad_s_ = 0.0;
  std::int64_t counts_ = 0;
  double measured_rad_ = 0.0;
  double velocity_rad_s_ = 0.0;
  bool have_sample_ = false;
  double torque_Nm_ = 0.0;
  double integral_Nm_ = 0.0;  // ki * integral of the position error, within +-torque limit
};

}  // namespace coverbal::sim
