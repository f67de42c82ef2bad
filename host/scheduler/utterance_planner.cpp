#include "host/scheduler/utterance_planner.hpp"

#include "host/murml/limits.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "host/motor/hand_orientation.hpp"
#include "host/motor/joint_move.hpp"
#include "host/motor/motor_error.hpp"
#include "host/motor/time_law.hpp"
#include "host/motor/virtual_human.hpp"
#include "host/scheduler/stroke_fit.hpp"
#include "host/speech/pause_insertion.hpp"
#include "shared/model/kinematics.hpp"
#include "shared/util/json.hpp"

namespace coverbal::scheduler {

const char* toString(OnsetGoal g) {
  switch (g) {
    case OnsetGoal::kAffiliate:
      return "affiliate";
    case OnsetGoal::kTiming:
      return "timing";
    case OnsetGoal::kNone:
      return "none";
  }
  return "?";
}

namespace {

std::string fmtS(double s) {
  char b[48];
  std::snprintf(b, sizeof b, "%.3f s", s);
  return b;
}
std::string fmtMm(double m) {
  char b[48];
  std::snprintf(b, sizeof b, "%.1f mm", m * 1000.0);
  return b;
}

// How far past the planned stroke start the response model is asked where the executed wrist
// enters the onset radius (s): the onset criterion's own window (perform::StrokeOnsetCriterion).
constexpr double kPredictionWindow_s = 0.5;

// An arrival that cuts into the next gesture's preparation by less than this (s: one 1 kHz
// control tick) is not worth re-timing the utterance for.
constexpr double kArrivalTolerance_s = 1e-3;

// Moves one arm's whole part of a gesture (stroke start, every absolute point of its path) by
// offset_W (W, m); relative features (directions, distances, curve shapes) are kept.
void shiftArm(GestureForm& form, int side, const Eigen::Vector3d& offset_W) {
  for (motor::ArmMovement& arm : form.spec.arms) {
    if (model::index(arm.side) != side) continue;
    const Eigen::Vector3d p_old_W = arm.p_WH_start;
    arm.p_WH_start += offset_W;
    // A pointing hand keeps pointing at its referent from where it now is: the hand turned by
    // the rotation that takes the old pointing direction to the new one (the palm with it).
    if (form.point_target_W) {
      const Eigen::Vector3d from = *form.point_target_W - p_old_W;
      const Eigen::Vector3d to = *form.point_target_W - arm.p_WH_start;
      if (from.norm() > 1e-6 && to.norm() > 1e-6) {
        const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(from, to);
        arm.orientation.ext_finger_W = (turn * arm.orientation.ext_finger_W).normalized();
        arm.orientation.palm_normal_W = (turn * arm.orientation.palm_normal_W).normalized();
      }
    }
    for (motor::MovementSegment& seg : arm.segments) {
      if (seg.p_W_end) *seg.p_W_end += offset_W;
      for (Eigen::Vector3d& v : seg.via_W) v += offset_W;
    }
  }
  const auto s = static_cast<std::size_t>(side);
  if (form.p_start_W[s]) *form.p_start_W[s] += offset_W;
  if (form.p_end_W[s]) *form.p_end_W[s] += offset_W;
}

// The points that fix where an arm's stroke goes (W): its start and each segment's end (a
// linear segment without an end: start + direction * distance; a chop's and a curve's shape
// between stay relative to them).
std::vector<Eigen::Vector3d> strokePoints(const motor::ArmMovement& arm) {
  std::vector<Eigen::Vector3d> points = {arm.p_WH_start};
  Eigen::Vector3d at = arm.p_WH_start;
  for (const motor::MovementSegment& seg : arm.segments) {
    if (seg.p_W_end)
      at = *seg.p_W_end;
    else if (seg.kind == motor::MovementSegment::Kind::kLinear)
      at = at + seg.direction_W.normalized() * seg.distance_m;
    for (const Eigen::Vector3d& v : seg.via_W) points.push_back(v);
    points.push_back(at);
  }
  return points;
}

// Where the preparation comes to rest in its stroke start: a static posture (no stroke motion)
// or a keyframe animation's first key.
bool arrivesAtRest(const GestureForm& form) {
  return form.spec.keyframes.has_value() || form.stroke_duration_s <= 0.0;
}

std::string at(const murml::SourceLocation& w) {
  return w.file + ":" + std::to_string(w.line) + ":" + std::to_string(w.column);
}

// Arm joint vector of the full rest pose.
model::ArmJoints armJoints(const model::RobotModel& m, model::Side s,
                           const std::vector<double>& q) {
  model::ArmJoints out;
  for (int i = 0; i < model::kArmDof; ++i)
    out[i] = q[static_cast<std::size_t>(m.arm(s).joint_index[i])];
  return out;
}

// Held-orientation solves (preparationDuration): the position rows weigh this much (×5 per row) so
// the orientation is not bought by moving the wrist, which may move at most this far.
constexpr double kHeldPositionWeight = 25.0;
constexpr double kHeldPositionTolerance_m = 2e-3;

// Seeded by the position's solution: no restarts from elsewhere (a held orientation the arm cannot
// take at that position keeps the position's solution), and a bounded number of steps: most
// held orientations of the kitchen gestures are beyond a 5-DOF arm (0.05–1.5 rad short), so the
// solve ends at a compromise, not at convergence, and the forward model needs the joints to a
// few hundredths of a radian, not the last polish of an unreachable goal.
ik::IkConfig heldOrientationIkConfig() {
  ik::IkConfig c;
  c.solve_restarts = 0;
  c.solve_max_iterations = 40;
  return c;
}

// The forward model's model of the target's tracking IK with the target's null-space pull
// toward the rest posture (ik::withRestPosture).
ForwardModelConfig withRestPosture(ForwardModelConfig c, const model::RobotModel& robot,
                                   const config::HardwareConfig& hardware) {
  c.tracking_ik = ik::withRestPosture(c.tracking_ik, robot, config::restPose(robot, hardware));
  return c;
}

}  // namespace

UtterancePlanner::UtterancePlanner(const model::RobotModel& robot,
                                   const config::HardwareConfig& hardware, PlannerConfig config)
    : robot_(robot),
      hardware_(hardware),
      config_(config),
      task_space_(robot_),
      forward_(robot_, withRestPosture(config.forward, robot, hardware)),
      rest_q_(config::restPose(robot_, hardware_)),
      ik_(robot_),
      ik_held_(robot_, heldOrientationIkConfig()) {
  motor_ = std::make_unique<motor::MotorPlanner>(
      robot_, rest_q_, hardware_.hand_presets,
      motor::VirtualHuman::load(motor::VirtualHuman::referencePath()));
}

speech::SpeechInput UtterancePlanner::speechInput(const murml::Utterance& u) {
  speech::SpeechInput in;
  if (!u.speech.empty()) in.lang = u.speech.front().lang;
  for (const murml::Speech& s : u.speech) {
    std::size_t pos = 0;
    for (const murml::TimeMarker& m : s.markers) {
      if (m.offset > pos) in.text(s.text.substr(pos, m.offset - pos));
      in.marker(m.id, m.chunkborder);
      pos = std::max(pos, m.offset);
    }
    if (pos < s.text.size()) in.text(s.text.substr(pos));
  }
  return in;
}

std::vector<UtterancePlanner::ArmGoal> UtterancePlanner::armGoals(const GestureForm& form) const {
  std::vector<ArmGoal> goals;
  for (const motor::ArmMovement& arm : form.spec.arms) {
    const int s = model::index(arm.side);
    ArmGoal g;
    g.side = arm.side;
    g.p_start_W = *form.p_start_W[s];
    g.p_end_W = *form.p_end_W[s];
    const motor::OrientationPriority prio = arm.priority.value_or(
        arm.hand_shape == frames::HandShape::kPointing ? motor::OrientationPriority::kFinger
                                                       : motor::OrientationPriority::kPalm);
    g.R_start_W = motor::handRotation(arm.orientation, prio);
    g.w_orientation_H = motor::orientationWeights(prio);
    g.v_entry_W = motor_->strokeEntryVelocity(form.spec, arm);
    goals.push_back(g);
  }
  // A symmetrical gesture's mirrored arm moves the same joint distances (mirrored chains).
  if (form.spec.keyframes) {
    // The keys' wrist poses as the motor planner plays them: the preparation ends at the first.
    for (model::Side side : motor_->keyframeSides(form.spec)) {
      const auto keys = motor_->keyframeWristPoses(form.spec, side);
      if (keys.empty()) continue;
      ArmGoal g;
      g.side = side;
      g.p_start_W = keys.front().p_WH;
      g.p_end_W = keys.back().p_WH;
      g.R_start_W = keys.front().R_WH;
      g.w_orientation_H = motor::orientationWeights(motor::OrientationPriority::kPalm);
      goals.push_back(g);
    }
  }
  return goals;
}

double UtterancePlanner::preparationDuration(const GestureForm& form, bool from_previous,
                                             const GestureForm* previous) const {
  double duration = 0.0;
  const std::vector<ArmGoal> goals = armGoals(form);
  const std::vector<ArmGoal> previous_goals =
      from_previous && previous ? armGoals(*previous) : std::vector<ArmGoal>{};
  for (const ArmGoal& goal : goals) {
    const int s = model::index(goal.side);
    const Eigen::Vector3d target = goal.p_start_W;
    std::vector<double> q_from = rest_q_;
    ik::IkData data(robot_);
    data.q_arm[s] = armJoints(robot_, goal.side, rest_q_);
    for (const ArmGoal& prev_goal : previous_goals) {
      if (prev_goal.side != goal.side) continue;
      // Seed the previous gesture's final pose.
      ik::ArmTarget prev;
      prev.p_WH = prev_goal.p_end_W;
      prev.w_orientation_H.setZero();
      ik_.updateKinematics(data);
      ik_.solveArm(goal.side, prev, data);
      for (int i = 0; i < model::kArmDof; ++i)
        q_from[static_cast<std::size_t>(robot_.arm(goal.side).joint_index[i])] = data.q_arm[s][i];
    }
    if (config_.use_forward_model && motor_->options().joint_space_moves) {
      // The motor planner moves the arm in joint space, from rest or from where the target's IK
      // holds the previous gesture's last pose, into the configuration where that IK settles on
      // the stroke's start: that move's own joint speeds and accelerations time it.
      // The previous gesture's end reached as the motor planner reaches it (HeldJoints): from
      // where it settled on that gesture's start (from rest), not by a settle of the end pose
      // from rest, which on a redundant arm can be another branch with other distances.
      model::ArmJoints q_from_j = motor_->restJoints(goal.side);
      for (const ArmGoal& prev : previous_goals)
        if (prev.side == goal.side) {
          q_from_j = motor_->settledJoints(goal.side, q_from_j, prev.p_start_W, prev.R_start_W,
                                           prev.w_orientation_H);
          q_from_j = motor_->settledJoints(goal.side, q_from_j, prev.p_end_W, prev.R_start_W,
                                           prev.w_orientation_H);
        }
      const model::ArmJoints q_goal = motor_->settledJoints(goal.side, q_from_j, goal.p_start_W,
                                                            goal.R_start_W, goal.w_orientation_H);
      const model::ArmJoints qdot_end =
          motor::jointVelocityFor(robot_.arm(goal.side), q_goal, goal.v_entry_W);
      duration =
          std::max(duration, forward_.jointMoveDuration(goal.side, q_from_j, q_goal, qdot_end));
      continue;
    }
    if (!config_.use_forward_model) {
      // The planner's nominal estimate (ACE): amplitude law on the wrist's distance.
      model::ArmData ad;
      model::forwardKinematics(robot_.arm(goal.side), armJoints(robot_, goal.side, q_from), ad);
      duration =
          std::max(duration, motor::amplitudeDuration((target - ad.X_WT.translation()).norm()));
      continue;
    }
    // Where the target's tracking IK settles (its position rows dominate): the position first,
    // then the held hand-frame components (the soft one free) with the wrist kept there. Solving
    // all three components at the position's weight instead settles at a compromise centimetres
    // off the wrist position (a 5-DOF arm cannot hold all three) and never converges, so the
    // solver ran its whole restart budget for a pose the robot never takes.
    ik::ArmTarget pos;
    pos.p_WH = target;
    pos.w_orientation_H.setZero();
    ik_.updateKinematics(data);
    const model::ArmJoints q_from_arm = data.q_arm[s];
    ik_.solveArm(goal.side, pos, data);
    const model::ArmJoints q_pos = data.q_arm[s];
    const Eigen::Vector3d& w = goal.w_orientation_H;
    ik::ArmTarget held;
    held.p_WH = target;
    held.R_WH = goal.R_start_W;
    held.w_position = kHeldPositionWeight;
    for (int i = 0; i < 3; ++i) held.w_orientation_H[i] = w[i] >= 0.5 * w.maxCoeff() ? 1.0 : 0.0;
    const ik::SolveResult held_r = ik_held_.solveArm(goal.side, held, data);
    if (!(held_r.position_error_m <= kHeldPositionTolerance_m)) data.q_arm[s] = q_pos;
    std::vector<double> q_to = q_from;
    for (int i = 0; i < model::kArmDof; ++i)
      q_to[static_cast<std::size_t>(robot_.arm(goal.side).joint_index[i])] = data.q_arm[s][i];
    // On the joint path the target's IK takes along the wrist's path (the joint-space
    // interpolation to the end pose is only a lower bound).
    model::ArmData from_fk;
    model::forwardKinematics(robot_.arm(goal.side), q_from_arm, from_fk);
    ArmMove move;
    move.side = goal.side;
    move.q_from = q_from_arm;
    move.p_from_W = from_fk.X_WT.translation();
    move.R_from_W = Eigen::Quaterniond(from_fk.X_WT.linear()).normalized();
    move.p_to_W = target;
    move.R_to_W = held.R_WH;
    move.w_orientation_H = w;
    const model::Side other =
        goal.side == model::Side::kLeft ? model::Side::kRight : model::Side::kLeft;
    duration =
        std::max(duration, forward_.trackedArmDuration(move, armJoints(robot_, other, rest_q_),
                                                       forward_.movementDuration(q_from, q_to)));
  }
  if (goals.empty()) duration = std::max(duration, config_.forward.min_preparation_s);
  return std::max(duration, 0.1);
}

double UtterancePlanner::retractionDuration(const GestureForm& form) const {
  double duration = 0.0;
  for (const ArmGoal& goal : armGoals(form)) {
    model::ArmData ad;
    model::forwardKinematics(robot_.arm(goal.side), armJoints(robot_, goal.side, rest_q_), ad);
    const double d = (goal.p_end_W - ad.X_WT.translation()).norm();
    duration = std::max(duration, std::max(motor::amplitudeDuration(d), 0.3));
    if (config_.use_forward_model && motor_->options().joint_space_moves) {
      // The joint-space retraction from where the arm settles at the stroke's end (the end's
      // orientation approximated by the start's), reached as the motor planner reaches it: from
      // where it settles on the stroke's start (from rest), not by a settle of the end pose from
      // rest, which on a redundant arm can be another branch with another distance to rest.
      const model::ArmJoints q_rest = motor_->restJoints(goal.side);
      const model::ArmJoints q_start = motor_->settledJoints(goal.side, q_rest, goal.p_start_W,
                                                             goal.R_start_W, goal.w_orientation_H);
      const model::ArmJoints q_end = motor_->settledJoints(goal.side, q_start, goal.p_end_W,
                                                           goal.R_start_W, goal.w_orientation_H);
      duration = std::max(
          duration, forward_.jointMoveDuration(goal.side, q_end, q_rest, model::ArmJoints::Zero()));
    }
  }
  return std::max(duration, 0.3);
}

double UtterancePlanner::fastestStrokeDuration(const GestureForm& form) const {
  if (!config_.use_forward_model || form.spec.keyframes || !(form.stroke_duration_s > 0.0))
    return -1.0;
  bool moves = false;
  for (const motor::ArmMovement& a : form.spec.arms) moves |= !a.segments.empty();
  if (!moves) return -1.0;
  // The stroke alone, prepared from rest well before it (its path does not depend on when).
  constexpr double kStrokeStart_s = 10.0;
  motor::MotorRequest r;
  r.gestures.push_back(form.spec);
  motor::PhaseTimes& tm = r.gestures.back().timing;
  tm = motor::PhaseTimes{};
  tm.stroke_start_s = kStrokeStart_s;
  tm.retract = false;
  motor::MotorPlan plan;
  try {
    plan = motor_->plan(r, false);
  } catch (const coverbal::motor::MotorError&) {
    return -1.0;  // plan() reports it with the gesture's name
  }
  const double T = form.stroke_duration_s;
  // Half the forward model's path samples: a stroke is shorter than a preparation, and at 30
  // intervals the stencil (ForwardModel::pathSpeedMargin) is still a sample wide; each sample is
  // an IK solve (~65 µs), on the planning path.
  const int n = std::max(8, config_.forward.path_samples / 2);
  double k = std::numeric_limits<double>::infinity();
  for (model::Side side : {model::Side::kLeft, model::Side::kRight}) {
    std::vector<Eigen::Vector3d> p_W;
    std::vector<Eigen::Quaterniond> R_W;
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    motor::PlanSample ps;
    for (int i = 0; i <= n; ++i) {
      plan.evaluate(kStrokeStart_s + T * i / n, ps, false);
      const motor::ArmSample& a = ps.arm[static_cast<std::size_t>(model::index(side))];
      if (!a.active) break;
      p_W.push_back(a.p_WH);
      R_W.push_back(a.R_WH);
      w = a.w_orientation_H;
    }
    if (p_W.size() != static_cast<std::size_t>(n) + 1) continue;  // this arm has no stroke
    const model::ArmJoints q_start =
        motor_->settledJoints(side, motor_->restJoints(side), p_W.front(), R_W.front(), w);
    const model::Side other = side == model::Side::kLeft ? model::Side::kRight : model::Side::kLeft;
    k = std::min(k, forward_.pathSpeedMargin(side, p_W, R_W, w, q_start, motor_->restJoints(other),
                                             T, forward_.config().fast_limit_fraction));
  }
  if (!(k > 1.0)) return -1.0;
  return std::isfinite(k) ? T / k : -1.0;
}

void UtterancePlanner::placeNearerPostures(std::vector<ChunkTimingInput>& timing_in,
                                           const std::vector<GestureForm*>& forms,
                                           const TimingConfig& tc, TimingPlan& timing,
                                           std::vector<char>& nearer,
                                           std::vector<Adaptation>& nearer_adaptations) const {
  // The last resort before a stroke follows its word (the pause bound reached, nothing else left
  // to give): a nearer posture. The stroke moves towards where its preparation starts, by the
  // fraction of the way that the time there is can cover: a joint move's duration grows as the
  // square root of its amplitude where acceleration bounds it and linearly where speed does, so
  // alpha = (available / needed)^2 always fits. Below kMinNearerFraction of the way the gesture
  // would no longer be recognisably itself: it keeps that much and is late by the rest.
  // Single-arm movements and postures only (a two-handed gesture's symmetry, a keyframe
  // animation's timing are the form itself).
  if (!config_.use_forward_model) return;
  constexpr double kMinNearerFraction = 0.25;
  nearer.resize(forms.size(), 0);
  for (int pass = 0; pass < 4; ++pass) {
    bool changed = false;
    for (const Adaptation& a : timing.adaptations) {
      const auto c = static_cast<std::size_t>(a.chunk);
      if (a.kind != AdaptationKind::kLateStroke || nearer[c] || !timing_in[c].gesture || !forms[c])
        continue;
      GestureForm& form = *forms[c];
      if (form.spec.keyframes || form.spec.symmetry || form.spec.arms.size() != 1) continue;
      const GesturePhases& ph = *timing.chunks[c].gesture;
      const double used_s = ph.stroke_start_s - ph.preparation_start_s;
      const double available_s = used_s - a.amount_s;
      if (!(used_s > 0.0) || !(available_s > 0.0)) continue;
      const double alpha =
          std::max(kMinNearerFraction, (available_s / used_s) * (available_s / used_s));
      const motor::ArmMovement& arm = form.spec.arms.front();
      const int s = model::index(arm.side);
      if (!form.p_start_W[static_cast<std::size_t>(s)]) continue;
      // Where the preparation starts: the previous gesture's last pose on this arm, else rest.
      Eigen::Vector3d p_from_W;
      {
        model::ArmData ad;
        model::forwardKinematics(robot_.arm(arm.side), armJoints(robot_, arm.side, rest_q_), ad);
        p_from_W = ad.X_WT.translation();
      }
      if (ph.from_previous)
        for (std::size_t k = c; k-- > 0;) {
          if (forms[k] && forms[k]->p_end_W[static_cast<std::size_t>(s)]) {
            p_from_W = *forms[k]->p_end_W[static_cast<std::size_t>(s)];
            break;
          }
        }
      // The nearer stroke must be one the arm can make: its start and every end point of its
      // path reachable and out of self-collision (position only) as far as the stroke asked
      // for was. Else the shift is halved towards the asked stroke, three times at most.
      const Eigen::Vector3d to_start_W = *form.p_start_W[static_cast<std::size_t>(s)] - p_from_W;
      auto worstError = [&](const GestureForm& f) {
        double worst = 0.0;
        for (const Eigen::Vector3d& p_W : strokePoints(f.spec.arms.front())) {
          const motor::FeasibilityResult r = motor_->checker().check(
              arm.side, p_W, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
          if (!r.feasible && !r.position_reachable) worst = std::max(worst, r.position_error_m);
        }
        return worst;
      };
      const double asked_error_m = worstError(form);
      double fraction = alpha;
      bool fits = false;
      for (int tries = 0; tries < 4 && !fits; ++tries) {
        GestureForm shifted = form;
        shiftArm(shifted, s, (fraction - 1.0) * to_start_W);
        fits = worstError(shifted) <= asked_error_m + 1e-3;
        if (!fits) fraction = 0.5 * (fraction + 1.0);
      }
      Eigen::Vector3d offset_W = (fraction - 1.0) * to_start_W;
      const char* along = "of the way";
      if (!(fits && fraction <= alpha) && arm.segments.empty() && config_.use_forward_model &&
          motor_->options().joint_space_moves) {
        // A posture whose straight way there leaves the workspace (a reach across the body
        // passes the shoulder), wholly or beyond the fraction the time covers: the nearer posture
        // at that fraction of the arm's joint path from where it starts to where the IK holds
        // the posture is reachable by construction, and the joint move it asks is that fraction
        // of the whole; the nearer of the two is taken. Its start configuration as the planner
        // reaches it (HeldJoints: the previous gesture's end from its start, from rest). Not for
        // a moving stroke: measured, its shifted path then ends up just out of the onset radius
        // (kitchen instruction 4's drawer pantomimic 11.7 mm) where it came late before.
        const std::vector<ArmGoal> goals = armGoals(form);
        if (!goals.empty()) {
          const ArmGoal& goal = goals.front();
          model::ArmJoints q_from = motor_->restJoints(arm.side);
          if (ph.from_previous)
            for (std::size_t k = c; k-- > 0;) {
              if (!forms[k] || !forms[k]->p_end_W[static_cast<std::size_t>(s)]) continue;
              for (const ArmGoal& prev : armGoals(*forms[k]))
                if (prev.side == arm.side) {
                  q_from = motor_->settledJoints(arm.side, q_from, prev.p_start_W, prev.R_start_W,
                                                 prev.w_orientation_H);
                  q_from = motor_->settledJoints(arm.side, q_from, prev.p_end_W, prev.R_start_W,
                                                 prev.w_orientation_H);
                }
              break;
            }
          const model::ArmJoints q_goal = motor_->settledJoints(
              arm.side, q_from, goal.p_start_W, goal.R_start_W, goal.w_orientation_H);
          const double straight = fits ? fraction : 1.0;
          double f = alpha;
          for (int tries = 0; tries < 4 && f < straight; ++tries) {
            model::ArmData ad;
            model::forwardKinematics(robot_.arm(arm.side), q_from + f * (q_goal - q_from), ad);
            const Eigen::Vector3d offset = ad.X_WT.translation() - goal.p_start_W;
            GestureForm shifted = form;
            shiftArm(shifted, s, offset);
            if (worstError(shifted) <= asked_error_m + 1e-3) {
              fits = true;
              fraction = f;
              offset_W = offset;
              along = "of its joint path";
              break;
            }
            f = 0.5 * (f + 1.0);
          }
        }
      }
      if (!fits) continue;  // no nearer stroke the arm can make: it stays late
      const double alpha_used = fraction;
      shiftArm(form, s, offset_W);
      GestureTimingInput& g = *timing_in[c].gesture;
      const double scale = std::sqrt(alpha_used);
      for (double* d : {&g.preparation_from_rest_s, &g.preparation_from_previous_s,
                        &g.fast_preparation_from_rest_s, &g.fast_preparation_from_previous_s})
        if (*d > 0.0) *d = std::max(config_.forward.min_preparation_s, *d * scale);
      char why[200];
      std::snprintf(why, sizeof why,
                    "stroke moved %.0f%% %s nearer to where its preparation starts "
                    "(%.0f mm) so it meets its word",
                    100.0 * (1.0 - alpha_used), along, 1000.0 * offset_W.norm());
      nearer_adaptations.push_back(
          {static_cast<int>(c), AdaptationKind::kNearerPosture, used_s * (1.0 - scale), why});
      nearer[c] = 1;
      changed = true;
    }
    if (!changed) break;
    timing = planTiming(timing_in, tc);
  }
  timing.adaptations.insert(timing.adaptations.end(), nearer_adaptations.begin(),
                            nearer_adaptations.end());
}

PlannedUtterance UtterancePlanner::plan(const murml::Utterance& u,
                                        speech::Utterance synthesized) const {
  return plan(u, std::move(synthesized), {});
}

PlannedUtterance UtterancePlanner::plan(const murml::Utterance& u, speech::Utterance synthesized,
                                        const std::vector<double>& phrase_pauses_s) const {
  // Every error names the file position it comes from: the timing's own checks (chunk_timing's
  // std::invalid_argument, "chunk 3: …") know only chunk indices.
  try {
    return planAt(u, std::move(synthesized), phrase_pauses_s);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(at(u.where) + ": error: the utterance cannot be timed: " + e.what());
  }
}

PlannedUtterance UtterancePlanner::planAt(const murml::Utterance& u, speech::Utterance synthesized,
                                          const std::vector<double>& phrase_pauses_s) const {
  PlannedUtterance out;
  motor_->clearSettledCache();  // each utterance is planned from scratch (and timed so)
  out.speech = std::move(synthesized);
  const speech::Utterance& sp = out.speech;
  const double rate = sp.sample_rate_hz > 0 ? sp.sample_rate_hz : 22050.0;
  auto seconds = [&](std::int64_t sample) { return static_cast<double>(sample) / rate; };
  // The speech's length is known only now (the words are bounded by the parser, but not how
  // slowly they are spoken): the utterance's bound (murml/limits.hpp) applies to it too.
  if (sp.durationMs() > 1000.0 * murml::limits::kMaxUtterance_s)
    throw std::runtime_error(at(u.where) + ": error: the speech lasts " +
                             fmtS(sp.durationMs() / 1000.0) + "; an utterance lasts at most " +
                             fmtS(murml::limits::kMaxUtterance_s) + " (10 minutes)");

  // 1. Gesture forms and their affiliates on the TTS timeline.
  struct Pending {
    const murml::Gesture* g;
    GestureForm form;
    double onset_s, end_s;
    OnsetGoal goal;
  };
  std::vector<Pending> pending;
  // A stroke given its end by the author (ACE's <timing>, BML's strokeEnd) spans onset to end: a
  // moving stroke takes that duration instead of the amplitude law's (the stroke fit below may
  // still lengthen it, and says so); a posture is held to the end; keyframes keep their times.
  auto spanStroke = [](Pending& p) {
    if (p.form.stroke_duration_s > 0.0 && !p.form.spec.keyframes && p.end_s > p.onset_s)
      p.form.stroke_duration_s = p.end_s - p.onset_s;
  };
  for (const murml::Gesture& g : u.gestures) {
    Pending p{&g, mapGesture(g, task_space_, robot_, motor_->skeleton()), 0.0, 0.0,
              OnsetGoal::kAffiliate};
    if (p.form.spec.arms.empty() && !p.form.spec.keyframes && !p.form.spec.gaze) {
      out.warnings.insert(out.warnings.end(), p.form.warnings.begin(), p.form.warnings.end());
      continue;
    }
    if (g.affiliate) {
      const speech::Marker* on = sp.findMarker(g.affiliate->onset);
      const speech::Marker* en =
          sp.findMarker(g.affiliate->end.empty() ? g.affiliate->onset : g.affiliate->end);
      if (!on || !en)
        throw std::runtime_error(
            at(g.where) + ": error: gesture '" + g.id + "': affiliate names time id '" +
            (!on ? g.affiliate->onset : g.affiliate->end) + "', which the speech lacks");
      p.onset_s = seconds(on->sample);
      p.end_s = std::max(p.onset_s, seconds(en->sample));
    } else if (!g.bml_sync.empty()) {
      // BML sync references: resolved below (onset, end and goal), once every behaviour they
      // may name is known.
    } else if (g.timing) {
      // ACE's absolute <timing onset end> (s from the utterance's start): the stroke spans it.
      p.goal = OnsetGoal::kTiming;
      p.onset_s = g.timing->onset_s;
      p.end_s = std::max(g.timing->onset_s, g.timing->end_s);
      spanStroke(p);
    } else {
      p.goal = OnsetGoal::kNone;
      p.onset_s = 0.0;
      p.end_s = p.form.stroke_duration_s;
      p.form.warnings.push_back(at(g.where) + ": warning: gesture '" + g.id +
                                "' has neither an affiliate nor timing; its stroke starts as soon "
                                "as its preparation allows");
    }
    out.warnings.insert(out.warnings.end(), p.form.warnings.begin(), p.form.warnings.end());
    pending.push_back(std::move(p));
  }
  // BML: every behaviour's sync references (BML 1.0 core) drive its timing: to a speech's <sync>
  // points and its start and end, to absolute seconds, and to other behaviours' sync points
  // (resolved in dependency order). The scheduler times a stroke by its onset: strokeStart (or
  // stroke, or ready) is the onset; strokeEnd (else relax, else end) where it ends — a moving
  // stroke then spans the two, as ACE's <timing> does; start alone puts the onset one predicted
  // preparation after it; an end alone, one stroke before it.
  {
    std::map<std::string, std::pair<std::size_t, std::size_t>> speech_words;  // first, count
    std::size_t w0 = 0;
    for (const murml::Speech& s : u.speech) {
      speech_words[s.id] = {w0, s.words.size()};
      w0 += s.words.size();
    }
    struct Known {
      double start_s, onset_s, end_s;
    };
    std::map<std::string, Known> known;  // behaviours resolved so far
    auto resolve = [&](const murml::TimeRef& r, bool& to_speech) -> std::optional<double> {
      if (r.seconds) return *r.seconds + r.offset_s;
      const std::size_t colon = r.id.find(':');
      const std::string who = r.id.substr(0, colon), point = r.id.substr(colon + 1);
      if (const auto sw = speech_words.find(who); sw != speech_words.end()) {
        to_speech = true;
        const auto [first, count] = sw->second;
        if ((point == "start" || point == "end") && count > 0 && first + count <= sp.words.size())
          return seconds(point == "start" ? sp.words[first].time.begin_sample
                                          : sp.words[first + count - 1].time.end_sample) +
                 r.offset_s;
        if (const speech::Marker* m = sp.findMarker(point)) return seconds(m->sample) + r.offset_s;
        throw std::runtime_error("speech '" + who + "' has no sync point '" + point + "'");
      }
      const auto k = known.find(who);
      if (k == known.end()) return std::nullopt;  // not resolved yet
      const double t = point == "start" ? k->second.start_s
                       : (point == "strokeStart" || point == "stroke" || point == "ready")
                           ? k->second.onset_s
                           : k->second.end_s;
      return t + r.offset_s;
    };
    std::vector<char> done(pending.size(), 0);
    for (bool progress = true; progress;) {
      progress = false;
      for (std::size_t i = 0; i < pending.size(); ++i) {
        Pending& p = pending[i];
        const auto& sync = p.g->bml_sync;
        if (done[i] || sync.empty() || p.g->affiliate || p.g->timing) continue;
        std::map<std::string, double> at_s;
        bool to_speech = false, all = true;
        for (const auto& [point, ref] : sync) {
          std::optional<double> t;
          try {
            t = resolve(ref, to_speech);
          } catch (const std::exception& e) {
            throw std::runtime_error(at(p.g->where) + ": error: behaviour '" + p.g->id +
                                     "': " + point + "=\"" + ref.id + "\": " + e.what());
          }
          if (!t)
            all = false;
          else
            at_s[point] = std::max(0.0, *t);
        }
        if (!all) continue;
        auto first = [&](std::initializer_list<const char*> names) -> std::optional<double> {
          for (const char* n : names)
            if (const auto it = at_s.find(n); it != at_s.end()) return it->second;
          return std::nullopt;
        };
        const auto onset = first({"strokeStart", "stroke", "ready"});
        const auto end = first({"strokeEnd", "relax", "end"});
        const auto start = first({"start"});
        const double stroke_s = p.form.stroke_duration_s;
        if (onset)
          p.onset_s = *onset;
        else if (start)
          p.onset_s = *start + preparationDuration(p.form, false, nullptr);
        else
          p.onset_s = std::max(0.0, *end - stroke_s);
        p.end_s = std::max(p.onset_s, end.value_or(p.onset_s + stroke_s));
        if (end) spanStroke(p);
        p.goal = to_speech ? OnsetGoal::kAffiliate : OnsetGoal::kTiming;
        known[p.g->id] = {start.value_or(p.onset_s), p.onset_s, p.end_s};
        done[i] = 1;
        progress = true;
      }
    }
    for (std::size_t i = 0; i < pending.size(); ++i)
      if (!done[i] && !pending[i].g->bml_sync.empty() && !pending[i].g->affiliate &&
          !pending[i].g->timing)
        throw std::runtime_error(at(pending[i].g->where) + ": error: behaviour '" +
                                 pending[i].g->id +
                                 "': its sync references name behaviours that wait for it (a "
                                 "cycle) or that are not performed");
  }
  std::stable_sort(pending.begin(), pending.end(),
                   [](const Pending& a, const Pending& b) { return a.onset_s < b.onset_s; });
  // Strokes the body can follow (stroke_fit.hpp): each moving stroke time-scaled, else reduced
  // about its centre, where the target's commands would fall behind its path — before anything
  // is timed around it.
  // fits_within[i]: the fit that stays within the affiliate, for where the longer one would make
  // the next gesture on its arm late (below, after the first timing); unfitted[i]: the form
  // before, to fit again from.
  std::vector<StrokeFit> fits(pending.size()), fits_within(pending.size());
  std::vector<std::optional<GestureForm>> unfitted(pending.size());
  if (config_.fit_strokes) {
    StrokeFitConfig fc;
    fc.bound_m = config_.onset_radius_m > 0.0 ? config_.onset_radius_m : fc.bound_m;
    fc.control_period_s = 1.0 / hardware_.control_rate_hz;
    std::vector<std::function<void()>> jobs;
    for (std::size_t i = 0; i < pending.size(); ++i)
      jobs.emplace_back([this, &fits, &fits_within, &pending, i, fc] {
        fits[i] = fitStroke(*motor_, pending[i].form, fc, pending[i].end_s - pending[i].onset_s,
                            &fits_within[i]);
      });
    runner_.run(jobs);
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (fits[i].changed()) unfitted[i] = pending[i].form;
      applyStrokeFit(fits[i], pending[i].form);
      const StrokeFit& f = fits[i];
      if (f.checked && !f.withinBound(fc))
        out.warnings.push_back(
            "gesture '" + pending[i].form.spec.id + "': the target's commands would leave its " +
            "stroke's path by " + fmtMm(f.fitted_error_m) + " RMS (bound " + fmtMm(fc.bound_m) +
            ")" +
            (pending[i].form.spec.keyframes
                 ? ": a keyframe animation keeps its keys' times, and at half its size it still "
                   "asks more of the joints than they can give"
                 : std::string(f.changed() ? " even slowed and reduced" : "") +
                       ": its IK cannot follow the path here (a joint bound, the self-collision "
                       "clearance or an orientation the arm trades), not its speed"));
    }
  }

  // 2. Chunks: by chunk-border markers, else by the TTS's intonation phrases; a chunk holding a
  // second gesture is split at that gesture's affiliate (no pause possible there).
  std::vector<std::size_t> starts;  // first word of each chunk
  bool borders = false;
  for (const auto& m : sp.markers) borders |= m.chunkborder;
  if (!sp.words.empty()) {
    starts.push_back(0);
    if (borders) {
      for (const auto& m : sp.markers) {
        if (!m.chunkborder) continue;
        for (std::size_t w = 0; w < sp.words.size(); ++w)
          if (sp.words[w].time.begin_sample >= m.sample) {
            if (w > starts.back()) starts.push_back(w);
            break;
          }
      }
    } else {
      for (std::size_t ph = 1; ph < sp.phrases.size(); ++ph)
        starts.push_back(sp.phrases[ph].first_word);
    }
  }
  std::vector<Chunk> chunks;
  for (std::size_t c = 0; c < starts.size(); ++c) {
    Chunk ch;
    ch.first_word = starts[c];
    ch.word_count = (c + 1 < starts.size() ? starts[c + 1] : sp.words.size()) - starts[c];
    ch.first_phrase = sp.words[ch.first_word].phrase;
    chunks.push_back(ch);
  }
  auto chunkStart = [&](const Chunk& c) {
    return seconds(sp.words[c.first_word].time.begin_sample);
  };
  auto chunkEnd = [&](const Chunk& c) {
    return seconds(sp.words[c.first_word + c.word_count - 1].time.end_sample);
  };
  // Assign gestures; split where a chunk would hold two.
  std::vector<ChunkTimingInput> timing_in;
  std::vector<Chunk> final_chunks;
  std::size_t gi = 0;
  for (std::size_t c = 0; c < chunks.size(); ++c) {
    Chunk base = chunks[c];
    const double base_end = c + 1 < chunks.size() ? chunkStart(chunks[c + 1]) : 1e300;
    bool first = true;
    while (gi < pending.size() && pending[gi].onset_s < base_end) {
      Chunk ch = base;
      if (!first) {
        // Split at the word where this gesture's affiliate begins.
        std::size_t w = base.first_word;
        while (w + 1 < base.first_word + base.word_count &&
               sp.words[w].time.end_sample <= static_cast<std::int64_t>(pending[gi].onset_s * rate))
          ++w;
        Chunk& prev = final_chunks.back();
        if (w <= prev.first_word) w = prev.first_word + 1;
        if (w >= prev.first_word + prev.word_count) {
          // No word left to split at (two gestures on one word, or an affiliate after the
          // last word): the gesture gets a chunk without speech of its own right after the
          // previous one (as a gesture beyond the audio does), so chunks stay in order.
          ch.first_word = prev.first_word + prev.word_count;
          ch.word_count = 0;
        } else {
          ch.first_word = w;
          ch.word_count = prev.first_word + prev.word_count - w;
          prev.word_count = w - prev.first_word;
        }
        ch.starts_phrase = false;
      }
      ch.gesture = static_cast<int>(gi);
      final_chunks.push_back(ch);
      ++gi;
      first = false;
    }
    if (first) final_chunks.push_back(base);
  }
  // Gestures without speech (absolute timing beyond the audio, or no speech at all): own chunks.
  for (; gi < pending.size(); ++gi) {
    Chunk ch;
    ch.gesture = static_cast<int>(gi);
    ch.starts_phrase = false;
    ch.word_count = 0;
    final_chunks.push_back(ch);
  }
  // A preparation at the forward model's fast limits (ForwardModelConfig::fast_limit_fraction);
  // none without the forward model (nothing is known of the robot's limits then).
  auto fastPreparation = [this](double nominal_s) {
    if (!config_.use_forward_model) return -1.0;
    const ForwardModelConfig& f = forward_.config();
    return std::max(f.min_preparation_s,
                    nominal_s * std::sqrt(f.limit_fraction / f.fast_limit_fraction));
  };
  // 3. Timing inputs from the forward model.
  const GestureForm* previous_on[3] = {nullptr, nullptr, nullptr};
  std::vector<std::function<void()>> estimates;
  timing_in.reserve(final_chunks.size());  // the jobs refer to its entries
  for (const Chunk& ch : final_chunks) {
    ChunkTimingInput in;
    if (ch.word_count > 0) {
      in.speech_start_s = chunkStart(ch);
      in.speech_end_s = chunkEnd(ch);
    } else {
      const Pending& p = pending[static_cast<std::size_t>(ch.gesture)];
      const double last = timing_in.empty() ? 0.0 : timing_in.back().speech_end_s;
      in.speech_start_s = std::max(last, p.onset_s);
      in.speech_end_s = in.speech_start_s;
    }
    // Without any speech the first gesture's timing may wait as the first word would (the
    // whole utterance starts later, every author's time kept relative to the others).
    in.pause_allowed =
        (ch.starts_phrase && ch.word_count > 0) || (sp.words.empty() && timing_in.empty());
    if (in.pause_allowed && ch.first_phrase < phrase_pauses_s.size())
      in.min_pause_s = phrase_pauses_s[ch.first_phrase];
    if (ch.gesture >= 0) {
      const Pending& p = pending[static_cast<std::size_t>(ch.gesture)];
      GestureTimingInput g;
      g.effectors = p.form.effectors;
      g.affiliate_onset_s = std::max(p.onset_s, in.speech_start_s);
      g.affiliate_end_s = std::max(p.end_s, g.affiliate_onset_s);
      g.stroke_duration_s = p.form.stroke_duration_s;
      // The previous gesture on one of its arms (the chain planTiming makes: the head alone is
      // handed over, it does not chain two gestures).
      const GestureForm* prev = nullptr;
      for (int b = 0; b < 2; ++b)
        if ((p.form.effectors & (1u << b)) && previous_on[b]) prev = previous_on[b];
      // The durations are estimated below, all gestures' at once (independent jobs).
      const std::size_t at = timing_in.size();
      estimates.emplace_back([this, &timing_in, at, form = &p.form, prev, fastPreparation] {
        GestureTimingInput& gi = *timing_in[at].gesture;
        gi.preparation_from_rest_s = preparationDuration(*form, false, nullptr);
        gi.fast_preparation_from_rest_s = fastPreparation(gi.preparation_from_rest_s);
        if (!prev) {
          gi.preparation_from_previous_s = gi.preparation_from_rest_s;
          gi.fast_preparation_from_previous_s = gi.fast_preparation_from_rest_s;
        }
        motor_->prefetchFromRest(form->spec);  // the plan's answers, off its critical path
      });
      if (prev)
        estimates.emplace_back([this, &timing_in, at, form = &p.form, prev, fastPreparation] {
          GestureTimingInput& gi = *timing_in[at].gesture;
          gi.preparation_from_previous_s = preparationDuration(*form, true, prev);
          gi.fast_preparation_from_previous_s = fastPreparation(gi.preparation_from_previous_s);
        });
      estimates.emplace_back([this, &timing_in, at, form = &p.form] {
        timing_in[at].gesture->retraction_s = retractionDuration(*form);
      });
      in.gesture = g;
      for (int b = 0; b < 3; ++b)
        if (p.form.effectors & (1u << b)) previous_on[b] = &p.form;
    }
    timing_in.push_back(in);
  }
  runner_.run(estimates);
  TimingConfig tc;
  tc.stroke_lead_s = config_.stroke_lead_s;
  tc.command_lead_s = config_.use_forward_model ? forward_.config().servo_lag_s : 0.0;
  tc.allow_early_start = config_.allow_early_start;
  tc.max_pause_after_first_word_s = config_.max_speech_pause_s;
  std::vector<char> nearer;
  std::vector<Adaptation> nearer_adaptations;
  auto timeChunks = [&] {
    out.timing = planTiming(timing_in, tc);
    {
      // Where the previous stroke on a gesture's arm outlasts its affiliate and the gesture still
      // comes late (the pause bound reached), that stroke may be sped up towards its affiliate's
      // end (planTiming): how far the joints allow is asked only then (a motor plan and an IK
      // pass along the stroke each), and the timing planned again with it.
      std::vector<std::function<void()>> strokes;
      for (const Adaptation& late : out.timing.adaptations) {
        if (late.kind != AdaptationKind::kLateStroke) continue;
        const auto k = static_cast<std::size_t>(late.chunk);
        if (!out.timing.chunks[k].gesture || !out.timing.chunks[k].gesture->from_previous) continue;
        const unsigned arms = timing_in[k].gesture->effectors & (kLeftArm | kRightArm);
        for (std::size_t c = k; c-- > 0;) {
          if (final_chunks[c].gesture < 0 || !(timing_in[c].gesture->effectors & arms)) continue;
          const GestureForm* form =
              &pending[static_cast<std::size_t>(final_chunks[c].gesture)].form;
          const GestureTimingInput& g = *timing_in[c].gesture;
          if (form->stroke_duration_s > g.affiliate_end_s - g.affiliate_onset_s &&
              g.fastest_stroke_s < 0.0)
            strokes.emplace_back([this, &timing_in, c, form] {
              timing_in[c].gesture->fastest_stroke_s = fastestStrokeDuration(*form);
            });
          break;  // the gesture just before on that arm
        }
      }
      if (!strokes.empty()) {
        runner_.run(strokes);
        out.timing = planTiming(timing_in, tc);
      }
    }
    {
      std::vector<GestureForm*> forms(final_chunks.size(), nullptr);
      for (std::size_t c = 0; c < final_chunks.size(); ++c)
        if (final_chunks[c].gesture >= 0)
          forms[c] = &pending[static_cast<std::size_t>(final_chunks[c].gesture)].form;
      placeNearerPostures(timing_in, forms, tc, out.timing, nearer, nearer_adaptations);
    }
    // The strokes fitted to the body (stroke_fit.hpp), and where their end now lies against
    // the affiliate's.
    for (std::size_t c = 0; c < final_chunks.size(); ++c) {
      if (final_chunks[c].gesture < 0 || !out.timing.chunks[c].gesture) continue;
      const StrokeFit& f = fits[static_cast<std::size_t>(final_chunks[c].gesture)];
      if (!f.changed()) continue;
      const GesturePhases& ph = *out.timing.chunks[c].gesture;
      const double past = ph.stroke_end_s - ph.affiliate_end_s;
      const char* goal =
          pending[static_cast<std::size_t>(final_chunks[c].gesture)].goal == OnsetGoal::kTiming
              ? "its <timing> end"
              : "its affiliate";
      const std::string errors = "the target's commands predicted " + fmtMm(f.error_m) +
                                 " RMS off its path, " + fmtMm(f.fitted_error_m) + " now";
      if (f.duration_s > f.natural_s + 1e-9)
        out.timing.adaptations.push_back(
            {static_cast<int>(c), AdaptationKind::kSlowerStroke, f.duration_s - f.natural_s,
             "stroke time-scaled from " + fmtS(f.natural_s) + " to " + fmtS(f.duration_s) +
                 " for the joints' speed and acceleration limits (" + errors + "); " +
                 (past > 1e-6 ? "it now ends " + fmtS(past) + " after " + goal + ", at " +
                                    fmtS(ph.stroke_end_s)
                              : std::string("it still ends within ") + goal + ", at " +
                                    fmtS(ph.stroke_end_s))});
      if (f.amplitude < 1.0)
        out.timing.adaptations.push_back(
            {static_cast<int>(c), AdaptationKind::kSmallerStroke, 0.0,
             "stroke path reduced to " +
                 std::to_string(static_cast<int>(std::lround(100.0 * f.amplitude))) +
                 " % about its centre: " +
                 (f.duration_s > f.natural_s + 1e-9
                      ? "slowing it to " + fmtS(f.duration_s) + " was not enough"
                      : "slowing it did not help") +
                 " (" + errors + ")"});
    }
  };
  {
    // A stroke lengthened past its affiliate that makes the next gesture on its arm late: it
    // keeps within its affiliate instead (slower only that far, then smaller), and the chunks
    // are estimated and timed again — kept only where that makes the strokes less late in all
    // (a smaller stroke can start the next preparation from a worse place: two hands brought
    // nearer each other, a wrist nearer a joint bound).
    // Judged on the timing alone (planTiming, before nearer postures, which would move
    // strokes for one choice only).
    auto lateness = [](const TimingPlan& t) {
      double late = 0.0;
      for (const Adaptation& a : t.adaptations)
        if (a.kind == AdaptationKind::kLateStroke) late += a.amount_s;
      return late;
    };
    const TimingPlan first = planTiming(timing_in, tc);
    struct Switched {
      std::size_t chunk, gesture;
      GestureForm form;
      StrokeFit fit;
    };
    std::vector<Switched> switched;
    for (std::size_t c = 0; c < final_chunks.size(); ++c) {
      if (final_chunks[c].gesture < 0) continue;
      const auto i = static_cast<std::size_t>(final_chunks[c].gesture);
      if (!unfitted[i] || fits_within[i].duration_s >= fits[i].duration_s - 1e-9) continue;
      const unsigned arms = timing_in[c].gesture->effectors & (kLeftArm | kRightArm);
      bool next_late = false;
      for (std::size_t d = c + 1; d < final_chunks.size(); ++d) {
        if (final_chunks[d].gesture < 0 || !(timing_in[d].gesture->effectors & arms)) continue;
        for (const Adaptation& a : first.adaptations)
          next_late |= a.kind == AdaptationKind::kLateStroke && a.chunk == static_cast<int>(d);
        break;  // the next gesture on that arm
      }
      if (!next_late) continue;
      switched.push_back({c, i, pending[i].form, fits[i]});
      pending[i].form = *unfitted[i];
      fits[i] = fits_within[i];
      applyStrokeFit(fits[i], pending[i].form);
      timing_in[c].gesture->stroke_duration_s = pending[i].form.stroke_duration_s;
    }
    if (!switched.empty()) {
      runner_.run(estimates);
      if (lateness(planTiming(timing_in, tc)) > lateness(first) - 1e-6) {
        for (Switched& w : switched) {
          pending[w.gesture].form = std::move(w.form);
          fits[w.gesture] = w.fit;
          timing_in[w.chunk].gesture->stroke_duration_s = pending[w.gesture].form.stroke_duration_s;
        }
        runner_.run(estimates);
      }
    }
  }
  timeChunks();

  // 5. The motor request with the planned phase times (command time = executed − lead).
  // The stroke onset is the time the hand is at its stroke start to within the onset radius,
  // for the plan as for the robot: the motor program's stroke begins `arrival[k]` after that
  // (the hand's last stretch into the stroke start; a few ms where the preparation flows into a
  // moving stroke, longer where it comes to rest in a posture), found on the motion itself.
  const double lead = tc.command_lead_s;
  std::vector<std::size_t> gesture_chunks;
  for (std::size_t c = 0; c < final_chunks.size(); ++c)
    if (final_chunks[c].gesture >= 0) gesture_chunks.push_back(c);
  std::vector<double> arrival(gesture_chunks.size(), 0.0);
  auto request = [&]() {
    motor::MotorRequest r;
    for (std::size_t k = 0; k < gesture_chunks.size(); ++k) {
      const std::size_t c = gesture_chunks[k];
      const Pending& p = pending[static_cast<std::size_t>(final_chunks[c].gesture)];
      const GesturePhases& ph = *out.timing.chunks[c].gesture;
      motor::GestureSpec spec = p.form.spec;
      const double d = arrival[k];
      spec.timing.preparation_start_s = ph.preparation_start_s - lead;
      spec.timing.stroke_start_s = ph.stroke_start_s - lead + d;
      // A moving stroke keeps its duration; the hold gives up the arrival time.
      spec.timing.stroke_end_s = std::max(ph.stroke_end_s - lead + d, spec.timing.stroke_start_s);
      spec.timing.hold_s = std::max(0.0, ph.hold_end_s - lead - spec.timing.stroke_end_s);
      spec.timing.retract = ph.retracts;
      // Where the arrival pushes the hold's end past the planned one, the retraction keeps its
      // duration (retractionDuration's, the joints' limits) and ends that much later.
      const double pushed_s =
          std::max(0.0, spec.timing.stroke_end_s + spec.timing.hold_s - (ph.hold_end_s - lead));
      spec.timing.retraction_end_s =
          ph.retracts ? ph.retraction_end_s - lead + pushed_s : motor::kUnset;
      if (ph.retracts &&
          spec.timing.retraction_end_s < spec.timing.stroke_end_s + spec.timing.hold_s)
        spec.timing.retraction_end_s = motor::kUnset;  // the amplitude law's
      if (spec.keyframes)
        for (auto& key : spec.keyframes->frames) key.time_s += spec.timing.stroke_start_s;
      r.gestures.push_back(spec);
    }
    return r;
  };
  // The arm's planned wrist at t (command time); nothing while the arm is inactive. (The plan's
  // feasibility projection is applied once, after these re-plans; it does not move a reachable
  // stroke start.)
  auto wristAt = [](const motor::MotorPlan& m, int side,
                    double t) -> std::optional<Eigen::Vector3d> {
    const motor::MotorControlProgram& arm = m.arm(static_cast<model::Side>(side));
    if (!arm.active(t)) return std::nullopt;
    return arm.point(t, motor::Channel::kPosition, motor::Derivatives::kNone).p;
  };
  // First time (s, command time) after from_s the arm's planned wrist is within radius of p.
  // The wrist moves at most kMaxSpeed_m_s (the speeds a plan reaches), so from a distance d it
  // cannot be inside before (d − radius) / kMaxSpeed_m_s: the scan jumps that far (at least
  // kStep_s, over which the distance changes by less than the radius), then bisects to 10 µs
  // inside the step where it enters.
  auto entry = [&](const motor::MotorPlan& m, int side, const Eigen::Vector3d& p_W, double from_s,
                   double to_s) {
    const double radius = config_.onset_radius_m;
    constexpr double kStep_s = 5e-3;
    const double kMaxSpeed_m_s = radius / kStep_s;
    // Distance of the planned wrist from p at t; infinite while the arm is inactive.
    auto distance = [&](double t) {
      const auto p = wristAt(m, side, t);
      return p ? (*p - p_W).norm() : std::numeric_limits<double>::infinity();
    };
    double before = from_s;
    for (double t = from_s; t < to_s;) {
      const double d = distance(t);
      if (d <= radius) {
        if (t == from_s) return t;
        double lo = before, hi = t;
        while (hi - lo > 1e-5) {
          const double mid = 0.5 * (lo + hi);
          (distance(mid) <= radius ? hi : lo) = mid;
        }
        return hi;
      }
      before = t;
      t += std::isfinite(d) ? std::max(kStep_s, (d - radius) / kMaxSpeed_m_s) : kStep_s;
    }
    return to_s;
  };
  // Where the robot's response model predicts the executed wrist enters the radius around p_W
  // (plan time, s), after from_s, for the arm's planned commands from from_s − kPreroll_s (the
  // response starts at rest there: a servo forgets its past within a few time constants, tens of
  // ms) to to_s. Before the arm's first planned command it holds that command's pose.
  // The response model's input is the wrist the target will command for the plan: its tracking
  // IK, head and joint limiter emulated at the hardware's control period
  // (MotorPlanner::trackedWrists; where they follow the plan, the planned wrist itself), from
  // rest at the plan's start, held where an arm is inactive. `tracked` is refreshed for each
  // motor plan (trackWrists).
  const ServoModel& servo = forward_.config().servo;
  const bool predict = config_.use_forward_model && servo.valid();
  const double control_dt_s = 1.0 / hardware_.control_rate_hz;
  motor::MotorPlanner::TrackedWrists tracked;
  auto trackWrists = [&] {
    if (!predict) return;
    double t_end = out.motion.startTime();
    for (std::size_t k = 0; k < gesture_chunks.size(); ++k)
      t_end = std::max(t_end, out.timing.chunks[gesture_chunks[k]].gesture->stroke_start_s - lead +
                                  arrival[k] + kPredictionWindow_s + servo.dt_s);
    motor_->trackedWrists(out.motion, t_end, control_dt_s, tracked);
  };
  std::vector<Eigen::Vector3d> x_W;
  auto predictedArrival = [&](int side, const Eigen::Vector3d& p_W, double from_s,
                              double to_s) -> std::optional<double> {
    constexpr double kPreroll_s = 0.5;
    const double t0 = from_s - kPreroll_s;
    const auto n = static_cast<std::size_t>(std::ceil((to_s - t0) / servo.dt_s)) + 1;
    x_W.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      x_W[k] = tracked.at(side, t0 + static_cast<double>(k) * servo.dt_s);
    return predictedEntry(servo, x_W, t0, from_s, p_W, config_.onset_radius_m);
  };
  std::vector<double> previous_arrival, previous_error;
  std::vector<char> has_previous;
  // Gesture k's onset − the latest of its arms' (predicted) entries into the onset radius on
  // out.motion (s; > 0: in too early); nothing where no arm arrives.
  auto onsetError = [&](std::size_t k) -> std::optional<double> {
    const GesturePhases& ph = *out.timing.chunks[gesture_chunks[k]].gesture;
    const GestureForm& form =
        pending[static_cast<std::size_t>(final_chunks[gesture_chunks[k]].gesture)].form;
    const double onset_c = ph.stroke_start_s - lead, start_c = onset_c + arrival[k];
    // Where the preparation comes to rest in the stroke's start (a posture, a keyframe
    // animation's first key), the plant's wrist enters the onset radius earlier than the
    // lagged command (ForwardModelConfig::rest_arrival_early_s): the plan enters that much
    // later.
    const bool rests = config_.use_forward_model && arrivesAtRest(form);
    const double entry_target_c = onset_c + (rests ? forward_.config().rest_arrival_early_s : 0.0);
    motor::PlanSample at;
    out.motion.evaluate(start_c, at);
    // A hand already in its stroke start when its preparation begins (the previous gesture
    // ended there: the same posture again) has nothing to arrive: its onset is not moved by
    // where the stroke's program starts, so there is no arrival to place.
    bool all_in = true, any = false;
    for (int side = 0; side < 2; ++side) {
      const unsigned bit = side == 0 ? kLeftArm : kRightArm;
      if (!(form.effectors & bit) || !at.arm[static_cast<std::size_t>(side)].active) continue;
      any = true;
      const auto p0 = wristAt(out.motion, side, ph.preparation_start_s - lead);
      all_in = all_in && p0 &&
               (*p0 - at.arm[static_cast<std::size_t>(side)].p_WH).norm() <= config_.onset_radius_m;
    }
    if (any && all_in) return std::nullopt;
    double error_s = -1e300;  // onset − the latest arm's entry (> 0: in too early)
    if (predict) {
      // The executed onset is the latest arm's predicted entry; it goes on the stroke onset.
      std::optional<double> latest;
      for (int side = 0; side < 2; ++side) {
        const unsigned bit = side == 0 ? kLeftArm : kRightArm;
        if (!(form.effectors & bit) || !at.arm[static_cast<std::size_t>(side)].active) continue;
        const auto e =
            predictedArrival(side, at.arm[static_cast<std::size_t>(side)].p_WH,
                             ph.preparation_start_s - lead, start_c + kPredictionWindow_s);
        if (e && (!latest || *e > *latest)) latest = e;
      }
      if (latest)
        error_s = ph.stroke_start_s -
                  (*latest + (arrivesAtRest(form) ? forward_.config().entry_bias_rest_s
                                                  : forward_.config().entry_bias_moving_s));
    } else {
      for (int side = 0; side < 2; ++side) {
        const unsigned bit = side == 0 ? kLeftArm : kRightArm;
        if (!(form.effectors & bit) || !at.arm[static_cast<std::size_t>(side)].active) continue;
        const double from = ph.preparation_start_s - lead;
        error_s =
            std::max(error_s, entry_target_c - entry(out.motion, side,
                                                     at.arm[static_cast<std::size_t>(side)].p_WH,
                                                     from, start_c + 1e-9));
      }
    }
    if (error_s == -1e300) return std::nullopt;  // no arm: nothing arrives
    return error_s;
  };
  // Secant steps on error(arrival) (the plain step arrival += error assumes a slope of -1; the
  // plan's entry moves by ~0.8 of a change of the arrival, so that converges by ~0.2 a pass).
  // One step for every gesture on out.motion; returns the largest change (s).
  auto stepArrivals = [&] {
    double worst_s = 0.0;
    for (std::size_t k = 0; k < gesture_chunks.size(); ++k) {
      const std::optional<double> error = onsetError(k);
      if (!error) continue;
      const double error_s = *error;
      double step = error_s;
      if (has_previous[k] && std::abs(arrival[k] - previous_arrival[k]) > 1e-9) {
        const double slope = (error_s - previous_error[k]) / (arrival[k] - previous_arrival[k]);
        if (slope < -0.2 && slope > -5.0) step = -error_s / slope;
      }
      previous_arrival[k] = arrival[k];
      previous_error[k] = error_s;
      has_previous[k] = 1;
      // A negative arrival: the arm comes into a moving stroke behind its commands by more than
      // the command lead (the target's IK behind a fast path), so the stroke's program starts
      // before the onset; its preparation keeps at least min_preparation_s (the timing gives it
      // back below).
      const GesturePhases& ph = *out.timing.chunks[gesture_chunks[k]].gesture;
      const double floor_s = std::min(
          0.0, config_.forward.min_preparation_s - (ph.stroke_start_s - ph.preparation_start_s));
      // A hand not in 1 s after its onset is not arriving (the summary's onset check reports
      // it); the search must not chase it along the rest of the plan.
      constexpr double kMaxArrival_s = 1.0;
      const double next = std::clamp(arrival[k] + step, floor_s, kMaxArrival_s);
      worst_s = std::max(worst_s, std::abs(next - arrival[k]));
      arrival[k] = next;
    }
    return worst_s;
  };
  // The re-plans that place the arrival skip the feasibility check; the final plan takes it.
  auto placeArrivals = [&] {
    out.motion = motor_->plan(request(), false);
    trackWrists();
    previous_arrival.assign(gesture_chunks.size(), 0.0);
    previous_error.assign(gesture_chunks.size(), 0.0);
    has_previous.assign(gesture_chunks.size(), 0);
    for (int iteration = 0; iteration < 4 && config_.onset_radius_m > 0.0; ++iteration) {
      if (stepArrivals() < 2.5e-4) break;
      out.motion = motor_->plan(request(), false);
      trackWrists();
    }
  };
  placeArrivals();
  // The timing above took the preparations' durations from the forward model's estimates of
  // the joints' moves. A negative arrival (the arm behind a fast path by more than the command
  // lead) starts the stroke's program that much before the onset, out of its preparation's
  // time: the timing is planned again with each preparation longer by that much (earlier, or
  // what the gesture's adaptations give where it cannot start earlier) and the arrivals placed
  // again, so the program's preparation keeps the duration the joints need.
  // And, with PlannerConfig::hold_arm_through_arrival: the timing assumed no arrival; where a
  // gesture's arm is handed over to the next one before its motor program's stroke has ended (a
  // posture comes to rest in its stroke start a few hundred ms after the onset), that transition
  // would cut the hand's way into the stroke short: the arm is kept busy till then. Arrivals
  // only grow between passes, so the hand-overs it moved stay valid.
  std::vector<double> given_back(gesture_chunks.size(), 0.0);  // s added to each preparation
  for (int pass = 0; pass < 2 && config_.onset_radius_m > 0.0; ++pass) {
    bool changed = false;
    for (std::size_t k = 0; k < gesture_chunks.size(); ++k) {
      const double more = -arrival[k] - given_back[k];
      if (!(more > kArrivalTolerance_s)) continue;
      const std::size_t c = gesture_chunks[k];
      GestureTimingInput& gi = *timing_in[c].gesture;
      for (double* d : {&gi.preparation_from_previous_s, &gi.fast_preparation_from_previous_s,
                        &gi.preparation_from_rest_s, &gi.fast_preparation_from_rest_s})
        if (*d >= 0.0) *d += more;
      given_back[k] += more;
      changed = true;
    }
    for (std::size_t k = 0; k < gesture_chunks.size() && config_.hold_arm_through_arrival; ++k) {
      const std::size_t c = gesture_chunks[k];
      GestureTimingInput& gi = *timing_in[c].gesture;
      if (!(arrival[k] > gi.arrival_s + kArrivalTolerance_s)) continue;
      const GesturePhases& ph = *out.timing.chunks[c].gesture;
      const unsigned arms = gi.effectors & (kLeftArm | kRightArm);
      for (std::size_t n = c + 1; n < final_chunks.size(); ++n) {
        const auto& next = out.timing.chunks[n].gesture;
        if (!next || !(timing_in[n].gesture->effectors & arms)) continue;
        if (next->from_previous &&
            next->preparation_start_s < ph.stroke_end_s + arrival[k] - kArrivalTolerance_s) {
          gi.arrival_s = arrival[k];
          changed = true;
        }
        break;  // the next gesture on its arm
      }
    }
    if (!changed) break;
    timeChunks();
    placeArrivals();
  }

  // A bare gesture of a speechless utterance asks for no onset: the wait for its preparation
  // is where its stroke starts, not an adaptation of anything.
  if (sp.words.empty())
    std::erase_if(out.timing.adaptations, [&](const Adaptation& a) {
      const int g = a.kind == AdaptationKind::kSpeechDelay
                        ? final_chunks[static_cast<std::size_t>(a.chunk)].gesture
                        : -1;
      return g >= 0 && pending[static_cast<std::size_t>(g)].goal == OnsetGoal::kNone;
    });

  // 4. Pauses into the speech, in order (each shifts what follows, as the plan assumed). The
  // audio grows once, not once per pause (each growth copies the whole utterance).
  {
    double total_s = 0.0;
    for (const auto& ct : out.timing.chunks) total_s += std::max(0.0, ct.pause_before_s);
    out.speech.pcm.reserve(out.speech.pcm.size() +
                           static_cast<std::size_t>(std::ceil(total_s * rate)) + 16);
  }
  out.phrase_pauses_s.assign(sp.phrases.size(), 0.0);
  for (std::size_t c = 0; c < final_chunks.size(); ++c) {
    const double pause = out.timing.chunks[c].pause_before_s;
    if (pause <= 0.0) continue;
    if (final_chunks[c].first_phrase < out.phrase_pauses_s.size())
      out.phrase_pauses_s[final_chunks[c].first_phrase] += pause;
    // Without speech (a gesture-only utterance) there is no audio to shift: the pause is the
    // motion's late start alone.
    if (final_chunks[c].word_count > 0)
      speech::insertPauseBeforePhrase(out.speech, final_chunks[c].first_phrase, pause * 1000.0);
  }

  // Frames are sampled beside the feasibility check, from the plan as it stands; where the check
  // moves poses (projections) they are sampled again from the projected plan.
  motor_->checkFeasibility(out.motion, &runner_, [&] {
    out.frames = motor::FrameSampler::sample(out.motion, config_.sampling, out.sampling);
  });
  if (out.motion.projected())
    out.frames = motor::FrameSampler::sample(out.motion, config_.sampling, out.sampling);
  for (std::size_t k = 0; k < gesture_chunks.size(); ++k) {
    const std::size_t c = gesture_chunks[k];
    Pending& p = pending[static_cast<std::size_t>(final_chunks[c].gesture)];
    const GesturePhases& ph = *out.timing.chunks[c].gesture;
    PlannedGesture pg;
    pg.id = p.g->id;
    pg.chunk = static_cast<int>(c);
    pg.form = p.form;
    pg.phases = ph;
    pg.command_lead_s = lead;
    pg.preparation_s = ph.stroke_start_s - ph.preparation_start_s;
    pg.arrival_s = arrival[k];
    pg.arrives_at_rest = arrivesAtRest(p.form);
    pg.onset_goal = p.goal;
    out.gestures.push_back(std::move(pg));
  }
  for (auto& ch : final_chunks)
    if (ch.gesture >= 0) ch.gesture = -1;
  for (std::size_t k = 0; k < out.gestures.size(); ++k)
    final_chunks[static_cast<std::size_t>(out.gestures[k].chunk)].gesture = static_cast<int>(k);
  out.chunks = final_chunks;
  out.warnings.insert(out.warnings.end(), out.motion.report().warnings.begin(),
                      out.motion.report().warnings.end());
  for (const auto& issue : out.motion.report().infeasible)
    out.warnings.push_back("gesture '" + issue.gesture + "': infeasible " +
                           (issue.side == model::Side::kLeft ? "left" : "right") +
                           " wrist poses from " + std::to_string(issue.t_begin_s) + " s to " +
                           std::to_string(issue.t_end_s) + " s (" + issue.reason + ", up to " +
                           std::to_string(issue.worst_position_error_m * 1000.0) +
                           " mm); projected to the nearest reachable pose");

  // 6. Blackboards: chunk n+1 is planned while chunk n executes.
  double previous_start = 0.0;
  for (std::size_t c = 0; c < out.chunks.size(); ++c) {
    const ChunkTiming& t = out.timing.chunks[c];
    Blackboard b(static_cast<int>(c), previous_start);
    b.planned(previous_start);
    b.lurking(previous_start);
    double start = t.speech_start_s - t.pause_before_s;
    double end = t.speech_end_s;
    if (t.gesture) {
      start = std::min(start, t.gesture->preparation_start_s - tc.command_lead_s);
      end = std::max(end, t.gesture->retraction_end_s);
    }
    start = std::max(start, previous_start);
    // As planned (coverbal plan): perform's run-time scheduler logs what happens instead.
    b.activated(start, "planned start");
    const double exec = std::max(
        start, t.gesture ? t.gesture->stroke_start_s - tc.command_lead_s : t.speech_start_s);
    b.executing(exec, t.gesture ? "planned stroke onset (command)" : "planned speech start");
    b.subsiding(std::max(exec, t.speech_end_s));
    b.done(std::max({exec, t.speech_end_s, end}));
    previous_start = start;
    out.end_s = std::max(out.end_s, end);
    out.blackboards.push_back(std::move(b));
  }
  out.end_s = std::max({out.end_s, sp.durationMs() / 1000.0, out.motion.endTime()});
  return out;
}

std::string UtterancePlanner::timelineJson(const PlannedUtterance& p) {
  return timelineJson(p, p.blackboards, {});
}

std::string UtterancePlanner::timelineJson(const PlannedUtterance& p,
                                           const std::vector<Blackboard>& blackboards,
                                           const std::vector<Adaptation>& runtime_adaptations) {
  if (blackboards.size() != p.chunks.size())
    throw std::invalid_argument("timeline: one blackboard per chunk expected");
  std::vector<Adaptation> adaptations = p.timing.adaptations;
  adaptations.insert(adaptations.end(), runtime_adaptations.begin(), runtime_adaptations.end());
  std::ostringstream o;
  o.precision(6);
  o << std::fixed;
  o << "{\n  \"duration_s\": " << p.end_s << ",\n  \"audio_s\": " << p.speech.durationMs() / 1000.0
    << ",\n  \"total_pause_s\": " << p.timing.total_pause_s << ",\n  \"words\": [";
  for (std::size_t i = 0; i < p.speech.words.size(); ++i) {
    const auto& w = p.speech.words[i];
    o << (i ? "," : "") << "\n    {\"text\": " << json::quote(w.text)
      << ", \"start_s\": " << w.time.begin_ms / 1000.0 << ", \"end_s\": " << w.time.end_ms / 1000.0
      << "}";
  }
  o << "\n  ],\n  \"chunks\": [";
  for (std::size_t c = 0; c < p.chunks.size(); ++c) {
    const auto& ch = p.chunks[c];
    const auto& t = p.timing.chunks[c];
    o << (c ? "," : "") << "\n    {\"index\": " << c << ", \"first_word\": " << ch.first_word
      << ", \"word_count\": " << ch.word_count << ", \"speech_start_s\": " << t.speech_start_s
      << ", \"speech_end_s\": " << t.speech_end_s << ", \"pause_before_s\": " << t.pause_before_s
      << ",\n     \"states\": [";
    const auto& log = blackboards[c].log();
    for (std::size_t k = 0; k < log.size(); ++k)
      o << (k ? ", " : "") << "{\"t_s\": " << log[k].time_s << ", \"state\": \""
        << toString(log[k].to) << "\", \"why\": " << json::quote(log[k].why) << "}";
    o << "]";
    if (ch.gesture >= 0) {
      const auto& g = p.gestures[static_cast<std::size_t>(ch.gesture)];
      const auto& ph = g.phases;
      o << ",\n     \"gesture\": {\"id\": " << json::quote(g.id)
        << ", \"deictic\": " << (g.form.deictic ? "true" : "false")
        << ", \"affiliate_onset_s\": " << ph.affiliate_onset_s
        << ", \"affiliate_end_s\": " << ph.affiliate_end_s
        << ", \"preparation_start_s\": " << ph.preparation_start_s
        << ", \"stroke_start_s\": " << ph.stroke_start_s
        << ", \"stroke_end_s\": " << ph.stroke_end_s << ", \"hold_end_s\": " << ph.hold_end_s
        << ", \"retraction_end_s\": " << ph.retraction_end_s
        << ", \"retracts\": " << (ph.retracts ? "true" : "false")
        << ", \"from_previous\": " << (ph.from_previous ? "true" : "false")
        << ", \"command_lead_s\": " << g.command_lead_s << ", \"arrival_s\": " << g.arrival_s
        << ", \"preparation_s\": " << g.preparation_s;
      // A keyframed head's keys (executed time: the commands' time + their lead), rad.
      bool first_key = true;
      for (const motor::HeadKey& k : p.motion.headKeys()) {
        if (k.gesture != g.id) continue;
        o << (first_key ? ",\n      \"head_keys\": [" : ", ")
          << "{\"t_s\": " << k.t_s + g.command_lead_s << ", \"pan_rad\": " << k.q[0]
          << ", \"tilt_rad\": " << k.q[1] << ", \"clamped\": " << (k.clamped ? "true" : "false")
          << "}";
        first_key = false;
      }
      if (!first_key) o << "]";
      o << "}";
    }
    o << "}";
  }
  o << "\n  ],\n  \"adaptations\": [";
  for (std::size_t k = 0; k < adaptations.size(); ++k) {
    const auto& a = adaptations[k];
    o << (k ? "," : "") << "\n    {\"chunk\": " << a.chunk << ", \"kind\": \"" << toString(a.kind)
      << "\", \"amount_s\": " << a.amount_s << ", \"reason\": " << json::quote(a.reason) << "}";
  }
  o << "\n  ],\n  \"sampling\": {\"strategy\": " << static_cast<int>(p.sampling.strategy)
    << ", \"frames\": " << p.sampling.samples
    << ", \"worst_position_m\": " << p.sampling.worst.position_m
    << ", \"worst_orientation_rad\": " << p.sampling.worst.orientation_rad
    << ", \"within_tolerance\": " << (p.sampling.within_tolerance ? "true" : "false")
    << "},\n  \"warnings\": [";
  for (std::size_t k = 0; k < p.warnings.size(); ++k)
    o << (k ? ", " : "") << "\n    " << json::quote(p.warnings[k]);
  o << "\n  ]\n}\n";
  return o.str();
}

}  // namespace coverbal::scheduler
