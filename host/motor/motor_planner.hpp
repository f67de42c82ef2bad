// The motor planner: gestures in task space (gesture_spec.hpp) → motor control programs per limb
// (motor_plan.hpp). Configure-time object: build it once from the robot model, its rest pose and
// the virtual-human skeleton; plan() may be called for every utterance.
//
// Per gesture and arm it builds local motor programs for
//  - the preparation: a quintic move from the limb's state when the gesture takes over (rest, or
//    wherever the previous gesture has the hand then, with its velocity and acceleration: the MCP
//    hands the effector over) to the stroke's start, arriving at rest; orientation slerped with a
//    minimum-jerk law; the gesture's hand shape from the preparation's start; into a stroke that
//    moves, the preparation arrives with the stroke's start velocity (stroke_entry_speed);
//  - the stroke: one program per movement segment along its path. Segment durations come from the
//    spec or from ACE's amplitude law on the path length, scaled to fill the stroke when its end is
//    fixed. Joins whose tangents agree are passed at a common speed (the smaller mean speed of
//    the two segments), corners at zero speed: velocity is continuous at every join and each
//    segment's speed profile is bell-shaped (the quintic time law);
//  - the post-stroke hold, and the retraction to rest (duration from the amplitude law unless
//    fixed), which the next gesture's preparation replaces when it starts earlier.
// Symmetrical gestures mirror the dominant arm's movement; keyframe animations are played on the
// virtual human and only the scaled wrist poses kept. Every planned pose is checked against the
// robot through a FeasibilityChecker; infeasible stretches are reported and projected.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "host/motor/feasibility.hpp"
#include "host/motor/gesture_spec.hpp"
#include "host/motor/motor_plan.hpp"
#include "host/motor/virtual_human.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/model/robot_model.hpp"

namespace coverbal::util {
class JobRunner;
}

namespace coverbal::motor {

struct PlannerOptions {
  double min_phase_s = 0.1;   // floor of amplitude-law durations (preparation, segment, retraction)
  double gaze_shift_s = 0.3;  // gaze preparation/retraction when no arm sets it (lengthened
                              // where the head's speed needs more)
  double head_velocity_fraction = 0.8;  // of the head joints' URDF speed a gaze shift may use
  double secondary_orientation_weight = 0.1;
  double join_tangent_tolerance_rad = 1e-3;  // joins straighter than this are passed at speed
  // The preparation flows into a moving stroke (ACE): the stroke's first segment starts at this
  // fraction of its mean speed (time-law boundary speed, 0..TimeLaw::kMaxBoundarySpeed) and the
  // preparation arrives with that velocity, so the hand crosses its last centimetre to the
  // stroke start in a few ms instead of creeping in at rest. 0: rest-to-rest (a static stroke,
  // a posture, always starts at rest).
  double stroke_entry_speed = 1.0;
  // Preparations that start with the arm at a standstill (at rest, or holding the previous
  // gesture's last pose) and retractions to rest interpolate the arm's joints (joint_move.hpp)
  // between the configurations where the target's tracking IK settles on those poses; false:
  // straight quintic wrist lines with slerped orientation, which the tracking IK follows with a
  // spinning shoulder from the hanging arm. A preparation that takes over a moving hand stays a
  // task-space quintic either way.
  bool joint_space_moves = true;
  double feasibility_check_rate_hz = 100.0;  // poses scanned per second of activity (plus all
                                             // program boundaries); the IK checker solves a
                                             // subset of them (IkFeasibilityOptions::path_stride)
};

class MotorPlanner {
 public:
  // rest_q: rest pose in RobotModel::joints() order (config::restPose). The model, skeleton and
  // checker are copied/shared; nullptr checker: an IkFeasibility on `model` (the other arm at
  // rest_q).
  MotorPlanner(const model::RobotModel& model, const std::vector<double>& rest_q,
               const config::HandPresets& presets, VirtualHuman skeleton,
               std::shared_ptr<const FeasibilityChecker> checker = nullptr,
               const PlannerOptions& options = {});

