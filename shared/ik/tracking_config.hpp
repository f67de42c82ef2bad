// The IK configuration the target's RT loop tracks task-space frames with. It lives here, not in
// target/, because the host's planner predicts what that IK does with a planned path (the forward
// model times preparations on its joint path; the motor planner plans joint-space moves into the
// configuration where it settles) and must use the same numbers.
#pragma once

#include "shared/ik/dls_ik.hpp"

namespace coverbal::ik {

// Position before orientation (see IkConfig::orientation_task_scale): the wrist follows the
// planned path and the hand's orientation is met as far as the arm's remaining freedom allows.
inline IkConfig trackingIkConfig() {
  IkConfig c;
  c.orientation_task_scale = 0.02;
  return c;
}

}  // namespace coverbal::ik
