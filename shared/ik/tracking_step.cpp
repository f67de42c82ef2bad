#include "shared/ik/tracking_step.hpp"

namespace coverbal::ik {

std::array<IkStatus, kNumArms> trackingStep(const IkSolver& ik, const double* q_cmd_rad,
                                            const std::array<bool, kNumArms>& arm_active,
                                            const std::array<ArmTarget, kNumArms>& arm,
                                            const GazeTarget& gaze, double dt_s, IkData& data,
                                            double* q_target_rad) {
  const model::RobotModel& m = ik.model();
  for (int a = 0; a < kNumArms; ++a) {
    const model::ArmChain& ch = m.arm(static_cast<Side>(a));
    for (int i = 0; i < model::kArmDof; ++i)
      data.q_arm[static_cast<std::size_t>(a)][i] =
          q_cmd_rad[static_cast<std::size_t>(ch.joint_index[static_cast<std::size_t>(i)])];
  }
  for (int i = 0; i < model::kHeadDof; ++i)
    data.q_head[i] =
        q_cmd_rad[static_cast<std::size_t>(m.head().joint_index[static_cast<std::size_t>(i)])];
  ik.updateKinematics(data);
  for (int i = 0; i < m.numJoints(); ++i)
    q_target_rad[static_cast<std::size_t>(i)] = q_cmd_rad[static_cast<std::size_t>(i)];

  std::array<IkStatus, kNumArms> status{IkStatus::kOk, IkStatus::kOk};
  for (int a = 0; a < kNumArms; ++a) {
    const auto as = static_cast<std::size_t>(a);
    if (!arm_active[as]) continue;
    const Side s = static_cast<Side>(a);
    status[as] = ik.stepArm(s, arm[as], dt_s, data);
    const model::ArmChain& ch = m.arm(s);
    for (int i = 0; i < model::kArmDof; ++i)
      q_target_rad[static_cast<std::size_t>(ch.joint_index[static_cast<std::size_t>(i)])] =
          data.q_arm[as][i];
  }
  if (gaze.active) {
    ik.stepHead(gaze, dt_s, data);
    for (int i = 0; i < model::kHeadDof; ++i)
      q_target_rad[static_cast<std::size_t>(m.head().joint_index[static_cast<std::size_t>(i)])] =
          data.q_head[i];
  }
  return status;
}

}  // namespace coverbal::ik