  // Throws MotorError naming the gesture and what is wrong.
  // check_feasibility false: the poses are not checked (no report, no projection) until
  // checkFeasibility() is called on the plan — for planners that re-plan and keep only the last.
  MotorPlan plan(const MotorRequest& request, bool check_feasibility = true) const;
  // Checks every planned pose against the robot (FeasibilityChecker), reports and projects the
  // infeasible ones. plan() does it unless told not to; call it once per plan.
  // `alongside` (if any) runs beside the checks, on the runner's worker: it may read the plan,
  // which is changed (report, projections) only after both ended. Exceptions of either are
  // rethrown here.
  void checkFeasibility(MotorPlan& plan, const util::JobRunner* runner = nullptr,
                        const std::function<void()>& alongside = {}) const;

  const RestState& rest(model::Side s) const { return rest_[model::index(s)]; }
  const RestState& gazeRest() const { return gaze_rest_; }
  const model::RobotModel& model() const { return model_; }
  const VirtualHuman& skeleton() const { return skeleton_; }
  const FeasibilityChecker& checker() const { return *checker_; }
  const PlannerOptions& options() const { return options_; }

  // A keyframe animation as the robot's wrist plays it: the arms whose virtual-human joints the
  // keys move, and per key (in order) the scaled wrist pose in W (palm-priority hand rotation).
  // The scheduler times preparations into the first key with these. Unknown joints are skipped
  // (with a warning into `warnings` when given); throws MotorError for a non-finite angle.
  // The arm's joints (rad, chain order) at the rest pose, and where the target's tracking IK
  // (ik::trackingIkConfig) settles on a static wrist pose (W; orientation task weights in the
  // hand frame), reached from `seed`: the position solved first, then the tracking steps run to
  // their fixed point (the orientation the arm cannot meet is traded as the target trades it).
  model::ArmJoints restJoints(model::Side s) const { return rest_q_arm_[model::index(s)]; }
  // other_q: the other arm's joints meanwhile (its capsules are obstacles); nullptr: at rest.
  model::ArmJoints settledJoints(model::Side s, const model::ArmJoints& seed,
                                 const Eigen::Vector3d& p_WH, const Eigen::Quaterniond& R_WH,
                                 const Eigen::Vector3d& w_orientation_H,
                                 const model::ArmJoints* other_q = nullptr) const;
  // The wrists (W, m) the target commands for the plan's arm poses, as target::Controller::track
  // makes them: the tracking IK (its null-space pull toward rest included) integrates each active
  // arm from the previous limited command toward the plan's pose and weights at that time, with
  // the reference's motion over the next step as its feed-forward (target::FrameBuffer's); the
  // head turns to the plan's gaze (its capsules are obstacles to the arms); the joint limiter
  // (shared/limits, at the target's default margin and speed) turns that into the command, from
  // the rest pose at the plan's start, every dt_s (the target's control period). Out of it: where
  // the command cannot follow the plan (a self-collision constraint holding the wrists apart, an
  // orientation a 5-DOF arm trades against the position, a joint at its bound, the IK's damping
  // or the joints' acceleration limit on a fast path). The frames' interpolation (within the
  // sampler's tolerance of the plan) is left out. p_W[s][k] is the wrist of arm s's commanded
  // joints at plan.startTime() + k dt_s, up to t_end_s. Precondition: dt_s > 0.
  struct TrackedWrists {
    double t0_s = 0.0, dt_s = 1e-3;
    std::array<std::vector<Eigen::Vector3d>, 2> p_W;  // at least one step each
    // Arm side's wrist at t (s): linear between the steps, the first or last outside them.
    Eigen::Vector3d at(int side, double t_s) const;
  };
  void trackedWrists(const MotorPlan& plan, double t_end_s, double dt_s, TrackedWrists& out) const;
  // The same from t_begin_s with both arms' commands at q_arm_start (rad, chain order; at rest
  // velocity), the other joints at rest: a phase on its own, from where the arm will be.
  void trackedWrists(const MotorPlan& plan, double t_begin_s,
                     const std::array<model::ArmJoints, 2>& q_arm_start, double t_end_s,
                     double dt_s, TrackedWrists& out) const;
  // settledJoints() remembers its answers (the scheduler asks for the same poses in each re-plan
  // of an utterance); this forgets them. Answers do not depend on it.
  void clearSettledCache() const;
  // Settles, ahead of plan(), what the plan of gesture g needs where its arms start from rest
  // and that does not depend on its timing: for a two-armed gesture each arm against the other
  // at rest and then against the other's result (and a moved movement's start). The scheduler
  // calls it beside its estimates, so the plan finds the answers remembered. Invalid specs are
  // left for plan() to report.
  void prefetchFromRest(const GestureSpec& g) const;
  // The velocity (W, m/s) with which an arm's stroke starts, for its natural segment durations
  // (zero for a static posture): the preparation arrives with it (stroke_entry_speed).
  Eigen::Vector3d strokeEntryVelocity(const GestureSpec& g, const ArmMovement& arm) const;

