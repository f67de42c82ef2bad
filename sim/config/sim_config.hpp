// The simulation config: integration, plant stops/friction and the emulated servo drives.
// JSON (sim/config/default_sim.json documents every field); every field is optional and falls
// back to the defaults below, which give the plant the inertial lag of a geared position-servoed
// arm (tens of ms behind its commands, as the paper's robot was). Configure-time only: parse once,
// throws SimConfigError with file:line:col.
#pragma once

#include <map>
#include <stdexcept>
#include <string>

namespace coverbal::sim {

class SimConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class IntegratorKind { kRungeKutta3, kRungeKutta2, kSemiExplicitEuler2, kVerlet };

// Servo tuning of one joint. Gains follow from a closed-loop natural frequency and damping ratio
// applied to the joint's own effective inertia (mass-matrix diagonal at the rest pose), so one
// setting fits a shoulder and a finger alike.
struct ServoTuning {
  double bandwidth_hz = 6.0;   // closed-loop natural frequency f_n: Kp = I (2 pi f_n)^2
  double damping_ratio = 1.0;  // zeta: Kd = 2 zeta I (2 pi f_n)
  // Fraction (0..1) of the setpoint velocity fed forward. Following a ramp the joint lags by
  // (1 - kff) 2 zeta / w_n: 0.3 at 6 Hz is ~37 ms, plus the SYNC latency and interpolation.
  double velocity_feedforward = 0.3;
  // Integral action (a servo drive's PI velocity loop): Ki = Kp 2 pi integral_hz, so a constant
  // load (gravity) leaves no steady-state error; settles with a time constant of about
  // 1 / (2 pi integral_hz). 0: PD only (the joint sags by load / Kp). Keep well below bandwidth.
  double integral_hz = 1.0;
  double torque_limit_scale = 1.0;  // torque saturates at scale * URDF effort (0 < scale <= 1)
};

struct SimConfig {
  std::string source = "<defaults>";  // file path, for messages and the trace header

  // Integration. The plant advances in fixed steps of 1 / servo_rate_hz; the drives' torque is
  // held (zero-order hold) over each step, as a drive's current loop holds it between updates.
  IntegratorKind integrator = IntegratorKind::kRungeKutta3;
  double servo_rate_hz = 2000.0;  // must be an integer multiple of the control rate
  double gravity_m_s2 = 9.80665;

  // Mechanical end stops at the URDF limits: a Hunt-Crossley penalty stop whose stiffness is set
  // per joint from a contact natural frequency (k = I (2 pi f)^2, stable at the fixed step), plus
  // a rigid inelastic clamp after every step so no joint ever rests beyond its range (the clamp
  // is what dissipates the impact).
  double stop_frequency_hz = 120.0;
  double stop_dissipation_s_rad = 0.0;  // Hunt-Crossley c; > 0 goes stiff at whip speeds
  // Coulomb friction from URDF <dynamics friction>, smoothed as f tanh(v / v_s).
  double friction_smoothing_rad_s = 0.1;
  bool use_friction = true;

  // Drives.
  // SYNC periods from the SYNC a target was sent before to the SYNC at which it reaches the
  // joint's servo (a SYNC period is 1 / the bus's sync_rate_hz: 2 ms on the reference body).
  // 1: a synchronous RPDO, applied at the next SYNC; N > 1 adds N - 1 SYNCs (a drive with a
  // slower command path). 0 (applied within the SYNC it was sent for) only with the direct drive
  // backend: a CiA 402 drive cannot, and the harness refuses it there.
  int command_latency_sync_periods = 1;
  double velocity_filter_hz = 150.0;  // first-order filter on the encoder-difference velocity
  ServoTuning arm{6.0, 1.0, 0.3, 1.0};
  ServoTuning hand{8.0, 1.0, 0.3, 1.0};
  ServoTuning head{6.0, 1.0, 0.3, 1.0};
  std::map<std::string, ServoTuning> joint;  // per-joint overrides (complete tuning)

  // The run's initial configuration: the hardware file's rest pose unless overridden.
  std::map<std::string, double> initial_pose_rad;
};

SimConfig loadSimConfig(const std::string& path);
SimConfig parseSimConfig(const std::string& json_text, const std::string& source_name);
// The reference config shipped with the repository (absolute path into the source tree).
std::string defaultSimConfigPath();
const char* integratorName(IntegratorKind kind);
// One-line JSON of every effective parameter (for the trace header).
std::string describe(const SimConfig& config);

}  // namespace coverbal::sim
