// Run-time production of a planned utterance: what Salem et al. (2012, sections 5 and 8) leave as
// future work — "predicted values must be controlled at run-time and, if necessary, adjusted
// based on constantly updated feedback information on the robot state".
//
// The batch plan (UtterancePlanner::plan: speech, phases, motor plan) is the schedule an
// utterance starts with. While it plays, in step with the robot (the lock-step sim calls
// observe() after every control tick with the plant's wrists; a real robot's would come from
// rt/joint_states), this scheduler
//
//  1. steps each chunk's blackboard at the plan time it happens: chunk n+1 goes InPrep and is
//     produced (Pending) when chunk n is Activated, from the robot's state measured then (the
//     arms' measured lead, below); Lurking until its first command or word goes out (Activated);
//     Executing once its preparation is confirmed on track by the measured wrist (or its speech
//     runs); Subsiding when its speech has ended and its stroke onset has been measured (or
//     missed); Done when its gesture has ended or handed its arm over;
//  2. every frame period (rate r) during each preparation, compares the measured wrist with where
//     the robot's response model (the calibration's ServoModel, else its lag) puts the executed
//     wrist on the plan, as a time: how far behind (or ahead of) that path the arm is (always
//     measured: lateness()). With RuntimeConfig::feedback, where it runs behind by more than
//     the tolerance, it re-times the rest of that preparation to make the difference up by the
//     stroke onset, within the joints' fast limits (ForwardModelConfig::fast_limit_fraction over
//     limit_fraction: the planned preparation's headroom; none where the planner already used
//     it), and reports it (kFeedbackRetime). The arm's commands then run that much ahead of the
//     plan from there on, so its next preparation also starts earlier. What the headroom cannot
//     make up stays late; an arm ahead of its model is left alone (the calibrated entry bias
//     places that).
//  3. produces the frames the target gets: on the rate-r grid, each arm's pose from the motor
//     plan at its corrected time (before any correction: the plan's own poses at the grid times,
//     i.e. sampling strategy 2 with every frame). A frame is final once it is handed out and due
//     within the frame lead; corrections start at the first frame not yet final.
//  4. with the arms' measured joints, re-plans each retraction (and, asked, each preparation
//     from rest or a hold) from the configuration the arm is really in when its first frame is
//     produced (observe()'s second form; kReplannedFromState).
//
// Deterministic: the same plan and the same measured states give the same frames and logs.
// Host-side (allocates); observe() is called once per control tick, next()/revise() by the
// stream's consumer (sim::FrameSource through perform::LiveFrameSource).
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "host/motor/joint_move.hpp"
#include "host/scheduler/servo_model.hpp"
#include "host/scheduler/utterance_planner.hpp"
#include "shared/frames/task_frame.hpp"

