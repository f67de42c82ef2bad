// Velocity-level damped-least-squares IK for the robot's two 5-DOF arms and its 2-DOF head.
// Used by the target's RT loop (one step per tick) and by the host's planner to check that a
// pose is feasible (solveArm: iterate to convergence from a seed).
//
// Per arm, one step solves (rad/s)
//     min_dq  ||A dq - b||^2 + sum_i lambda_i^2 (v_i . (dq - z))^2
// over the right singular directions v_i of A
// where the rows of A, b are the wrist position task (weight w_position) and the orientation
// task expressed on the desired hand-frame axes (weights w_orientation_H), b = feed-forward +
// gain * error (closed-loop IK), z is the secondary joint velocity (joint-limit avoidance and a
// weak pull to a preferred posture) so that it acts in the task's (damped) null space, and
// lambda_i grows as singular value sigma_i falls below a threshold (selective damping after
// Nakamura / Chiaverini: only the directions near a singularity are slowed). Then:
//   * joints whose step would cross their position limits (minus a margin) are fixed at the
//     limit and the rest is re-solved without them;
//   * self-collision: for each capsule pair (this arm's distal links against torso, head and
//     the other arm) closer than the influence distance, the velocity damper
//         d_dot >= -xi (d - d_clear) / (d_influence - d_clear)
//     is enforced by a metric projection of dq (so the capsules approach d_clear at most
//     asymptotically);
//   * dq is scaled uniformly (direction kept, so collision constraints stay satisfied) to the
//     joint velocity limits.
// Head: the gaze axis of the head frame is turned toward the gaze target by a 2-DOF DLS step.
//
// Model/Data split: IkSolver holds configuration built before the loop (may allocate, throws
// std::invalid_argument on bad configuration); IkData holds every buffer. step*/solve* never
// allocate, never throw, and return typed codes. Frames: W is the robot base (torso) frame;
// units m, rad, s.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <vector>

#include "shared/frames/task_frame.hpp"
#include "shared/model/kinematics.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::ik {

using model::ArmJoints;
using model::HeadJoints;
using model::kArmDof;
using model::kHeadDof;
using model::kNumArms;
using model::Side;

inline constexpr int kMaxCollisionPairs = 24;  // per arm

struct IkConfig {
  // Closed-loop gains (1/s): task velocity = feed-forward + gain * error.
  double position_gain_1_s = 100.0;
  double orientation_gain_1_s = 60.0;
  // Orientation rows are scaled by sqrt(this) beside the frame's own weights. Below 1 position
  // comes first: a 5-DOF arm cannot in general meet a full 6-DOF pose, and with equal weights
  // the least-squares compromise leaves the wrist centimetres off its path (orientation residuals
  // in rad weigh as much as position residuals in m). The target's tracking uses a small value
  // (target::ControllerConfig); keep sqrt(scale) * |J_o| above singular_threshold so the
  // orientation directions are not damped away.
  double orientation_task_scale = 1.0;
  // Errors are clipped before the gain so a far target gives a bounded task velocity
  // (gain * clip: 2 m/s, 6 rad/s by default).
  double max_position_error_m = 0.02;
  double max_orientation_error_rad = 0.1;
  // Damping per singular direction: lambda_i^2 = min_damping^2 + max_damping^2 (1 -
  // (sigma_i/sigma_threshold)^2) when singular value sigma_i of the weighted task Jacobian is
  // below the threshold.
  // Units: those of the weighted Jacobian (m/rad for position rows).
  double min_damping = 0.005;
  double max_damping = 0.06;
  double singular_threshold = 0.04;
  // Joint-limit avoidance in the null space: inside a buffer of this fraction of each joint's
  // range next to a limit the joint is pushed back at joint_limit_gain * penetration (rad/s).
  double joint_limit_buffer_fraction = 0.1;
  double joint_limit_gain_1_s = 5.0;
  // Weak null-space pull toward preferred_posture (rad/s per rad); 0 disables.
  double posture_gain_1_s = 0.5;
  // Per arm, kArmDof values; empty: mid-range of the joint limits.
  std::vector<double> preferred_posture_left_rad;
  std::vector<double> preferred_posture_right_rad;
  // Hard position bounds used by the IK: URDF limits shrunk by this margin (rad).
  double position_margin_rad = 0.02;
  // Fraction of the URDF velocity limit the IK may command (the RT limiter enforces the rest).
  double velocity_scale = 1.0;
  // Self-collision: minimum clearance between capsule surfaces, and the distance below which a
  // pair is constrained; xi is the allowed approach speed at the influence distance (m/s).
  double collision_clearance_m = 0.02;
  double collision_influence_m = 0.08;
  double collision_approach_speed_m_s = 0.5;
  // The clearance and influence distance above are for a body whose thinnest checked arm capsule
  // has this radius (the reference body's hands, shared/robots/coverbal_upper_body.urdf: 0.04 m);
  // the solver scales both by its model's thinnest one, so a smaller (larger) body keeps its
  // links apart in proportion (IkSolver::config() holds the scaled values). 0: as given.
  double collision_reference_radius_m = 0.04;
  // Arm links whose capsules are checked: those moved by chain joints index >= this (3 = the
  // elbow of shoulder pitch/roll/yaw, elbow, wrist: forearm and hand).
  int first_distal_segment = 3;
  // Head: the gaze axis in the head tip frame, and the gain (1/s).
  Eigen::Vector3d gaze_axis_T = Eigen::Vector3d::UnitX();
  double gaze_gain_1_s = 20.0;
  // solveArm (host-side convergence): virtual step and stopping rules.
  double solve_dt_s = 0.01;
  int solve_max_iterations = 400;
  double solve_position_tolerance_m = 1e-4;
  double solve_orientation_tolerance_rad = 1e-3;
  // Restarts of solveArm when the seed does not converge (0..4): from the preferred posture,
  // then from the seed moved by fixed joint offsets.
  int solve_restarts = 4;
};

