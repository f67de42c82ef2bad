// Both arms on slow loops in front of the body, hands switching shape every second, with the
// orientation weights the motor planner sends: an ordinary gesture-like reference for frame k of
// a 20 Hz stream (plan time k * 50 ms). Shared by the controller's fast-path test and the RT-loop
// benchmarks' frame stream.
#pragma once

#include <cmath>
#include <cstddef>

#include <Eigen/Geometry>

#include "shared/frames/task_frame.hpp"

namespace coverbal::testing {

inline void setGestureLoopArms(frames::TaskFrame& f, long k) {
  const double ph = static_cast<double>(k) * 0.05;
  for (int a = 0; a < 2; ++a) {
    const double side = a == 0 ? 1.0 : -1.0;
    frames::ArmGoal& g = f.arm[static_cast<std::size_t>(a)];
    g.active = true;
    g.hand = static_cast<frames::HandShape>((k / 20) % 3);
    g.p_WH = Eigen::Vector3d(0.3 + 0.05 * std::sin(ph), side * (0.3 + 0.05 * std::cos(ph)),
                             0.15 + 0.05 * std::sin(2 * ph));
    g.R_WH = Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitY()));
    // The weights the motor planner sends (orientationWeights, secondary 0.1): finger axis
    // first for a pointing hand, palm first otherwise.
    g.w_orientation_H = g.hand == frames::HandShape::kPointing ? Eigen::Vector3d(1.0, 1.0, 0.1)
                                                               : Eigen::Vector3d(0.1, 1.0, 1.0);
  }
}

}  // namespace coverbal::testing