namespace coverbal::scheduler {

struct RuntimeConfig {
  double frame_period_s = 0.05;  // 1 / r: frames and feedback checks (PlannerConfig::sampling)
  // The target's control period (s; the hardware file's control rate): with a motor planner,
  // the response model runs on the commands the target makes of the plan, emulated at it
  // (MotorPlanner::trackedWrists), as the planner placed the arrivals.
  double control_period_s = 1e-3;
  // Frames reach the target this long before their plan time: the target's Hermite interpolation
  // needs frame i+2 by the time of frame i (two periods), plus a margin.
  double frame_lead_s = 0.105;
  // Lateness (s) the feedback leaves alone: half the ±20 ms stroke-onset bound, so that what it
  // leaves cannot by itself push an onset out of the bound.
  double lateness_tolerance_s = 0.010;
  bool feedback = true;  // false: measured only (blackboards, onsets, lateness)
  // With measured joints (observe's second form): joint-space moves from a standstill are
  // re-planned from the arm's measured configuration (kReplannedFromState) — retractions, and
  // with replan_preparations preparations too. Measured over the sync bench, re-planning the
  // preparations costs stroke onsets (default plant 19 -> 16 of 46 within ±20 ms, 0.3x body
  // 15 -> 14): the planner times each preparation on its own joint path, which a re-planned one
  // leaves; so it is off by default (docs/scheduler.md).
  bool replan_moves = true;
  bool replan_preparations = false;
  double onset_radius_m = 0.01;  // the stroke-onset criterion (perform::StrokeOnsetCriterion)
  double onset_window_s = 0.5;   // missed if not by planned onset + this
  double start_s = 0.0;          // plan time at which the run starts (chunk 0 goes InPrep)
  // Plan time at which the run ends (the sim's last tick, say): a lengthened retraction ends a
  // frame period before it, so its stream ends inside the run.
  double end_s = std::numeric_limits<double>::infinity();
};

// One feedback check: how far behind the response model's path an arm ran (s, < 0 ahead), at
// plan time t_s, to_onset_s before its planned stroke onset.
struct LatenessSample {
  int gesture = -1, side = 1;
  double t_s = 0.0, to_onset_s = 0.0, late_s = 0.0;
};

// A measured stroke onset, per gesture (the latest of its arms), plan time.
struct RuntimeOnset {
  int gesture = -1;               // into PlannedUtterance::gestures
  std::optional<double> onset_s;  // nullopt: not (yet) measured, or missed
  bool missed = false;
};

class RuntimeScheduler {
 public:
  // `plan` must outlive the scheduler. The response model and lag come from `forward` (the
  // planner's ForwardModelConfig: the robot's calibration); without a usable model the lag
  // alone predicts the executed wrist. `motor` (optional; must outlive the scheduler): the
  // planner's model of the target's tracking IK, with which a re-planned move starts where that
  // IK settles the move's start pose from the measured joints — without it only moves whose arm
  // already executes their standstill are re-planned. Throws std::invalid_argument for a config
  // out of range.
  RuntimeScheduler(const PlannedUtterance& plan, const ForwardModelConfig& forward,
                   RuntimeConfig config, const motor::MotorPlanner* motor = nullptr);

  // The robot's measured wrists (W, m) at plan time t_s (non-decreasing across calls; those
  // before RuntimeConfig::start_s are ignored). Steps
  // the blackboards, measures onsets and, on the frame grid, runs the feedback.
  void observe(double t_s, const std::array<Eigen::Vector3d, 2>& p_W);
  // The same with the arms' measured joints (rad, ArmChain order; left, right), from which the
  // plan's joint-space moves from a standstill — preparations from rest or from a hold,
  // retractions — are re-planned when their first frame is produced (RuntimeConfig::
  // replan_moves): same duration, same end configuration, velocity and wrist poses, but from the
  // configuration the arm is really in. The planner starts them from its own IK settle of the
  // pose there, which on a redundant arm can be another branch than the one the target's IK
  // holds (after a long tracked gesture); the target's IK then follows a wrist path meant for
  // another configuration, into the joints' limits.
  void observe(double t_s, const std::array<Eigen::Vector3d, 2>& p_W,
               const std::array<model::ArmJoints, 2>& q_arm);

  // The next frame of the stream (plan-time order, sequence numbers increasing); false once the
  // stream has ended. The frame handed out before this call counts as delivered.
  bool next(frames::TaskFrame& out);
  // The consumer's frame that is handed out but not yet delivered: where a correction made since
  // then changes it, it is rewritten (same or earlier plan time, same sequence number).
  void revise(frames::TaskFrame& held) const;

  const RuntimeConfig& config() const { return config_; }
  const std::vector<Blackboard>& blackboards() const { return blackboards_; }
  const std::vector<Adaptation>& adaptations() const { return adaptations_; }
  const std::vector<RuntimeOnset>& onsets() const { return onsets_; }
  const std::vector<LatenessSample>& lateness() const { return lateness_; }
  // An arm's commands run this far ahead of the plan (s) at command time t_s (0: as planned).
  double armLead(int side, double t_s) const;
  // Feedback re-timings made (kFeedbackRetime), and joint moves re-planned from measured joints
  // (kReplannedFromState, reported or not).
  int corrections() const { return corrections_; }
  int replannedMoves() const { return replanned_; }
  // What the arm's frames command at stamp t_s (plan time): the plan at the arm's corrected time
  // with re-planned moves in; nullopt where the plan does not command the arm.
  std::optional<Eigen::Vector3d> commandedWrist(int side, double t_s) const;
  std::size_t framesProduced() const { return produced_; }
  // Every chunk Done (or the run went past the plan's end).
  bool finished() const;

