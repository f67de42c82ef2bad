#include "sim/rig/sim_rig.hpp"

#include <cmath>

namespace coverbal::sim {

std::int64_t periodOf(double rate_hz, const std::string& what) {
  const double p = 1e9 / rate_hz;
  const auto ns = static_cast<std::int64_t>(std::llround(p));
  if (!(rate_hz > 0.0) || ns <= 0 || std::abs(p - static_cast<double>(ns)) > 1e-6)
    throw SimConfigError(what + ": " + std::to_string(rate_hz) +
                         " Hz has no whole-nanosecond period; the lock-step clock needs one");
  return ns;
}

namespace {

const ServoTuning& tuningOf(const SimConfig& c, const model::Joint& j) {
  if (auto it = c.joint.find(j.name); it != c.joint.end()) return it->second;
  switch (j.role) {
    case model::JointRole::kHand:
      return c.hand;
    case model::JointRole::kHead:
      return c.head;
    case model::JointRole::kArm:
      break;
  }
  return c.arm;
}

}  // namespace

void servoGains(double inertia_kgm2, double damping_Nms_rad, const ServoTuning& t, double& kp,
                double& kd) {
  const double w = 6.283185307179586 * t.bandwidth_hz;
  const double b = damping_Nms_rad;
  const double I = inertia_kgm2;
  if (b < 2.0 * t.damping_ratio * I * w) {
    // Closed loop I s^2 + (b + Kd) s + Kp with natural frequency w and damping ratio zeta.
    kp = I * w * w;
    kd = 2.0 * t.damping_ratio * I * w - b;
  } else {
    // The joint's own viscous damping already exceeds what zeta asks for (light links behind
    // lossy gears): no derivative action, and Kp puts the slow closed-loop pole at -w.
    kp = b * w - I * w * w;
    kd = 0.0;
  }
}

SimRig::SimRig(const model::RobotModel& model, const std::string& urdf_path,
               const config::HardwareConfig& hw, const SimConfig& config)
    : model_(model), config_(config), plant_(model, urdf_path, config) {
  servo_period_ns_ = periodOf(config.servo_rate_hz, config.source + ": integration.servo_rate_hz");
  control_period_ns_ = periodOf(hw.control_rate_hz, hw.source + ": control_rate_hz");
  if (control_period_ns_ % servo_period_ns_ != 0)
    throw SimConfigError(config.source + ": integration.servo_rate_hz (" +
                         std::to_string(config.servo_rate_hz) +
                         " Hz) must be an integer multiple of the control rate (" +
                         std::to_string(hw.control_rate_hz) + " Hz)");
  servos_per_control_ = static_cast<int>(control_period_ns_ / servo_period_ns_);
  const int n = plant_.numJoints();
  servos_.resize(static_cast<std::size_t>(n));
  sync_period_ns_.assign(static_cast<std::size_t>(n), 0);
  for (const auto& bus : hw.buses) {
    const std::int64_t sync_ns =
        periodOf(bus.sync_rate_hz, hw.source + ": bus '" + bus.name + "' sync_rate_hz");
    if (sync_ns % control_period_ns_ != 0)
      throw SimConfigError(hw.source + ": bus '" + bus.name +
                           "': the SYNC period must be a whole number of control periods");
    for (const auto& node : bus.nodes) {
      const int j = model.jointIndex(node.joint);
      if (j < 0) continue;  // loadRobot() already rejects unknown joints
      const model::Joint& joint = model.joints()[static_cast<std::size_t>(j)];
      const ServoTuning& t = tuningOf(config, joint);
      ServoParams p;
      servoGains(plant_.effectiveInertia(j), joint.limits.damping_Nms_rad, t, p.kp_Nm_rad,
                 p.kd_Nms_rad);
      p.velocity_feedforward = t.velocity_feedforward;
      p.ki_Nm_rad_s = p.kp_Nm_rad * 6.283185307179586 * t.integral_hz;
      p.torque_limit_Nm = t.torque_limit_scale * joint.limits.effort_Nm;
      p.counts_per_rad = node.counts_per_rad;
      p.lower_rad = joint.limits.lower_rad;
      p.upper_rad = joint.limits.upper_rad;
      p.velocity_filter_hz = config.velocity_filter_hz;
      servos_[static_cast<std::size_t>(j)].configure(
          p, 1e-9 * static_cast<double>(servo_period_ns_), 1e-9 * static_cast<double>(sync_ns));
      sync_period_ns_[static_cast<std::size_t>(j)] = sync_ns;
    }
  }
  for (int j = 0; j < n; ++j)
    if (sync_period_ns_[static_cast<std::size_t>(j)] == 0)
      throw SimConfigError(hw.source + ": joint '" +
                           model.joints()[static_cast<std::size_t>(j)].name +
                           "' has no drive on any bus");
  q_buffer_.assign(static_cast<std::size_t>(n), 0.0);
  tau_buffer_.assign(static_cast<std::size_t>(n), 0.0);
  reset(std::vector<double>(static_cast<std::size_t>(n), 0.0));
}

void SimRig::reset(const std::vector<double>& q_rad) {
  if (static_cast<int>(q_rad.size()) != numJoints())
    throw SimConfigError("sim: initial pose has " + std::to_string(q_rad.size()) +
                         " joints; expected " + std::to_string(numJoints()));
  plant_.reset(q_rad.data());
  plant_.positions(q_buffer_.data());
  for (int j = 0; j < numJoints(); ++j)
    servos_[static_cast<std::size_t>(j)].reset(q_buffer_[static_cast<std::size_t>(j)]);
  stop_clamps_ = 0;
}

void SimRig::advanceControlPeriod() {
  const int n = numJoints();
  for (int k = 0; k < servos_per_control_; ++k) {
    plant_.positions(q_buffer_.data());
    for (int j = 0; j < n; ++j)
      tau_buffer_[static_cast<std::size_t>(j)] =
          servos_[static_cast<std::size_t>(j)].update(q_buffer_[static_cast<std::size_t>(j)]);
    if (plant_.step(tau_buffer_.data()) > 0) ++stop_clamps_;
  }
}

}  // namespace coverbal::sim
