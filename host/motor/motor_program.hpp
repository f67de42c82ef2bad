// Local motor programs (LMPs) and the motor control program (MCP) of one limb, as in ACE.
//
// An LMP drives one channel of one effector — wrist position, wrist orientation, hand shape, or
// the gaze point — over a time interval [start, end] of plan time (s). An MCP owns the LMPs of one
// limb (an arm, or the head for gaze), answers "where is the effector at t", and hands the effector
// from one gesture to the next: handOver(t) cuts whatever runs at t and drops what was scheduled
// after it, so the next gesture's preparation starts from the state the limb really has then.
// Between LMPs, and after the last one, a channel holds the end value of the previous LMP; before
// the first one it is at rest.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "host/motor/joint_move.hpp"
#include "host/motor/stroke_path.hpp"
#include "host/motor/time_law.hpp"
#include "shared/frames/frame_interpolation.hpp"
#include "shared/frames/task_frame.hpp"

namespace coverbal::motor {

enum class Channel : int { kPosition = 0, kOrientation = 1, kHandShape = 2, kGaze = 3 };
inline constexpr int kNumChannels = 4;

enum class Phase { kPreparation, kStroke, kHold, kRetraction };
const char* phaseName(Phase p);

// Which derivatives of a point trajectory an evaluation computes.
enum class Derivatives { kNone, kVelocity, kAcceleration };

// A point trajectory (m, m/s, m/s²) — wrist or gaze point.
struct PointState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
};

class LocalMotorProgram {
 public:
  // Position or gaze: quintic Hermite move (also holds: p0 = p1, zero rates).
  static LocalMotorProgram move(Channel c, double t0, double t1, const QuinticMove& m);
  // Position along a stroke path, timed by a time law over [t0, t1].
  static LocalMotorProgram path(double t0, double t1, const StrokePath& p, const TimeLaw& law);
  // Position (or gaze point) through keys (time, point), C¹ cubic Hermite with three-point
  // tangents, zero velocity at the first and last key.
  static LocalMotorProgram keySpline(std::vector<double> times, std::vector<Eigen::Vector3d> p_W,
                                     Channel c = Channel::kPosition);
  // Orientation: slerp q0 → q1 timed by law.
  static LocalMotorProgram slerp(double t0, double t1, const Eigen::Quaterniond& q0,
                                 const Eigen::Quaterniond& q1, const TimeLaw& law,
                                 const Eigen::Vector3d& w_orientation_H);
  // Orientation turning with an arc path (chop): q(t) = path.rotationAt(σ) · q0.
  static LocalMotorProgram arcTurn(double t0, double t1, const Eigen::Quaterniond& q0,
                                   const StrokePath& arc, const TimeLaw& law,
                                   const Eigen::Vector3d& w_orientation_H);
  // Orientation through keys, slerp linear in time between them.
  static LocalMotorProgram keyOrientations(std::vector<double> times,
                                           std::vector<Eigen::Quaterniond> q,
                                           const Eigen::Vector3d& w_orientation_H);
  static LocalMotorProgram hand(double t0, double t1, frames::HandShape shape);
  // Position or orientation along a joint-space move (joint_move.hpp) over [t0, t0 + duration];
  // the two channels of one move share it.
  static LocalMotorProgram joint(Channel c, double t0, std::shared_ptr<const JointMove> m,
                                 const Eigen::Vector3d& w_orientation_H = Eigen::Vector3d::Zero());

  Channel channel() const { return channel_; }
  double start() const { return t0_; }
  double end() const { return t1_; }
  // Gesture id and phase, for reports.
  std::string gesture;
  Phase phase = Phase::kStroke;

  // Evaluation at t, clamped into [start, end] (precondition: the matching channel). The
  // derivatives not asked for are left zero (the others are the same): only handovers read the
  // acceleration (a stroke path's costs two more path evaluations), only some callers the velocity.
  PointState point(double t, Derivatives d = Derivatives::kAcceleration) const;
  Eigen::Quaterniond orientation(double t) const;
  const Eigen::Vector3d& orientationWeights() const { return w_orientation_H_; }
  frames::HandShape handShape() const { return hand_; }
  // Ends the program at t (start ≤ t ≤ end): the effector is handed over then.
  void truncate(double t) { t1_ = t < t0_ ? t0_ : (t < t1_ ? t : t1_); }
  // The joint-space move it follows (joint()), else null.
  const JointMove* jointMove() const {
    const auto* m = std::get_if<std::shared_ptr<const JointMove>>(&motion_);
    return m ? m->get() : nullptr;
  }

 private:
  struct Path {
    StrokePath path;
    TimeLaw law;
  };
  struct KeySpline {
    std::vector<double> t;
    std::vector<Eigen::Vector3d> p, v;
  };
  struct Slerp {
    frames::SlerpArc arc;  // q0 → q1 (the arc's angle computed once)
    TimeLaw law;
  };
  struct ArcTurn {
    Eigen::Quaterniond q0;
    StrokePath arc;
    TimeLaw law;
  };
  struct KeyOrient {
    std::vector<double> t;
    std::vector<Eigen::Quaterniond> q;
  };
  std::variant<QuinticMove, Path, KeySpline, Slerp, ArcTurn, KeyOrient,
               std::shared_ptr<const JointMove>, std::monostate>
      motion_;
  Channel channel_ = Channel::kPosition;
  double t0_ = 0.0, t1_ = 0.0;
  double t1_planned_ = 0.0;  // end before any truncation: the time law's scale
  Eigen::Vector3d w_orientation_H_ = Eigen::Vector3d::Zero();
  frames::HandShape hand_ = frames::HandShape::kOpen;
};

// The limb's state at rest (before the first and after the last program).
struct RestState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // wrist (arms) or gaze point (head)
  Eigen::Quaterniond R = Eigen::Quaterniond::Identity();
  frames::HandShape hand = frames::HandShape::kOpen;
};

class MotorControlProgram {
 public:
  explicit MotorControlProgram(const RestState& rest = {}) : rest_(rest) {}

  const RestState& rest() const { return rest_; }
  // Cuts every program of every channel at t and drops those that start after t; activity
  // intervals are cut likewise.
  void handOver(double t);
  // Appends a program; it must not start before the last program of its channel (throws
  // MotorError naming the gesture otherwise).
  void add(LocalMotorProgram lmp);
  // The limb is commanded by a gesture over [t0, t1] (merged with overlapping intervals).
  void addActivity(double t0, double t1);

  // kPosition (arms) or kGaze (head); `d` as LocalMotorProgram::point.
  PointState point(double t, Channel c = Channel::kPosition,
                   Derivatives d = Derivatives::kAcceleration) const;
  Eigen::Quaterniond orientation(double t) const;
  Eigen::Vector3d orientationWeights(double t) const;
  frames::HandShape handShape(double t) const;
  bool active(double t) const;

  const std::vector<LocalMotorProgram>& programs(Channel c) const {
    return programs_[static_cast<int>(c)];
  }
  const std::vector<std::array<double, 2>>& activity() const { return activity_; }
  bool empty() const;
  // Start and end of all programs and activity intervals, sorted, unique.
  std::vector<double> boundaries() const;

 private:
  const LocalMotorProgram* find(Channel c, double t) const;
  RestState rest_;
  std::array<std::vector<LocalMotorProgram>, kNumChannels> programs_;
  std::vector<std::array<double, 2>> activity_;
};

}  // namespace coverbal::motor