 private:
  struct Ramp {
    double a_s, b_s, amount_s;  // command time: the lead grows by amount_s from a_s to b_s
  };
  struct ArmWindow {  // one gesture's part on one arm, command time
    int gesture = -1;
    double stroke_start_s = 0.0;  // where its motor program's stroke begins
    Eigen::Vector3d p_star_W = Eigen::Vector3d::Zero();
    bool inside = false;  // measured wrist within the onset radius at the last sample
    std::optional<double> onset_s;
    bool confirmed = false;  // preparation seen on track
  };
  struct MoveReplan {  // one of the plan's joint moves from a standstill, command time
    double t0_s = 0.0, t1_s = 0.0;
    const motor::JointMove* planned = nullptr;
    std::shared_ptr<const motor::JointMove> replanned;  // null: as planned
    Eigen::Vector3d w_orientation_H = Eigen::Vector3d::Zero();
    motor::Phase phase = motor::Phase::kPreparation;
    std::string gesture_id;
    bool decided = false;
  };
  void predictFrom(int side, std::size_t from);
  const Eigen::Vector3d* predictedAt(int side, long k) const;  // null: says nothing there
  const MoveReplan* replannedAt(int side, double t_s) const;
  void replanMoves(double stamp_s);  // before the frame at stamp_s is produced
  void replan(int side, MoveReplan& r);
  double finalLead(int side) const;
  frames::TaskFrame frameAt(double t_s) const;
  // One arm's goal in the frame at stamp t_s: the plan at the arm's corrected time (at_stamp: the
  // plan sampled at t_s) with re-planned moves in. frameAt() and commandedWrist() both use it.
  frames::ArmGoal armGoal(int side, double t_s, const motor::PlanSample& at_stamp) const;
  double chunkStart(std::size_t c) const;  // its first command or word, plan time
  void stepBlackboards(double t_s);
  void measureOnsets(double t_s, const std::array<Eigen::Vector3d, 2>& p_W);
  void feedback(double t_s, const std::array<Eigen::Vector3d, 2>& p_W);
  // Plan time at which the predicted path (uncorrected plan) passes nearest p_W within the match
  // window around t_s; nullopt where that says nothing about time (slow path, far off, edge).
  std::optional<double> matchedTime(int side, double t_s, const Eigen::Vector3d& p_W) const;
  double firstOpenStamp(double now_s) const;

  const PlannedUtterance& plan_;
  RuntimeConfig config_;
  const motor::MotorPlanner* motor_ = nullptr;
  double servo_lag_s_ = 0.0;
  double max_speed_up_ = 1.0;
  // Commanded (plan, re-planned moves in) and predicted executed wrist per arm on a uniform grid
  // (dt_s_ from t0_s_); empty: the arm is never commanded. active_: commanded at that sample.
  ServoModel servo_;
  bool use_model_ = false;
  long lag_samples_ = 0;
  double t0_s_ = 0.0, dt_s_ = 0.005;
  std::array<std::vector<Eigen::Vector3d>, 2> command_W_, predicted_W_;
  std::array<std::vector<char>, 2> active_;
  std::array<std::vector<MoveReplan>, 2> moves_;
  std::array<model::ArmJoints, 2> measured_q_{model::ArmJoints::Zero(), model::ArmJoints::Zero()};
  bool have_joints_ = false;
  int corrections_ = 0, replanned_ = 0;
  double limit_fraction_ = 1.0;      // ForwardModelConfig::limit_fraction
  double replanned_end_s_ = -1e300;  // latest end of a re-planned move, command time
  std::array<std::vector<Ramp>, 2> ramps_;
  std::array<std::vector<ArmWindow>, 2> windows_;
  std::vector<Blackboard> blackboards_;
  std::vector<Adaptation> adaptations_;
  std::vector<RuntimeOnset> onsets_;
  std::vector<LatenessSample> lateness_;
  double first_stamp_s_ = 0.0, last_stamp_s_ = 0.0;
  double now_s_ = -1e300, next_check_s_ = -1e300;
  // Stream: grid index of the next frame to hand out; stamp of the frame handed out last and of
  // the one before (delivered).
  long next_index_ = 0;
  double handed_s_ = -1e300, delivered_s_ = -1e300;
  std::uint32_t next_sequence_ = 0, handed_sequence_ = 0;
  bool ended_ = false;
  std::size_t produced_ = 0;
};

}  // namespace coverbal::scheduler