// What one arm should do this step. Feed-forward velocities (W) come from the reference
// interpolation; zero for a static target.
struct ArmTarget {
  Eigen::Vector3d p_WH = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_WH = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_WH = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d w_WH = Eigen::Vector3d::Zero();  // rad/s
  double w_position = 1.0;
  Eigen::Vector3d w_orientation_H = Eigen::Vector3d::Zero();

  static ArmTarget fromGoal(const frames::ArmGoal& g) {
    ArmTarget t;
    t.p_WH = g.p_WH;
    t.R_WH = g.R_WH;
    t.w_position = g.w_position;
    t.w_orientation_H = g.w_orientation_H;
    return t;
  }
};

enum class IkStatus : std::uint8_t {
  kOk = 0,
  kInvalidTarget,     // NaN/Inf/negative weights or zero quaternion: nothing moved
  kJointLimited,      // at least one joint held at its position bound this step
  kCollisionLimited,  // at least one self-collision constraint was active
  kVelocityLimited,   // dq scaled down to the velocity limits
};

struct ArmIkDiagnostics {
  IkStatus status = IkStatus::kOk;
  double position_error_m = 0.0;       // before the step
  double orientation_error_rad = 0.0;  // weighted components only, before the step
  // Smallest relevant singular value of the weighted task: exact when below singular_threshold
  // (the damped case); when all are above, the solver skips the decomposition and reports
  // singular_threshold.
  double sigma_min = 0.0;
  double damping = 0.0;  // lambda used
  // Smallest checked capsule clearance before the step: exact when below
  // IkConfig::collision_influence_m; above it a lower bound (>= the influence distance, from the
  // capsules' bounding spheres; IkSolver::minClearance is exact).
  double min_clearance_m = 0.0;
  int active_collision_constraints = 0;
  int fixed_joints = 0;
  double velocity_scale = 1.0;  // uniform scale applied (1: none)
};

// A linearised self-collision constraint a . dq >= bound (a: 1/s per rad/s -> m/s).
struct CollisionConstraint {
  ArmJoints a = ArmJoints::Zero();
  double distance_m = 0.0;  // surface clearance
  double bound_m_s = 0.0;
  int capsule_self = -1;  // indices into RobotModel::capsules()
  int capsule_other = -1;
};

// Every buffer the solver writes. Joint state lives here: q_arm / q_head are read and advanced
// by the steps. Construct once per model before the loop.
struct IkData {
  explicit IkData(const model::RobotModel& model);
  std::array<ArmJoints, kNumArms> q_arm{ArmJoints::Zero(), ArmJoints::Zero()};
  HeadJoints q_head = HeadJoints::Zero();
  std::array<ArmJoints, kNumArms> dq_arm{ArmJoints::Zero(), ArmJoints::Zero()};  // last step, rad/s
  HeadJoints dq_head = HeadJoints::Zero();
  model::RobotData robot;  // FK, Jacobians and capsules of the configuration before the last step
  std::array<ArmIkDiagnostics, kNumArms> arm{};
  std::array<std::array<CollisionConstraint, kMaxCollisionPairs>, kNumArms> constraints{};
  double gaze_error_rad = 0.0;
  // Per arm, since construction: steps whose first solve took the fast path (every relevant
  // singular value >= the threshold: one LDL^T solve) or the eigendecomposition (selective
  // damping near a singularity). polish steps of solveArm count as fast.
  std::array<std::uint64_t, kNumArms> fast_solves{};
  std::array<std::uint64_t, kNumArms> decomposition_solves{};
};

struct GazeTarget {
  bool active = false;
  Eigen::Vector3d p_WG = Eigen::Vector3d(1.0, 0.0, 0.6);
};

struct SolveResult {
  bool converged = false;
  int iterations = 0;
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;
  double min_clearance_m = 0.0;
  IkStatus last_status = IkStatus::kOk;
};