  struct KeyPose {
    Eigen::Vector3d p_WH = Eigen::Vector3d::Zero();
    Eigen::Quaterniond R_WH = Eigen::Quaterniond::Identity();
  };
  std::vector<model::Side> keyframeSides(const GestureSpec& g) const;
  std::vector<KeyPose> keyframeWristPoses(const GestureSpec& g, model::Side side,
                                          std::vector<std::string>* warnings = nullptr) const;
  // A keyframe animation's head: whether its postures name one of the virtual human's neck or
  // skull joints, and per key (in order) the robot's head joints that point its gaze axis along
  // the virtual face's forward direction (pan = yaw, tilt = pitch on a pan/tilt head), clamped to
  // the joints' limits shrunk by the target's margin, with the gaze point (1 m along the gaze
  // axis from the head's tip) that turns the target's head there; HeadKey::t_s is the key's time
  // as given. Warnings (when given): each clamped key, named; the roll about the face's forward
  // direction, which a 2-DOF head cannot take, once. Throws MotorError for a non-finite angle.
  bool keyframesMoveHead(const GestureSpec& g) const;
  std::vector<HeadKey> keyframeHeadKeys(const GestureSpec& g,
                                        std::vector<std::string>* warnings = nullptr) const;
  // The head joints (rad) whose gaze axis points along d_W (W), the solution nearest the zero
  // pose; not clamped to the limits.
  model::HeadJoints headJointsAlong(const Eigen::Vector3d& d_W) const;
  // The gaze point that turns the target's head to q (rad): 1 m along its gaze axis from its tip.
  Eigen::Vector3d gazePointOf(const model::HeadJoints& q) const;
  // The head joints' bounds the head keys are clamped to (URDF limits shrunk by the target's
  // margin), rad.
  const model::HeadJoints& headLower() const { return head_lower_; }
  const model::HeadJoints& headUpper() const { return head_upper_; }
  double forearmLength(model::Side s) const { return forearm_m_[model::index(s)]; }

