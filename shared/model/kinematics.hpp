// Forward kinematics and wrist Jacobians, written into preallocated data (Model/Data split).
// Allocation-free and exception-free: safe on the RT path.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <type_traits>

#include "shared/model/robot_model.hpp"

namespace coverbal::model {

template <int N>
using JointVector = Eigen::Matrix<double, N, 1>;
using ArmJoints = JointVector<kArmDof>;
using HeadJoints = JointVector<kHeadDof>;

template <int N>
struct ChainData {
  std::array<Eigen::Isometry3d, N> X_WJ;  // joint frames in W, after rotation by q_i
  Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  // tip (wrist / head) frame in W
  // Geometric Jacobian of the tip frame in W: rows 0..2 linear velocity of the tip origin (m/s per
  // rad/s), rows 3..5 angular velocity (rad/s per rad/s).
  Eigen::Matrix<double, 6, N> J_W = Eigen::Matrix<double, 6, N>::Zero();
};

using ArmData = ChainData<kArmDof>;
using HeadData = ChainData<kHeadDof>;

// Sets the chain's derived fast-path fields (axis_index, axis_sign, X_PJ_rotation_free,
// X_NT_rotation_free) from axis_J, X_PJ and X_NT. Call after changing those.
template <int N>
void classifyChain(KinematicChain<N>& chain);
extern template void classifyChain<kArmDof>(ArmChain&);
extern template void classifyChain<kHeadDof>(HeadChain&);

// Fills X_WJ and X_WT for configuration q (rad).
// q is non-deduced so Eigen expressions (ArmJoints::Zero()) bind directly.
template <int N>
void forwardKinematics(const KinematicChain<N>& chain,
                       const std::type_identity_t<JointVector<N>>& q, ChainData<N>& data);

// Fills X_WJ, X_WT and J_W.
template <int N>
void forwardKinematicsAndJacobian(const KinematicChain<N>& chain,
                                  const std::type_identity_t<JointVector<N>>& q,
                                  ChainData<N>& data);

extern template void forwardKinematics<kArmDof>(const ArmChain&, const ArmJoints&, ArmData&);
extern template void forwardKinematics<kHeadDof>(const HeadChain&, const HeadJoints&, HeadData&);
extern template void forwardKinematicsAndJacobian<kArmDof>(const ArmChain&, const ArmJoints&,
                                                           ArmData&);
extern template void forwardKinematicsAndJacobian<kHeadDof>(const HeadChain&, const HeadJoints&,
                                                            HeadData&);

// A capsule placed in W.
struct CapsuleW {
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

// Whole-robot data: arms, head and every capsule in W. Sized once from the model.
struct RobotData {
  explicit RobotData(const RobotModel& model);
  std::array<ArmData, kNumArms> arm;
  HeadData head;
  std::vector<CapsuleW> capsules_W;  // same order as RobotModel::capsules(); sized at construction
};

// Places every capsule in W from the chain data already in `data` (call after FK of each chain).
void updateCapsules(const RobotModel& model, RobotData& data);

// Rotation of angle_rad about unit axis, no allocation.
Eigen::Matrix3d axisRotation(const Eigen::Vector3d& axis, double angle_rad);

}  // namespace coverbal::model
