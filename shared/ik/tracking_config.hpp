// The IK configuration the target's RT loop tracks task-space frames with. It lives here, not in
// target/, because the host's planner predicts what that IK does with a planned path (the forward
// model times preparations on its joint path; the motor planner plans joint-space moves into the
// configuration where it settles) and must use the same numbers.
#pragma once

#include <cstddef>
#include <vector>

#include "shared/ik/dls_ik.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::ik {

// Position before orientation (see IkConfig::orientation_task_scale): the wrist follows the
// planned path and the hand's orientation is met as far as the arm's remaining freedom allows.
inline IkConfig trackingIkConfig() {
  IkConfig c;
  c.orientation_task_scale = 0.02;
  return c;
}

// c with each arm's preferred posture (the null-space pull's goal) at the rest pose where c
// leaves it unset: the target's RT loop tracks with it (a redundant arm stays near where it
// hangs), so the host's models of that IK must too. rest_q: every joint (rad, model order).
inline IkConfig withRestPosture(IkConfig c, const model::RobotModel& m,
                                const std::vector<double>& rest_q) {
  for (int a = 0; a < model::kNumArms; ++a) {
    std::vector<double>& pref =
        a == 0 ? c.preferred_posture_left_rad : c.preferred_posture_right_rad;
    if (!pref.empty()) continue;
    for (int i = 0; i < model::kArmDof; ++i)
      pref.push_back(rest_q[static_cast<std::size_t>(
          m.arm(static_cast<model::Side>(a)).joint_index[static_cast<std::size_t>(i)])]);
  }
  return c;
}

}  // namespace coverbal::ik
