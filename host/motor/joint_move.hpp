// A joint-space move of one arm, seen in task space: the wrist pose is the forward kinematics of
// a quintic joint trajectory. Preparations from rest and retractions to rest use it (MotorPlanner,
// PlannerOptions::joint_space_moves): the target's tracking IK (position before a weak
// orientation task) follows the image of a smooth joint path joint for joint, where a straight
// wrist line from the hanging rest arm makes it spin the shoulder about the upper arm (its
// near-singular direction there) and the move then needs seconds.
//
// Per joint, in normalised time τ = t / T:
//     q(τ) = q0 + Δ·h(τ) + c·g(τ),   h = 10τ³ − 15τ⁴ + 6τ⁵,   g = −4τ³ + 7τ⁴ − 3τ⁵,
// which starts at rest (q' = q'' = 0), ends at q0 + Δ with q'' = 0 and joint velocity c / T
// (c = q̇_end·T, rad). So that the move joins the programs before and after it exactly, a
// position offset (W) and orientation offsets (hand frame, right-multiplied) are added:
//     p(τ) = FK(q(τ)).p + p_off0 + h(τ)·(p_off1 − p_off0),
//     R(τ) = FK(q(τ)).R · slerp(I, R_off0, 1 − b0(τ)) · slerp(I, R_off1, b1(τ)),
// b0 rising 0 → 1 on h over the first kOrientationOffsetWindow of τ, b1 over the last. The
// offsets are what the IK trades at the two ends (a 5-DOF arm cannot meet every hand orientation;
// the position to solver tolerance). Between the windows the orientation is FK(q(τ)).R itself:
// the one pose on the IK's position manifold without error, so the target sits on q(τ). (An
// offset blended over the whole move makes the IK seek, at every τ, the configuration that best
// meets an orientation q(τ) does not have, and near the hanging arm that one is a shoulder yaw of
// a radian away.) Inside the windows the configuration is near the end's, where the traded
// orientation is the IK's own fixed point.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "shared/model/kinematics.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::motor {

inline constexpr double kOrientationOffsetWindow = 0.25;

struct JointMove {
  // Unique per move made by makeJointMove (0: not made there): a plan's position and orientation
  // programs of one move evaluated at one time share one forward kinematics (a per-thread memo
  // of the last evaluation). The fields must not change once the move is made.
  std::uint64_t id = 0;
  model::ArmChain chain;
  double duration_s = 0.0;
  model::ArmJoints q0 = model::ArmJoints::Zero();
  model::ArmJoints delta = model::ArmJoints::Zero();  // rad
  model::ArmJoints c = model::ArmJoints::Zero();      // end joint velocity × duration, rad
  Eigen::Vector3d p_off0_W = Eigen::Vector3d::Zero(), p_off1_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond R_off0 = Eigen::Quaterniond::Identity(),
                     R_off1 = Eigen::Quaterniond::Identity();

  // Joints (rad) at t (s from the move's start, clamped into [0, duration]), and their rate
  // (rad/s) when dq is given.
  void joints(double t_s, model::ArmJoints& q, model::ArmJoints* dq = nullptr) const;
  // Wrist position (W, m) and its velocity (m/s) when v is given.
  void position(double t_s, Eigen::Vector3d& p, Eigen::Vector3d* v = nullptr) const;
  Eigen::Quaterniond orientation(double t_s) const;
};

// The move from q_from to q_to (rad) on `chain` in duration_s, ending with joint velocity
// qdot_end (rad/s), with the offsets that make it start at (p_from, R_from) and end at
// (p_to, R_to) (W): each offset is the difference between that pose and the forward kinematics
// of the joints there. Precondition: duration_s > 0.
JointMove makeJointMove(const model::ArmChain& chain, double duration_s,
                        const model::ArmJoints& q_from, const model::ArmJoints& q_to,
                        const model::ArmJoints& qdot_end, const Eigen::Vector3d& p_from_W,
                        const Eigen::Quaterniond& R_from_W, const Eigen::Vector3d& p_to_W,
                        const Eigen::Quaterniond& R_to_W);

// Joint velocity (rad/s) that moves the wrist at v_W (m/s) at configuration q with the least joint
// speed (the position Jacobian's pseudo-inverse; zero where it is rank deficient).
model::ArmJoints jointVelocityFor(const model::ArmChain& chain, const model::ArmJoints& q,
                                  const Eigen::Vector3d& v_W);

}  // namespace coverbal::motor
