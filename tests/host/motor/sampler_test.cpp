// The three frame-sampling strategies against the target's interpolation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "host/motor/frame_sampler.hpp"
#include "host/motor/motor_error.hpp"
#include "tests/host/motor/motor_fixture.hpp"

namespace coverbal::motor {
namespace {

using test::curveTo;
using test::linearTo;
using test::rightGesture;
using test::robot;

MotorPlan curvedPlan() {
  GestureSpec g = rightGesture({0.32, -0.38, 0.28},
                               {curveTo({0.34, -0.02, 0.34}, {0, 0.1, 1}, CurveShape::kRightC, 0.7),
                                curveTo({0.30, -0.30, 0.42}, {0, 0, 1}, CurveShape::kRightS, 0.6)});
  g.arms[0].segments[0].orientation_end =
      HandOrientation{Eigen::Vector3d(1, 0.4, 0.3), Eigen::Vector3d(0, 0, -1)};
  g.gaze = GazeTarget{Eigen::Vector3d(1.0, -0.3, 0.4)};
  MotorPlan plan = robot().planner.plan({{g}});
  // Feasible throughout: projections would put kinks in the plan no sampling can follow.
  EXPECT_TRUE(plan.report().infeasible.empty());
  return plan;
}

void expectWellFormed(const std::vector<frames::TaskFrame>& f, const SamplingReport& r) {
  ASSERT_GE(f.size(), 2u);
  EXPECT_EQ(r.samples, f.size());
  for (std::size_t i = 1; i < f.size(); ++i) {
    EXPECT_GT(f[i].plan_time_ns, f[i - 1].plan_time_ns);
    EXPECT_EQ(f[i].sequence, f[i - 1].sequence + 1);
    EXPECT_EQ(f[i].utterance_id, 42u);
  }
}

TEST(FrameSampler, SegmentEndsAreExactlyTheProgramBoundaries) {
  const MotorPlan plan = curvedPlan();
  SamplingOptions o;
  o.strategy = SamplingStrategy::kSegmentEnds;
  o.utterance_id = 42;
  SamplingReport r;
  const auto f = FrameSampler::sample(plan, o, r);
  expectWellFormed(f, r);
  std::vector<double> b = plan.segmentBoundaries();
  const auto sw = plan.switchTimes();
  b.insert(b.end(), sw.begin(), sw.end());
  for (const auto& fr : f) {
    const double t = fr.plan_time_ns * 1e-9;
    EXPECT_TRUE(std::any_of(b.begin(), b.end(), [&](double x) { return std::abs(x - t) < 1e-9; }))
        << t;
    // Each frame is the plan's pose at its time.
    PlanSample s;
    plan.evaluate(t, s);
    EXPECT_LT((fr.arm[1].p_WH - s.arm[1].p_WH).norm(), 1e-15);
  }
  // The report is the deviation an independent measurement on the same grid finds; the curves are
  // left to the target, so it is large.
  const Deviation d = FrameSampler::measure(plan, f, o.check_rate_hz);
  EXPECT_NEAR(r.worst.position_m, d.position_m, 1e-12);
  EXPECT_NEAR(r.worst.orientation_rad, d.orientation_rad, 1e-12);
  EXPECT_GT(r.worst.position_m, 0.01);
  EXPECT_FALSE(r.within_tolerance);
}

TEST(FrameSampler, EveryNthFrameAtRateR) {
  const MotorPlan plan = curvedPlan();
  SamplingOptions o;
  o.strategy = SamplingStrategy::kEveryNth;
  o.every_n = 1;
  o.utterance_id = 42;
  SamplingReport r1;
  const auto f1 = FrameSampler::sample(plan, o, r1);
  expectWellFormed(f1, r1);
  // 20 frames/s over the plan plus the switch frames.
  const double span = plan.endTime() - plan.startTime();
  EXPECT_GE(f1.size(), static_cast<std::size_t>(span * 20.0));
  EXPECT_LE(f1.size(), static_cast<std::size_t>(span * 20.0) + plan.switchTimes().size() + 1);
  o.every_n = 3;
  SamplingReport r3;
  const auto f3 = FrameSampler::sample(plan, o, r3);
  EXPECT_LT(f3.size(), f1.size() / 2);
  EXPECT_GT(r3.worst.position_m, r1.worst.position_m);
}

TEST(FrameSampler, AutomaticNAndAdaptiveMeetTheToleranceAndAdaptiveUsesFewerFrames) {
  const MotorPlan plan = curvedPlan();
  for (const double tol_mm : {2.0, 1.0}) {
    SamplingOptions o;
    o.tolerance_position_m = tol_mm * 1e-3;
    o.strategy = SamplingStrategy::kEveryNth;
    o.every_n = 0;  // largest n within the tolerance
    o.rate_hz = 100.0;
    SamplingReport r2;
    const auto f2 = FrameSampler::sample(plan, o, r2);
    EXPECT_TRUE(r2.within_tolerance)
        << r2.worst.position_m << " at " << r2.worst.position_at_s << " s, "
        << r2.worst.orientation_rad << " rad at " << r2.worst.orientation_at_s;
    EXPECT_GE(r2.every_n, 1);
    o.strategy = SamplingStrategy::kAdaptive;
    SamplingReport r3;
    const auto f3 = FrameSampler::sample(plan, o, r3);
    EXPECT_TRUE(r3.within_tolerance);
    EXPECT_LT(f3.size(), f2.size()) << tol_mm;
    // Measured independently at the target's 1 kHz: within the tolerance, both strategies.
    for (const auto* f : {&f2, &f3}) {
      const Deviation d = FrameSampler::measure(plan, *f, 1000.0);
      EXPECT_LE(d.position_m, o.tolerance_position_m) << tol_mm;
      EXPECT_LE(d.orientation_rad, o.tolerance_orientation_rad) << tol_mm;
      EXPECT_LE(d.gaze_rad, o.tolerance_orientation_rad) << tol_mm;
    }
    EXPECT_NEAR(r3.worst.position_m, FrameSampler::measure(plan, f3, o.check_rate_hz).position_m,
                1e-12);
  }
}

TEST(FrameSampler, AdaptiveOnAStraightStrokeNeedsFewFrames) {
  // Straight preparation and retraction too (the default joint-space ones are arcs).
  const MotorPlan plan = robot().task_space_planner.plan(
      {{rightGesture({0.30, -0.25, 0.30}, {linearTo({0.35, -0.05, 0.40})})}});
  SamplingOptions o;
  SamplingReport r;
  const auto f = FrameSampler::sample(plan, o, r);
  EXPECT_TRUE(r.within_tolerance);
  o.strategy = SamplingStrategy::kEveryNth;
  SamplingReport r2;
  const auto f2 = FrameSampler::sample(plan, o, r2);
  EXPECT_LT(f.size(), f2.size() / 2);
}

TEST(FrameSampler, SwitchesGetAFrameAtTheirTime) {
  GestureSpec g = rightGesture({0.30, -0.25, 0.30},
                               {linearTo({0.33, -0.15, 0.35}), linearTo({0.3, -0.1, 0.4})});
  g.arms[0].hand_shape = frames::HandShape::kPointing;
  const MotorPlan plan = robot().planner.plan({{g}});
  for (auto s :
       {SamplingStrategy::kSegmentEnds, SamplingStrategy::kEveryNth, SamplingStrategy::kAdaptive}) {
    SamplingOptions o;
    o.strategy = s;
    o.every_n = 5;
    SamplingReport r;
    const auto f = FrameSampler::sample(plan, o, r);
    for (double t : plan.switchTimes()) {
      EXPECT_TRUE(std::any_of(f.begin(), f.end(),
                              [&](const frames::TaskFrame& x) {
                                return std::llabs(x.plan_time_ns - std::llround(t * 1e9)) == 0;
                              }))
          << static_cast<int>(s) << " " << t;
    }
    EXPECT_EQ(f.front().arm[1].hand, frames::HandShape::kPointing);  // formed from the preparation
    EXPECT_TRUE(f.front().arm[1].active);
    // The stream ends with the arm back at rest (the last frame still commands it there).
    EXPECT_LT((f.back().arm[1].p_WH - robot().planner.rest(model::Side::kRight).p).norm(), 1e-12);
    EXPECT_FALSE(f.back().arm[0].active);
  }
}

TEST(FrameSampler, TheFirstFrameOfAnActivityCommandsTheArm) {
  // Regression: frames carry whole ns, so a frame at an activity's start (any double time) was
  // evaluated just before it and said "inactive"; the target then held the arm until the next
  // frame — with segment ends only, through the whole preparation (a 534 mm jump on the motor
  // benchmark). Onset 1.0123456789 s: no boundary of this plan is a whole ns.
  // Straight preparation (a joint-space one is an arc that segment ends alone cut by 0.2 m).
  const MotorPlan plan = robot().task_space_planner.plan(
      {{rightGesture({0.30, -0.25, 0.30}, {linearTo({0.35, -0.05, 0.40})}, 1.0123456789)}});
  const double t_activity = plan.arm(model::Side::kRight).activity().front()[0];
  ASSERT_NE(std::fmod(t_activity * 1e9, 1.0), 0.0);
  for (auto s :
       {SamplingStrategy::kSegmentEnds, SamplingStrategy::kEveryNth, SamplingStrategy::kAdaptive}) {
    SamplingOptions o;
    o.strategy = s;
    SamplingReport r;
    const auto f = FrameSampler::sample(plan, o, r);
    ASSERT_FALSE(f.empty());
    EXPECT_LE(std::abs(f.front().plan_time_ns * 1e-9 - t_activity), 1e-9);
    EXPECT_TRUE(f.front().arm[1].active) << static_cast<int>(s);
    // A straight stroke from rest: even segment ends alone stay within a few cm of the plan (the
    // target's Hermite tangents at the ends of the minimum-jerk phases), never a jump (0.5 m here
    // before the fix).
    EXPECT_LT(r.worst.position_m, 0.1) << static_cast<int>(s);
  }
}

TEST(FrameSampler, FastGazeShiftsRespectTheHeadAndStayWithinTolerance) {
  // The gaze turns ~80° to the right during a short arm preparation. It used to share the
  // preparation's time (or 0.3 s): a 2 mm gaze-point tolerance 1.4 m away could not be met on the
  // 20/s grid, and the head's 3 rad/s could not follow either. Now the shift is stretched to the
  // head's speed, and the gaze is checked as a direction (2°).
  GestureSpec g = rightGesture({0.30, -0.25, 0.30}, {linearTo({0.33, -0.30, 0.32})}, 0.25);
  g.gaze = GazeTarget{Eigen::Vector3d(0.2, -1.4, 0.5)};
  const MotorPlan plan = robot().planner.plan({{g}});
  const auto& gaze = plan.head().programs(Channel::kGaze);
  ASSERT_FALSE(gaze.empty());
  const LocalMotorProgram& shift = gaze.front();
  const Eigen::Vector3d o = plan.gazeOrigin_W();
  // Peak angular speed of the planned gaze direction, against the head joints' speed.
  double peak = 0.0;
  for (double t = shift.start(); t <= shift.end(); t += 1e-3) {
    const PointState ps = shift.point(t);
    const Eigen::Vector3d d = ps.p - o;
    peak = std::max(peak, d.cross(ps.v).norm() / d.squaredNorm());
  }
  double v_head = 1e9;
  for (const auto& l : robot().model.head().limits) v_head = std::min(v_head, l.velocity_rad_s);
  EXPECT_LE(peak, v_head) << "gaze shift " << shift.end() - shift.start() << " s";
  // Started before the arm's preparation to make it.
  EXPECT_LT(shift.start(), plan.arm(model::Side::kRight).activity().front()[0] - 0.1);
  for (auto s : {SamplingStrategy::kEveryNth, SamplingStrategy::kAdaptive}) {
    SamplingOptions so;
    so.strategy = s;
    so.every_n = 0;
    SamplingReport r;
    const auto f = FrameSampler::sample(plan, so, r);
    EXPECT_TRUE(r.within_tolerance)
        << static_cast<int>(s) << " gaze " << r.worst.gaze_rad << " pos " << r.worst.position_m
        << " at " << r.worst.position_at_s << " ori " << r.worst.orientation_rad;
    EXPECT_LE(FrameSampler::measure(plan, f, 1000.0).gaze_rad, so.tolerance_orientation_rad);
  }
}

TEST(FrameSampler, RejectsBadOptions) {
  const MotorPlan plan = curvedPlan();
  SamplingOptions o;
  o.rate_hz = 0.0;
  SamplingReport r;
  EXPECT_THROW(FrameSampler::sample(plan, o, r), MotorError);
  o = SamplingOptions{};
  o.tolerance_position_m = -1.0;
  EXPECT_THROW(FrameSampler::sample(plan, o, r), MotorError);
}

}  // namespace
}  // namespace coverbal::motor