 private:
  void trackedWristsFrom(const MotorPlan& plan, double t0_s, const std::vector<double>& q_start_rad,
                         double t_end_s, double dt_s, TrackedWrists& out) const;
  struct Segment;
  struct Timing;
  struct TwoArmed;
  struct FeasibilityFindings;
  // checkFeasibility's checks of every planned pose; reads the plan only.
  void assessFeasibility(const MotorPlan& plan, FeasibilityFindings& out) const;
  // A two-armed gesture's orientation goals and weights, and where each arm settles on its stroke
  // start against the other at rest (throws MotorError for a bad orientation).
  TwoArmed settleEachAgainstRest(const GestureSpec& g, const std::vector<ArmMovement>& arms) const;
  // How far (W, m) from arm i's stroke start the target's IK holds its wrist beside the other arm
  // (settled against the other's settle in t).
  Eigen::Vector3d heldApart(const std::vector<ArmMovement>& arms, const TwoArmed& t,
                            std::size_t i) const;
  std::vector<Segment> buildSegments(const GestureSpec& g, const ArmMovement& arm) const;
  // keyframed: the gesture's keyframes move an arm or the head (their span is the stroke's).
  Timing timing(const GestureSpec& g, const std::vector<std::vector<Segment>>& arm_segments,
                bool keyframed) const;
  // The virtual human's posture at each key (joints absent keep their previous value, initially
  // 0). Warnings (when given): unknown joints, extra DOF values.
  std::vector<VirtualHuman::Posture> keyframePostures(const GestureSpec& g,
                                                      std::vector<std::string>* warnings) const;
  double preparationStart(const GestureSpec& g, const MotorControlProgram& mcp,
                          const Eigen::Vector3d& p_target, double t_stroke) const;
  // Plans one arm; returns its preparation start and activity end.
  std::array<double, 2> planArm(const GestureSpec& g, const ArmMovement& arm,
                                std::vector<Segment> segments, const Timing& timing,
                                MotorPlan& plan) const;
  std::array<double, 2> planKeyframes(const GestureSpec& g, model::Side side, const Timing& timing,
                                      MotorPlan& plan) const;
  // The head's program: a gaze shift into the gesture's gaze point, held to the hold's end, then
  // back to rest; with `keys` (keyframeHeadKeys) the shift goes into the first key's gaze point
  // and the stroke runs through the keys' gaze points (timed as an arm's keys; their t_s set to
  // the plan times) before the hold on the last. The keys go into the plan's headKeys().
  void planGaze(const GestureSpec& g, double t_prep, const Timing& timing, MotorPlan& plan,
                std::vector<HeadKey>* keys = nullptr) const;
  // Shortest quintic gaze shift (s) between two gaze points the head's speed allows.
  double gazeShiftDuration(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W) const;
  // The preparation of an arm into (p_start, q_start, hand) at the stroke onset, from its state
  // when it starts, arriving with velocity v_end_W (m/s; the stroke's start velocity when the
  // preparation flows into a moving stroke, else zero); returns that start.
  // From a standstill with joint_space_moves, the move is a JointMove into settledJoints()
  // (returned in q_arrive; else q_arrive is the rest pose's joints). It ends at (p_arrive,
  // R_arrive): (p_start, q_start), or with settle_position (a joint-space move only) the wrist
  // pose of q_arrive. `held`: where the arm last stood (its joints seed the start where the
  // arm still stands there at the preparation's start, and the arrival of a task-space move).
  double addPreparation(const GestureSpec& g, model::Side side, MotorControlProgram& mcp,
                        const Timing& timing, const Eigen::Vector3d& p_start,
                        const Eigen::Quaterniond& q_start, frames::HandShape hand,
                        const Eigen::Vector3d& weights, const Eigen::Vector3d& v_end_W,
                        bool settle_position, const HeldJoints& held, model::ArmJoints& q_arrive,
                        Eigen::Vector3d& p_arrive, Eigen::Quaterniond& R_arrive) const;
  // q_seed: joints near the stroke's end (the preparation's arrival), seeding the settled
  // configuration of the hold and a joint-space retraction's start. `held` is set to where the
  // arm stands after it (the hold, or rest after a retraction).
  double addHoldAndRetraction(const GestureSpec& g, MotorControlProgram& mcp, model::Side side,
                              const Timing& timing, const Eigen::Vector3d& p_end,
                              const Eigen::Quaterniond& q_end, frames::HandShape hand_end,
                              const Eigen::Vector3d& weights, const model::ArmJoints& q_seed,
                              HeldJoints& held) const;
  // The first segment's time-law entry (TimeLaw::a) and the stroke's start velocity (m/s).
  std::pair<double, Eigen::Vector3d> strokeEntry(const std::vector<Segment>& segs) const;

  model::RobotModel model_;
  VirtualHuman skeleton_;
  std::shared_ptr<const FeasibilityChecker> checker_;
  PlannerOptions options_;
  std::array<RestState, 2> rest_;
  RestState gaze_rest_;
  Eigen::Vector3d gaze_origin_W_ = Eigen::Vector3d::Zero();   // head tip at rest
  double head_speed_rad_s_ = 0.0;                             // usable gaze turning speed
  model::HeadJoints head_lower_ = model::HeadJoints::Zero();  // head keys' bounds, rad
  model::HeadJoints head_upper_ = model::HeadJoints::Zero();
  std::array<double, 2> forearm_m_{};
  std::array<model::ArmJoints, 2> rest_q_arm_{model::ArmJoints::Zero(), model::ArmJoints::Zero()};
  struct TrackingIk;  // the target's tracking IK on a copy of the model
  std::shared_ptr<const TrackingIk> tracking_ik_;
};

}  // namespace coverbal::motor
