// One tick of the target's tracking before its joint limiter: what target::Controller::track
// does on the robot and motor::MotorPlanner::trackedWrists emulates on the host, one piece of
// code so that the emulation cannot drift from the target.
#pragma once

#include <array>

#include "shared/ik/dls_ik.hpp"

namespace coverbal::ik {

// The IK integrates from the previous command q_cmd_rad (every joint, model order), so it never
// drifts from what the drives were told: each active arm toward its target, the head toward the
// gaze (a no-op when inactive). q_target_rad (every joint) gets the IK's result for those joints
// and the previous command elsewhere (hands included: the caller sets their presets). Returns
// each arm's step status (kOk where inactive). RT-safe: no allocation.
std::array<IkStatus, kNumArms> trackingStep(const IkSolver& ik, const double* q_cmd_rad,
                                            const std::array<bool, kNumArms>& arm_active,
                                            const std::array<ArmTarget, kNumArms>& arm,
                                            const GazeTarget& gaze, double dt_s, IkData& data,
                                            double* q_target_rad);

}  // namespace coverbal::ik