class IkSolver {
 public:
  // Throws std::invalid_argument for inconsistent configuration (names the field).
  IkSolver(const model::RobotModel& model, IkConfig config = {});

  const IkConfig& config() const { return config_; }
  const model::RobotModel& model() const { return *model_; }

  // Forward kinematics of both arms and the head for data.q_*, and capsules in W. Call before
  // stepArm when q was changed from outside (the controller writes the limited command back).
  void updateKinematics(IkData& data) const;

  // One step of dt_s for arm s toward t: advances data.q_arm[s] by dq * dt_s and stores dq in
  // data.dq_arm[s]. Uses the other arm's and the head's capsules currently in data.robot (as
  // static obstacles) and refreshes this arm's kinematics/capsules for the new q.
  // Precondition: updateKinematics(data) ran since q changed from outside.
  IkStatus stepArm(Side s, const ArmTarget& t, double dt_s, IkData& data) const;

  // One step of dt_s turning the head's gaze axis toward g.p_WG (no-op when !g.active).
  IkStatus stepHead(const GazeTarget& g, double dt_s, IkData& data) const;

  // Host-side feasibility check: iterate stepArm from data.q_arm[s] (the seed) until the task
  // error is within the solve tolerances, stalls, or the iteration limit is reached; a stall
  // is followed by a polish without the secondary task (posture pull, joint-limit avoidance)
  // and with only the min_damping floor, whose fixed point is the target itself. If that does not
  // converge, restarts from other seeds (IkConfig::solve_restarts). Joint position bounds always
  // hold; velocity limits are not applied (each iteration moves at most 0.2 rad per joint).
  // iterations counts every attempt.
  // others_current: data.robot already holds the kinematics of everything but arm s at data's
  // joints (as any earlier call on the same data leaves it, if only q_arm[s] changed since):
  // only arm s is updated first.
  SolveResult solveArm(Side s, const ArmTarget& t, IkData& data, bool others_current = false) const;

  // Task errors of arm s at data.q_arm[s] (recomputes its FK): position (m) and the weighted
  // orientation error (rad).
  void taskError(Side s, const ArmTarget& t, IkData& data, double& position_error_m,
                 double& orientation_error_rad) const;

  // Smallest clearance (m) over the checked capsule pairs of arm s in data.robot.
  double minClearance(Side s, const IkData& data) const;

  // The capsule pairs checked for arm s (indices into RobotModel::capsules()).
  struct Pair {
    int self = -1;
    int other = -1;
  };
  const std::vector<Pair>& collisionPairs(Side s) const { return pairs_[model::index(s)]; }

 private:
  // FK, Jacobian and capsules of arm s from data.q_arm[s] (the rest of data.robot unchanged).
  void updateArmKinematics(Side s, IkData& data) const;
  // taskError at the FK already in data.robot.arm[s] (precondition: it is that of data.q_arm[s],
  // as updateKinematics and every step leave it).
  void taskErrorAtFk(Side s, const ArmTarget& t, const IkData& data, double& position_error_m,
                     double& orientation_error_rad) const;

  // polish (solveArm's last phase): no secondary velocity and uniform min_damping.
  IkStatus stepArmImpl(Side s, const ArmTarget& t, double dt_s, double velocity_scale,
                       double max_step_rad, bool polish, IkData& data) const;
  int buildConstraints(Side s, double dt_s, IkData& data) const;

  const model::RobotModel* model_;
  IkConfig config_;
  std::array<ArmJoints, kNumArms> lower_{}, upper_{}, vmax_{}, preferred_{};
  HeadJoints head_lower_ = HeadJoints::Zero(), head_upper_ = HeadJoints::Zero(),
             head_vmax_ = HeadJoints::Zero();
  std::array<std::vector<Pair>, kNumArms> pairs_;
  std::array<std::vector<int>, kNumArms> arm_capsules_;  // capsules attached to each arm
  std::vector<double> capsule_reach_;  // per capsule: half segment length + radius (m)
  // Per arm and pair (pairs_ order): the sum of the two capsules' reaches (m).
  std::array<std::array<double, kMaxCollisionPairs>, kNumArms> pair_reach_{};
  // Per arm: the capsules that occur in its pairs, and per pair the slots of its two capsules
  // in that list (so each capsule's middle is computed once per step).
  static constexpr int kMaxPairCapsules = 2 * kMaxCollisionPairs;
  std::array<std::vector<int>, kNumArms> pair_capsules_;
  std::array<std::array<std::array<std::uint8_t, 2>, kMaxCollisionPairs>, kNumArms> pair_slots_{};
};

// Orientation error of R_cur toward R_des as a rotation vector in W (rad): R_des = exp(e) R_cur.
Eigen::Vector3d orientationError(const Eigen::Quaterniond& R_des_W,
                                 const Eigen::Quaterniond& R_cur_W);

}  // namespace coverbal::ik
