// A planned utterance: the motor control programs of both arms and the head, evaluable at any plan
// time, with the feasibility projection applied and the planner's report.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "host/motor/feasibility.hpp"
#include "host/motor/motor_program.hpp"
#include "shared/frames/task_frame.hpp"
#include "shared/model/kinematics.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::motor {

struct ArmSample {
  bool active = false;
  frames::HandShape hand = frames::HandShape::kOpen;
  Eigen::Vector3d p_WH = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_WH = Eigen::Vector3d::Zero();  // planned velocity (before projection), m/s
  Eigen::Quaterniond R_WH = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_orientation_H = Eigen::Vector3d::Zero();
  bool projected = false;  // the planned pose was infeasible and replaced by the nearest reachable
};

// Where the planner last left an arm standing (a hold's pose or rest, W) and the joints the
// target's IK holds it with there: the next preparation from that standstill starts from these
// joints, not from a settle of the pose from rest (which, on a redundant arm after a tracked
// gesture, can be another branch).
struct HeldJoints {
  bool valid = false;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  model::ArmJoints q = model::ArmJoints::Zero();
};

struct PlanSample {
  std::array<ArmSample, 2> arm;
  bool gaze_active = false;
  Eigen::Vector3d p_WG = Eigen::Vector3d(1.0, 0.0, 0.6);
};

// A stretch of plan time in which an arm's planned poses are infeasible.
struct FeasibilityIssue {
  model::Side side = model::Side::kRight;
  std::string gesture;
  double t_begin_s = 0.0, t_end_s = 0.0;
  double worst_position_error_m = 0.0;
  double worst_at_s = 0.0;
  std::string reason;
};

// One key of a keyframed head (a keyframe animation naming the virtual human's neck or skull
// joints), as planned: the face's forward direction taken as the robot head's pan and tilt.
struct HeadKey {
  std::string gesture;
  int index = 0;                                          // 0-based, in the animation's order
  double t_s = 0.0;                                       // plan time (commands) of the key
  model::HeadJoints q = model::HeadJoints::Zero();        // the head's joints, rad (clamped)
  model::HeadJoints q_asked = model::HeadJoints::Zero();  // before clamping to the limits
  double roll_rad = 0.0;  // the virtual head's roll about its forward direction (dropped)
  Eigen::Vector3d p_WG = Eigen::Vector3d::Zero();  // the gaze point that turns the head to q
  bool clamped = false;
};

struct PlanReport {
  std::vector<FeasibilityIssue> infeasible;  // positions projected to the nearest reachable ones
  // Poses whose position is reachable but whose held orientation is not (a 5-DOF arm): reported,
  // not projected (the target's weighted IK trades the components); worst_position_error_m is
  // then the worst orientation error in rad.
  std::vector<FeasibilityIssue> orientation_limited;
  std::vector<std::string> warnings;
  std::string checker;  // which feasibility checker ran
};

class MotorPlan {
 public:
  const MotorControlProgram& arm(model::Side s) const { return arms_[model::index(s)]; }
  const MotorControlProgram& head() const { return head_; }
  double startTime() const { return t_start_s_; }
  double endTime() const { return t_end_s_; }
  const PlanReport& report() const { return report_; }
  // Whether the feasibility check moved any pose (evaluate() then differs from the programs).
  bool projected() const { return !projections_[0].empty() || !projections_[1].empty(); }
  // Where the head looks from (its tip frame at rest, W): gaze errors are angles seen from here.
  const Eigen::Vector3d& gazeOrigin_W() const { return gaze_origin_W_; }
  // The keys of every keyframed head, in plan-time order (a later gesture's preparation cutting
  // into an animation drops the keys after it).
  const std::vector<HeadKey>& headKeys() const { return head_keys_; }

  // The plan at t (s): MCP states, with infeasible wrist poses replaced by the nearest reachable
  // ones (projected = true). The planner's scan stores the checker's projection at every scan
  // time of an infeasible stretch (and its feasible neighbours, where the correction is zero); in
  // between, the correction (offset in position, rotation in orientation) is interpolated, so
  // evaluation is cheap, deterministic, and continuous where the stretch begins and ends.
  // velocity false: ArmSample::v_WH is left zero (the frame sampler does not read it).
  void evaluate(double t_s, PlanSample& out, bool velocity = true) const;
  // Start/end of every local motor program (segment and phase boundaries) in [start, end].
  std::vector<double> segmentBoundaries() const;
  // Times at which a discrete field changes (hand shape, arm or gaze activity), plus start and end:
  // every sampling strategy puts a frame there.
  std::vector<double> switchTimes() const;

 private:
  friend class MotorPlanner;
  std::array<MotorControlProgram, 2> arms_;
  MotorControlProgram head_;
  std::shared_ptr<const FeasibilityChecker> checker_;
  double w_position_ = 1.0;
  Eigen::Vector3d gaze_origin_W_ = Eigen::Vector3d::Zero();
  double t_start_s_ = 0.0, t_end_s_ = 0.0;
  PlanReport report_;
  std::vector<HeadKey> head_keys_;
  // Correction of one infeasible stretch, sampled at the planner's scan times.
  struct Projection {
    std::vector<double> t_s;
    std::vector<Eigen::Vector3d> dp_W;          // reachable − planned position, m
    std::vector<Eigen::Quaterniond> dR_W;       // reachable · planned⁻¹
    bool open_begin = false, open_end = false;  // no feasible neighbour on that side: held
  };
  std::array<std::vector<Projection>, 2> projections_;
  std::array<HeldJoints, 2> held_;  // while planning: each arm's last standstill
};

}  // namespace coverbal::motor
