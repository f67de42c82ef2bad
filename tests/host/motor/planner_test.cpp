// Planned gestures: shapes of straight, curved and symmetrical strokes, velocity continuity,
// phases, handover between gestures, feasibility.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "host/motor/motor_error.hpp"
#include "host/motor/symmetry.hpp"
#include "tests/host/motor/motor_fixture.hpp"

namespace coverbal::motor {
namespace {

using test::curveTo;
using test::linearTo;
using test::rightGesture;
using test::robot;

const model::Side R = model::Side::kRight;
const model::Side L = model::Side::kLeft;

double strokeEnd(const MotorPlan& plan, model::Side s) {
  double t = 0.0;
  for (const auto& l : plan.arm(s).programs(Channel::kPosition)) {
    if (l.phase == Phase::kStroke) t = l.end();
  }
  return t;
}

TEST(MotorPlanner, RestIsTheForwardKinematicsOfTheHardwareRestPose) {
  const RestState& r = robot().planner.rest(R);
  // Arm slightly abducted, elbow slightly bent: below and outside the shoulder, within reach.
  const Eigen::Vector3d p_WS = robot().model.arm(R).X_PJ[0].translation();
  EXPECT_LT(r.p.z(), p_WS.z() - 0.4);
  EXPECT_LT(r.p.y(), p_WS.y());
  EXPECT_LT((r.p - p_WS).norm(), robot().model.armReach(R));
  EXPECT_EQ(r.hand, frames::HandShape::kOpen);  // 0.3 rad grip is nearest the open preset
}

TEST(MotorPlanner, StraightStrokeHasItsEndpointsItsLineAndABellShapedSpeed) {
  const Eigen::Vector3d a(0.30, -0.25, 0.30), b(0.35, -0.05, 0.40);
  const MotorPlan plan = robot().planner.plan({{rightGesture(a, {linearTo(b)})}});
  const MotorControlProgram& m = plan.arm(R);
  const double t0 = 1.0, t1 = strokeEnd(plan, R);
  EXPECT_NEAR(t1 - t0, amplitudeDuration((b - a).norm()), 1e-12);
  EXPECT_LT((m.point(t0).p - a).norm(), 1e-12);
  EXPECT_LT((m.point(t1).p - b).norm(), 1e-12);
  const Eigen::Vector3d u = (b - a).normalized();
  // The preparation flows into the stroke: it starts at its mean speed along the line
  // (PlannerOptions::stroke_entry_speed 1), and ends at rest.
  const double mean = (b - a).norm() / (t1 - t0);
  EXPECT_LT((m.point(t0).v - mean * u).norm(), 1e-9);
  EXPECT_LT((m.point(t0 - 1e-4).v - m.point(t0 + 1e-4).v).norm(), 1e-3);  // continuous
  EXPECT_LT(m.point(t1).v.norm(), 1e-12);
  double prev = 0.0, peak = 0.0, t_peak = 0.0;
  bool rising = true;
  for (double t = t0; t <= t1; t += 1e-3) {
    const PointState s = m.point(t);
    const Eigen::Vector3d d = s.p - a;
    EXPECT_LT((d - d.dot(u) * u).norm(), 1e-12);  // on the line
    const double speed = s.v.norm();
    if (speed < prev - 1e-12) rising = false;
    if (!rising) {
      EXPECT_LE(speed, prev + 1e-12);  // one peak: rises, then falls
    }
    if (speed > peak) {
      peak = speed;
      t_peak = t;
    }
    prev = speed;
  }
  // The quintic time law σ'(0) = 1, σ'(1) = 0 peaks before mid-stroke, above the mean speed.
  EXPECT_LT(t_peak, 0.5 * (t0 + t1));
  EXPECT_GT(t_peak, t0);
  EXPECT_GT(peak, 1.2 * mean);
  EXPECT_TRUE(plan.report().infeasible.empty());
}

TEST(MotorPlanner, LinearByDirectionAndDistance) {
  MovementSegment s;
  s.kind = MovementSegment::Kind::kLinear;
  s.direction_W = {0, 0, 2};
  s.distance_m = 0.12;
  const Eigen::Vector3d a(0.3, -0.25, 0.25);
  const MotorPlan plan = robot().planner.plan({{rightGesture(a, {s})}});
  EXPECT_LT((plan.arm(R).point(strokeEnd(plan, R)).p - (a + Eigen::Vector3d(0, 0, 0.12))).norm(),
            1e-12);
}

TEST(MotorPlanner, CurvedStrokeStaysInThePlaneOfTheCurve) {
  const Eigen::Vector3d a(0.32, -0.35, 0.30), b(0.32, -0.05, 0.30), n(0, 0, 1);
  GestureSpec g = rightGesture(a, {curveTo(b, n, CurveShape::kLeftC, 0.6)});
  g.timing.stroke_end_s = 1.8;  // fixed stroke end
  const MotorPlan plan = robot().planner.plan({{g}});
  const MotorControlProgram& m = plan.arm(R);
  EXPECT_NEAR(strokeEnd(plan, R), 1.8, 1e-12);
  const Eigen::Vector3d left = n.cross((b - a).normalized());
  double max_off = 0.0;
  for (double t = 1.0; t <= 1.8; t += 1e-3) {
    const Eigen::Vector3d p = m.point(t).p;
    EXPECT_NEAR((p - a).dot(n), 0.0, 1e-12);
    max_off = std::max(max_off, (p - a).dot(left));
  }
  EXPECT_NEAR(max_off, 0.6 * 0.15, 1e-6);
  EXPECT_LT((m.point(1.8).p - b).norm(), 1e-12);
}

TEST(MotorPlanner, SymmetricalGestureMirrorsTheDominantArm) {
  for (const bool also_mt : {false, true}) {
    GestureSpec g = rightGesture(
        {0.30, -0.30, 0.35}, {curveTo({0.35, -0.12, 0.45}, {0.3, 0, 1}, CurveShape::kRightC, 0.5),
                              linearTo({0.33, -0.2, 0.28})});
    g.arms[0].orientation = {Eigen::Vector3d(1, -0.3, 0.2), Eigen::Vector3d(0.1, 1, -0.3)};
    g.arms[0].segments[0].orientation_end =
        HandOrientation{Eigen::Vector3d(1, 0, 0.5), Eigen::Vector3d(0, 1, 0)};
    Symmetry sym;
    sym.mirror_sagittal = true;
    sym.mirror_transversal = also_mt;
    sym.centre_W = {0.0, 0.0, also_mt ? 0.36 : 0.0};
    g.symmetry = sym;
    const MotorPlan plan = robot().planner.plan({{g}});
    const double t1 = strokeEnd(plan, R);
    EXPECT_NEAR(strokeEnd(plan, L), t1, 1e-15);
    for (double t = 1.0; t <= t1 + 0.2; t += 1e-3) {  // stroke and hold
      const Eigen::Vector3d pr = plan.arm(R).point(t).p;
      const Eigen::Vector3d pl = plan.arm(L).point(t).p;
      EXPECT_LT((pl - mirrorPoint(sym, pr)).norm(), 1e-9) << t;
      const HandOrientation orr = handOrientation(plan.arm(R).orientation(t));
      const HandOrientation ol = handOrientation(plan.arm(L).orientation(t));
      EXPECT_LT((ol.ext_finger_W - mirrorDirection(sym, orr.ext_finger_W)).norm(), 1e-9) << t;
      EXPECT_LT((ol.palm_normal_W - mirrorDirection(sym, orr.palm_normal_W)).norm(), 1e-9) << t;
      EXPECT_EQ(plan.arm(R).handShape(t), plan.arm(L).handShape(t));
    }
  }
}

// Hands brought together (a size gesture 3 cm wide): the target's IK keeps the two arms' capsules
// apart, so each movement is moved to where its arm is held beside the other — both alike (still
// mirror images), the stroke's shape kept — and reported as projected.
TEST(MotorPlanner, HandsThatWouldMeetAreHeldApartAlikeAndReported) {
  GestureSpec g = rightGesture({0.30, -0.015, 0.25}, {linearTo({0.30, -0.015, 0.35})});
  Symmetry sym;
  sym.mirror_sagittal = true;
  g.symmetry = sym;
  const MotorPlan plan = robot().planner.plan({{g}});
  const Eigen::Vector3d pr = plan.arm(R).point(1.0).p, pl = plan.arm(L).point(1.0).p;
  EXPECT_GT(pl.y() - pr.y(), 0.03 + 0.01);  // moved apart
  EXPECT_NEAR(pl.y(), -pr.y(), 1e-9);       // alike
  EXPECT_NEAR(pl.x(), pr.x(), 1e-9);
  // The stroke keeps its length and direction.
  const double t1 = strokeEnd(plan, R);
  const Eigen::Vector3d d = plan.arm(R).point(t1).p - pr;
  EXPECT_NEAR(d.z(), 0.10, 1e-9);
  EXPECT_NEAR(d.head<2>().norm(), 0.0, 1e-9);
  int reported = 0;
  for (const auto& issue : plan.report().infeasible)
    reported += issue.reason.find("beside the other arm") != std::string::npos;
  EXPECT_EQ(reported, 2);
}

// prefetchFromRest only fills the settled-configuration memo: the plan is the same bit for bit
// with and without it, and a bad spec is left to plan() to report.
TEST(MotorPlanner, PrefetchChangesNothingAndLeavesBadSpecsToPlan) {
  GestureSpec g = rightGesture({0.30, -0.015, 0.25}, {linearTo({0.30, -0.015, 0.35})});
  Symmetry sym;
  sym.mirror_sagittal = true;
  g.symmetry = sym;
  const MotorPlanner& planner = robot().planner;
  planner.clearSettledCache();
  const MotorPlan cold = planner.plan({{g}});
  planner.clearSettledCache();
  planner.prefetchFromRest(g);
  const MotorPlan warm = planner.plan({{g}});
  for (double t = cold.startTime(); t <= cold.endTime(); t += 0.01)
    for (model::Side s : {R, L}) {
      EXPECT_TRUE(cold.arm(s).point(t).p == warm.arm(s).point(t).p) << t;
      EXPECT_TRUE(cold.arm(s).orientation(t).coeffs() == warm.arm(s).orientation(t).coeffs()) << t;
    }
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    GestureSpec b = g;
    b.id = "badStart";
    b.arms[0].p_WH_start.y() = bad;
    EXPECT_NO_THROW(planner.prefetchFromRest(b));
    try {
      (void)planner.plan({{b}});
      FAIL() << "no error for a start at " << bad;
    } catch (const MotorError& e) {
      EXPECT_NE(std::string(e.what()).find("badStart"), std::string::npos) << e.what();
    }
  }
}

// Analytic velocity on both sides of t (the programs ending and starting there).
void expectContinuous(const MotorControlProgram& m, double t, double tol) {
  const LocalMotorProgram* before = nullptr;
  const LocalMotorProgram* after = nullptr;
  for (const auto& l : m.programs(Channel::kPosition)) {
    if (std::abs(l.end() - t) < 1e-12) before = &l;
    if (std::abs(l.start() - t) < 1e-12) after = &l;
  }
  ASSERT_NE(before, nullptr) << t;
  ASSERT_NE(after, nullptr) << t;
  EXPECT_LT((before->point(t).p - after->point(t).p).norm(), 1e-12) << t;
  EXPECT_LT((before->point(t).v - after->point(t).v).norm(), tol) << t;
}

TEST(MotorPlanner, VelocityIsContinuousAtEveryJoin) {
  // Collinear linear segments (a join passed at speed), a curve leaving tangentially (also at
  // speed), a corner (at rest), a via movement and a chop.
  const Eigen::Vector3d a(0.30, -0.35, 0.30), b(0.30, -0.25, 0.30), c(0.30, -0.15, 0.30);
  MovementSegment curve = curveTo({0.30, 0.0, 0.30}, {0, 0, 1}, CurveShape::kLeftC, 0.0);
  curve.extent = 0.0;  // a flat curve: tangent to the preceding line
  curve.roundness = 0.5;
  MovementSegment via;
  via.kind = MovementSegment::Kind::kVia;
  via.via_W = {{0.36, -0.18, 0.36}, {0.3, -0.2, 0.4}};
  via.p_W_end = Eigen::Vector3d(0.28, -0.25, 0.35);
  MovementSegment chop;
  chop.kind = MovementSegment::Kind::kChop;
  chop.chop_start_dir_W = {1, 0, 0.3};
  chop.chop_end_dir_W = {1, 0, -0.3};
  const GestureSpec g =
      rightGesture(a, {linearTo(b), linearTo(c), curve, linearTo({0.35, -0.1, 0.35}), via, chop});
  const MotorPlan plan = robot().planner.plan({{g}});
  const MotorControlProgram& m = plan.arm(R);
  const auto& progs = m.programs(Channel::kPosition);
  int joins = 0;
  int at_speed = 0;
  for (std::size_t i = 0; i + 1 < progs.size(); ++i) {
    const double t = progs[i].end();
    expectContinuous(m, t, 1e-9);
    if (progs[i].point(t).v.norm() > 1e-3) ++at_speed;
    ++joins;
  }
  EXPECT_GE(joins, 8);
  EXPECT_EQ(at_speed, 3);  // preparation→a (entered at speed), a→b→c and c→curve
  // Numerically too: the velocity is the derivative of the position everywhere.
  const double h = 1e-6;
  for (double t = plan.startTime() + 1e-3; t < plan.endTime() - 1e-3; t += 7e-3) {
    const Eigen::Vector3d fd = (m.point(t + h).p - m.point(t - h).p) / (2 * h);
    EXPECT_LT((fd - m.point(t).v).norm(), 1e-5) << t;
  }
}

TEST(MotorPlanner, PreparationFromRestAndRetractionToRest) {
  const Eigen::Vector3d a(0.30, -0.25, 0.30);
  const GestureSpec g = rightGesture(a, {linearTo({0.35, -0.05, 0.40})});
  const MotorPlan plan = robot().planner.plan({{g}});
  const MotorControlProgram& m = plan.arm(R);
  const RestState& rest = robot().planner.rest(R);
  const double prep = amplitudeDuration((a - rest.p).norm());
  EXPECT_NEAR(plan.startTime(), 1.0 - prep, 1e-9);
  EXPECT_LT((m.point(plan.startTime()).p - rest.p).norm(), 1e-12);
  EXPECT_LT((m.point(plan.endTime()).p - rest.p).norm(), 1e-12);
  EXPECT_LT(m.orientation(plan.endTime()).angularDistance(rest.R), 1e-12);
  EXPECT_FALSE(m.active(plan.startTime() - 0.01));
  EXPECT_TRUE(m.active(1.0));
  EXPECT_FALSE(m.active(plan.endTime() + 0.01));
  // Hand shape: formed at the preparation's start, rest shape from the retraction's start.
  EXPECT_EQ(m.handShape(plan.startTime() - 0.01), rest.hand);
}

// From rest the preparation interpolates the joints into the configuration where the target's
// tracking IK settles on the stroke's start, and the retraction interpolates them back: the
// wrist is the FK of that joint path (between the orientation-offset windows exactly), the moves
// join the stroke and the rest pose in position and velocity, and the path is not the straight
// line the task-space planner makes.
TEST(MotorPlanner, RestMovesFollowAJointPathIntoTheSettledConfiguration) {
  const Eigen::Vector3d a(0.30, -0.25, 0.30);
  const GestureSpec g = rightGesture(a, {linearTo({0.35, -0.05, 0.40})});
  const MotorPlan plan = robot().planner.plan({{g}});
  const MotorControlProgram& m = plan.arm(R);
  const auto& pos = m.programs(Channel::kPosition);
  ASSERT_GE(pos.size(), 3u);
  const LocalMotorProgram& prep = pos.front();
  ASSERT_EQ(prep.phase, Phase::kPreparation);
  const double t0 = prep.start(), t1 = prep.end();
  EXPECT_NEAR(t1, 1.0, 1e-12);
  const RestState& rest = robot().planner.rest(R);
  EXPECT_LT((prep.point(t0).p - rest.p).norm(), 1e-12);
  EXPECT_LT(prep.point(t0).v.norm(), 1e-12);
  EXPECT_LT((prep.point(t1).p - a).norm(), 1e-12);
  // The stroke starts where the preparation ends, at the same velocity (entered at speed).
  expectContinuous(m, t1, 1e-9);
  EXPECT_GT(prep.point(t1).v.norm(), 0.05);
  // Mid-way (outside the orientation windows) the pose is the FK of the planned joints: the
  // quintic from the rest pose into the settled configuration, arriving with the joint velocity
  // that moves the wrist at the stroke's start velocity.
  const model::ArmJoints q_rest = robot().planner.restJoints(R);
  const model::ArmJoints q_goal =
      robot().planner.settledJoints(R, q_rest, a, m.orientation(t1), m.orientationWeights(1.0));
  const double T = t1 - t0;
  const model::ArmJoints c = jointVelocityFor(robot().model.arm(R), q_goal, prep.point(t1).v) * T;
  for (double f : {0.3, 0.5, 0.7}) {
    const double t = t0 + f * T;
    const double h = f * f * f * (10 - 15 * f + 6 * f * f),
                 gg = f * f * f * (-4 + 7 * f - 3 * f * f);
    model::ArmData d;
    model::forwardKinematics(robot().model.arm(R), q_rest + h * (q_goal - q_rest) + gg * c, d);
    // Position: the FK plus the (sub-mm) solver residual blended in; orientation: the FK itself.
    const double best = (d.X_WT.translation() - m.point(t).p).norm() +
                        Eigen::Quaterniond(d.X_WT.linear()).angularDistance(m.orientation(t));
    // The path bends away from the straight line from rest, which the task-space planner takes.
    const Eigen::Vector3d p_line = robot().task_space_planner.plan({{g}}).arm(R).point(t).p;
    EXPECT_LT(best, 1e-3) << f;
    EXPECT_GT((m.point(t).p - p_line).norm(), 0.01) << f;
  }
  // The retraction ends at rest, at rest.
  EXPECT_LT((m.point(plan.endTime()).p - rest.p).norm(), 1e-9);
  EXPECT_LT(m.point(plan.endTime()).v.norm(), 1e-9);
  EXPECT_LT(m.orientation(plan.endTime()).angularDistance(rest.R), 1e-9);
  const auto& last = pos.back();
  EXPECT_EQ(last.phase, Phase::kRetraction);
  expectContinuous(m, last.start(), 1e-9);
}

TEST(MotorPlanner, HandShapeSwitchesAtPhaseAndSegmentBoundaries) {
  GestureSpec g = rightGesture({0.30, -0.25, 0.30},
                               {linearTo({0.33, -0.15, 0.35}), linearTo({0.3, -0.1, 0.4})});
  g.arms[0].hand_shape = frames::HandShape::kPointing;
  g.arms[0].segments[1].hand_shape = frames::HandShape::kClosed;
  const MotorPlan plan = robot().planner.plan({{g}});
  const auto& m = plan.arm(R);
  const double t_seg2 = m.programs(Channel::kPosition)[2].start();
  EXPECT_EQ(m.handShape(plan.startTime()), frames::HandShape::kPointing);
  EXPECT_EQ(m.handShape(t_seg2 - 1e-9), frames::HandShape::kPointing);
  EXPECT_EQ(m.handShape(t_seg2), frames::HandShape::kClosed);
  EXPECT_EQ(m.handShape(plan.endTime()), robot().planner.rest(R).hand);
  const auto sw = plan.switchTimes();
  EXPECT_NE(std::find(sw.begin(), sw.end(), t_seg2), sw.end());
  // Pointing weighs the finger direction, not the roll about it.
  EXPECT_EQ(m.orientationWeights(1.0), orientationWeights(OrientationPriority::kFinger));
}

TEST(MotorPlanner, NextGestureTakesOverTheArmWithContinuousVelocity) {
  GestureSpec g1 = rightGesture({0.30, -0.25, 0.30}, {linearTo({0.35, -0.05, 0.40})}, 1.0);
  g1.id = "first";
  g1.timing.hold_s = 0.0;
  GestureSpec g2 = rightGesture({0.28, -0.3, 0.45}, {linearTo({0.3, -0.1, 0.3})}, 2.2);
  g2.id = "second";
  g2.timing.preparation_start_s = 1.9;  // inside the first gesture's retraction
  const MotorPlan plan = robot().planner.plan({{g2, g1}});
  const MotorControlProgram& m = plan.arm(R);
  const double h = 1e-7;
  const PointState before = m.point(1.9 - h), after = m.point(1.9 + h);
  EXPECT_GT(before.v.norm(), 0.05);  // the first retraction was under way
  EXPECT_LT((before.p - after.p).norm(), 1e-6);
  EXPECT_LT((before.v - after.v).norm(), 1e-4);
  for (const auto& l : m.programs(Channel::kPosition)) {
    if (l.gesture == "first") {
      EXPECT_LE(l.end(), 1.9 + 1e-12);
    }
  }
  EXPECT_TRUE(m.active(1.95));
  ASSERT_EQ(m.activity().size(), 1u);
}

TEST(MotorPlanner, GazeIsPlannedOnTheHead) {
  GestureSpec g = rightGesture({0.30, -0.25, 0.30}, {linearTo({0.35, -0.05, 0.40})});
  g.gaze = GazeTarget{Eigen::Vector3d(1.0, -0.5, 0.3)};
  const MotorPlan plan = robot().planner.plan({{g}});
  PlanSample s;
  plan.evaluate(1.05, s);
  EXPECT_TRUE(s.gaze_active);
  EXPECT_LT((s.p_WG - Eigen::Vector3d(1.0, -0.5, 0.3)).norm(), 1e-12);
  plan.evaluate(plan.endTime(), s);
  EXPECT_LT((s.p_WG - robot().planner.gazeRest().p).norm(), 1e-12);
}

TEST(MotorPlanner, InfeasiblePosesAreReportedAndProjected) {
  const GestureSpec g = rightGesture({0.30, -0.25, 0.30}, {linearTo({0.9, -0.25, 0.45})});
  const MotorPlan plan = robot().planner.plan({{g}});
  ASSERT_FALSE(plan.report().infeasible.empty());
  const FeasibilityIssue& is = plan.report().infeasible.front();
  EXPECT_EQ(is.side, R);
  EXPECT_EQ(is.reason, "beyond reach");
  EXPECT_GT(is.worst_position_error_m, 0.2);
  EXPECT_NE(is.gesture.find("g"), std::string::npos);
  PlanSample s;
  plan.evaluate(strokeEnd(plan, R), s);
  EXPECT_TRUE(s.arm[1].projected);
  const Eigen::Vector3d p_WS = robot().model.arm(R).X_PJ[0].translation();
  EXPECT_LE((s.arm[1].p_WH - p_WS).norm(), robot().model.armReach(R));
  // The projected position is one the feasibility checker accepts.
  EXPECT_NE(plan.report().checker.find("IK"), std::string::npos) << plan.report().checker;
  EXPECT_TRUE(
      robot().checker->check(R, s.arm[1].p_WH, s.arm[1].R_WH, Eigen::Vector3d::Zero()).feasible);
}

TEST(WorkspaceFeasibility, KeepsTheWristOutOfTheTorsoAndAcceptsFkPoses) {
  const WorkspaceFeasibility& w = robot().workspace;
  const auto inside =
      w.check(R, {0.0, -0.05, 0.3}, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(inside.feasible);
  EXPECT_GT(inside.position_error_m, 0.0);
  EXPECT_FALSE(
      w.check(R, {std::nan(""), 0, 0}, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero())
          .feasible);
  // Poses of typical gesture space are feasible.
  EXPECT_TRUE(
      w.check(R, {0.30, -0.25, 0.30}, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero())
          .feasible);
  EXPECT_TRUE(
      w.check(L, {0.30, 0.25, 0.30}, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero())
          .feasible);
}

TEST(MotorPlanner, BadInputIsAnErrorNamingTheGesture) {
  GestureSpec g = rightGesture({0.30, -0.25, 0.30},
                               {curveTo({0.30, -0.25, 0.30}, {0, 0, 1}, CurveShape::kLeftC, 0.5)});
  g.id = "bad-curve";
  try {
    robot().planner.plan({{g}});
    FAIL() << "no error";
  } catch (const MotorError& e) {
    EXPECT_NE(std::string(e.what()).find("bad-curve"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("segment 1"), std::string::npos) << e.what();
  }
  GestureSpec two = rightGesture({0.30, -0.25, 0.30}, {});
  two.arms.push_back(two.arms[0]);
  EXPECT_THROW(robot().planner.plan({{two}}), MotorError);
  GestureSpec tight = rightGesture({0.30, -0.25, 0.30}, {linearTo({0.3, -0.1, 0.3})});
  tight.timing.stroke_end_s = 0.5;  // before the onset
  EXPECT_THROW(robot().planner.plan({{tight}}), MotorError);
}

}  // namespace
}  // namespace coverbal::motor
