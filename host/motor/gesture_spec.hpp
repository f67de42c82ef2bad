// The motor planner's input: one gesture's form features already in the robot's task space.
// Frames: everything is in W, the robot's torso frame (x forward, y left, z up), metres, seconds of
// plan time (0 = start of the utterance's audio). The scheduler maps MURML onto these types; the
// motor layer knows nothing of MURML's vocabulary.
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "host/motor/hand_orientation.hpp"
#include "host/motor/stroke_path.hpp"
#include "shared/frames/task_frame.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::motor {

inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// One movement segment of the stroke. It starts where the previous one ended (the first at the
// arm's start location) and ends at p_W_end (linear, curve, via), at start + direction·distance
// (linear without an end), or where the pivoting sweep leaves the wrist (chop).
struct MovementSegment {
  enum class Kind { kLinear, kCurve, kChop, kVia };
  Kind kind = Kind::kLinear;
  std::optional<Eigen::Vector3d> p_W_end;
  // linear without an end point
  Eigen::Vector3d direction_W = Eigen::Vector3d::Zero();
  double distance_m = 0.0;
  // curve
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
  CurveShape shape = CurveShape::kLeftC;
  double extent = 0.5;
  double roundness = 1.0;
  double skewedness = 0.0;
  // chop: extended-finger directions swept from start to end; pivot radius 0: the model's
  // forearm length (elbow → wrist).
  Eigen::Vector3d chop_start_dir_W = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d chop_end_dir_W = Eigen::Vector3d::UnitX();
  double chop_radius_m = 0.0;
  // via: points passed in order between the start and p_W_end
  std::vector<Eigen::Vector3d> via_W;
  // Duration of this segment, s; NaN: from its amplitude (path length) by ACE's law, scaled so the
  // segments fill the stroke when the stroke's end is fixed.
  double duration_s = kUnset;
  // Orientation reached at the end of the segment (slerped over it); unset: unchanged. Ignored for
  // chop, whose hand turns with the forearm.
  std::optional<HandOrientation> orientation_end;
  // Hand shape from the start of this segment on; unset: unchanged.
  std::optional<frames::HandShape> hand_shape;
};

// One arm's part of a gesture.
struct ArmMovement {
  model::Side side = model::Side::kRight;
  Eigen::Vector3d p_WH_start = Eigen::Vector3d(0.3, -0.2, 0.3);  // wrist at stroke onset
  HandOrientation orientation;                                   // at stroke onset
  // kPalm / kFinger; unset: kFinger when the hand points, else kPalm.
  std::optional<OrientationPriority> priority;
  frames::HandShape hand_shape = frames::HandShape::kOpen;  // formed during the preparation
  std::vector<MovementSegment> segments;                    // empty: a static posture
};

// Mirror transforms of a symmetrical two-handed gesture about the plane(s) through `centre_W`:
// SymMS mirrors left–right (y), SymMT top–bottom (z), SymMF front–back (x); several may combine.
struct Symmetry {
  bool mirror_sagittal = true;      // MS
  bool mirror_transversal = false;  // MT
  bool mirror_frontal = false;      // MF
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();
};

// One joint of a virtual-human posture: name as in the skeleton file (r_shoulder, l_elbow, …),
// Euler angles in degrees in the skeleton's convention (missing trailing DOFs are 0).
struct JointPosture {
  std::string joint;
  std::vector<double> angles_deg;
};

struct Keyframe {
  double time_s = 0.0;                // plan time of the key
  std::vector<JointPosture> posture;  // joints absent keep their previous value (initially 0)
};

// A keyframe animation: postures of the virtual human; only the resulting wrist poses and the
// head's direction are kept. The arms whose joints appear are animated, and the head where a neck
// or skull joint appears (its pan and tilt, docs/motor.md); the stroke runs from the first to the
// last key.
struct KeyframeAnimation {
  std::vector<Keyframe> frames;
  frames::HandShape hand_shape = frames::HandShape::kOpen;
  // The keys' wrist positions scaled by this about their mean (1: as the postures give them;
  // < 1: a smaller animation at the same key times, for a body that cannot follow it in time).
  double amplitude = 1.0;
};

// Phase times, plan time in s. Only the stroke onset is required.
struct PhaseTimes {
  double preparation_start_s = kUnset;  // NaN: stroke onset − ACE duration of the preparation
  double stroke_start_s = 0.0;
  double stroke_end_s = kUnset;      // NaN: onset + the segments' durations
  double hold_s = 0.0;               // post-stroke hold, s
  double retraction_end_s = kUnset;  // NaN: hold end + ACE duration of the retraction
  bool retract = true;               // false: stay after the hold until the next gesture
};

struct GazeTarget {
  Eigen::Vector3d p_WG = Eigen::Vector3d(1.0, 0.0, 0.6);  // point looked at during the stroke
};

struct GestureSpec {
  std::string id;
  PhaseTimes timing;
  std::vector<ArmMovement> arms;  // one or two (one per side)
  // Symmetrical gesture: `arms` holds the dominant arm only; the other arm mirrors it.
  std::optional<Symmetry> symmetry;
  std::optional<KeyframeAnimation> keyframes;  // instead of (or beside, for other arms) `arms`
  std::optional<GazeTarget> gaze;
};

// An utterance's gestures, any order (the planner orders them by onset).
struct MotorRequest {
  std::vector<GestureSpec> gestures;
};

}  // namespace coverbal::motor
