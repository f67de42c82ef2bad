// From a MURML gesture's constraint tree to the motor layer's task-space form (motor::GestureSpec):
// the planner step of ACE's pipeline ("form → task-space goals"). Configure-time host code.
//
// Reading rules (documented in docs/scheduler.md):
//  - scope: "right_arm"/"left_arm" name the arm, "head" the head; anything else ("hand", "",
//    "undef", "both") inherits from the enclosing constraint, and at the top means the dominant
//    hand (right, the reference robot's dominant arm);
//  - static HandLocation: the wrist at stroke onset; HandShape: one of the robot's three shapes;
//    ExtFingerOrientation / PalmOrientation: the hand's orientation at stroke onset;
//    mode="pointTo": a location to point at (fingers towards it; the wrist placed on the
//    shoulder→target ray when no HandLocation is given) — a deictic gesture;
//  - dynamic HandLocation: movement segments in order (linear by end or direction + distance,
//    curve, chop, via); a segment whose start is away from the previous end gets a linear
//    connection; dynamic PalmOrientation / ExtFingerOrientation / HandShape: values at the end;
//  - sequence: statics of the same slot one after another become linear segments;
//  - symmetrical: the dominant arm as written, the other mirrored about the centre;
//  - keyframing: postures of the virtual human (motor::KeyframeAnimation) with key times
//    relative to the stroke onset; the arms whose joints they name and, where they name a neck
//    or skull joint (vc7 … vc1, skullbase), the head are its effectors (a head nod moves no arm).
//    A keyframing of scope head/neck plays only the neck's and skull's joints. The head's keys
//    replace a gaze (a GazeDirection is then a warning);
//  - GazeDirection: pointTo a location, or a direction from the head (1 m out).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "host/motor/gesture_spec.hpp"
#include "host/motor/virtual_human.hpp"
#include "host/murml/document.hpp"
#include "host/murml/task_space.hpp"

namespace coverbal::scheduler {

struct GestureForm {
  motor::GestureSpec spec;  // timing left at its defaults: the scheduler sets it
  unsigned effectors = 0;   // Effector bits (chunk_timing.hpp)
  bool deictic = false;     // has a pointTo on an arm
  std::optional<Eigen::Vector3d> point_target_W;
  double stroke_duration_s = 0.0;  // from the segments (ACE amplitude law), 0 for a static posture
  double keyframe_span_s = 0.0;    // last key time − first key time
  // Wrist (arm side index) at stroke onset and stroke end, for the forward model.
  std::array<std::optional<Eigen::Vector3d>, 2> p_start_W, p_end_W;
  std::vector<std::string> warnings;  // "file:line:col: warning: …"
};

// Throws std::runtime_error naming the gesture (file:line) when its form cannot be realised
// (e.g. an unbound placeholder). Everything the robot cannot do but can approximate is a warning.
// skeleton: the virtual human the keyframes are played on (which joints are arms, which head).
GestureForm mapGesture(const murml::Gesture& g, const murml::TaskSpace& task_space,
                       const model::RobotModel& robot, const motor::VirtualHuman& skeleton);

}  // namespace coverbal::scheduler
