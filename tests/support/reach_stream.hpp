// A reachable task-space frame stream for the reference robot, shared by the host side (dds_peer)
// and the target side of the end-to-end DDS tests, so both know what the controller must follow:
// the left wrist goes along the forward kinematics of a joint path that starts at the rest pose
// and eases in and out (cosine ramp, zero speed at both ends), pointing hand, gaze sweeping.
// Frames every kReachPeriodNs of plan time, kReachFrames of them (2 s).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "shared/config/hardware_config.hpp"
#include "shared/frames/task_frame.hpp"
#include "shared/model/kinematics.hpp"

namespace coverbal::testing {

inline constexpr int kReachFrames = 41;
inline constexpr std::int64_t kReachPeriodNs = 50'000'000;

// Progress s in [0, 1] of frame k.
inline double reachProgress(int k) {
  return 0.5 - 0.5 * std::cos(3.14159265358979323846 * k / (kReachFrames - 1));
}

// The left arm's joints at progress s (the arm's own joint order).
inline model::ArmJoints reachArmJoints(double s) {
  model::ArmJoints q;
  q << -0.9 * s, 0.12 + 0.3 * s, 0.2 * s, -0.35 - 0.9 * s, 0.3 * s;
  return q;
}

// Frame k (0-based) of the stream: sequence k + 1, plan time k * kReachPeriodNs.
inline frames::TaskFrame reachFrame(const model::RobotModel& model, std::uint64_t utterance,
                                    int k) {
  const double s = reachProgress(k);
  model::ArmData d;
  model::forwardKinematics(model.arm(model::Side::kLeft), reachArmJoints(s), d);
  frames::TaskFrame f;
  f.utterance_id = utterance;
  f.sequence = static_cast<std::uint32_t>(k + 1);
  f.plan_time_ns = k * kReachPeriodNs;
  f.arm[0].active = true;
  f.arm[0].hand = frames::HandShape::kPointing;
  f.arm[0].p_WH = d.X_WT.translation();
  f.arm[0].R_WH = Eigen::Quaterniond(d.X_WT.linear());
  f.arm[0].w_orientation_H = Eigen::Vector3d(0.05, 0.05, 0.0);
  f.gaze_active = true;
  f.p_WG = Eigen::Vector3d(1.0, 0.3 * s, 0.6);
  return f;
}

// The left wrist position (W, m) the stream asks for at plan time t_ns, linearly interpolated
// between frames (the controller interpolates with cubic Hermite; on this smooth path the two
// differ by well under a millimetre).
inline Eigen::Vector3d reachWristAt(const std::vector<frames::TaskFrame>& frames,
                                    std::int64_t t_ns) {
  if (t_ns <= frames.front().plan_time_ns) return frames.front().arm[0].p_WH;
  if (t_ns >= frames.back().plan_time_ns) return frames.back().arm[0].p_WH;
  const std::size_t k = static_cast<std::size_t>(t_ns / kReachPeriodNs);
  const double a = static_cast<double>(t_ns - frames[k].plan_time_ns) / kReachPeriodNs;
  return (1.0 - a) * frames[k].arm[0].p_WH + a * frames[k + 1].arm[0].p_WH;
}

// The reference robot, as the shipped files describe it.
struct ReferenceRobot {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel model = config::loadRobot(config::referenceUrdfPath(), hw);
  std::vector<double> rest = config::restPose(model, hw);
};

}  // namespace coverbal::testing
