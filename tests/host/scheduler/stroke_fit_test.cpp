// Strokes the body can follow (host/scheduler/stroke_fit.hpp, issue 21 item 1), on the reference
// robot: a stroke faster than its joints allow is slowed until the target's commands follow it,
// or, where it must keep its time, made smaller about its centre; a stroke it can follow is left
// alone.
#include "host/scheduler/stroke_fit.hpp"

#include <gtest/gtest.h>

#include "host/murml/parser.hpp"
#include "host/scheduler/utterance_planner.hpp"

namespace coverbal::scheduler {
namespace {

struct Fixture {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  UtterancePlanner planner{robot, hw, PlannerConfig{}};
  StrokeFitConfig config() const {
    StrokeFitConfig c;
    c.control_period_s = 1.0 / hw.control_rate_hz;
    return c;
  }
};

// A right-hand beat stroke grown to a 25 cm downward sweep (examples/beat.murml's posture,
// which the arm follows within a few mm at its natural speed).
const char* kSweep = R"XML(<definition><utterance>
  <specification>It goes <time id="t1"/> this way. <time id="t2"/></specification>
  <behaviorspec><gesture id="sweep" scope="right_arm">
    <affiliate onset="t1" end="t2"/>
    <constraints><parallel>
      <static slot="HandShape" value="BSfist"/>
      <static slot="ExtFingerOrientation" value="DirA"/>
      <static slot="PalmOrientation" value="PalmL"/>
      <dynamic slot="HandLocation"><dynamicElement type="linear">
        <value type="start" name="LocChest LocCenterRight LocNorm"/>
        <value type="direction" name="DirD"/>
        <value type="distance" name="25"/>
      </dynamicElement></dynamic>
    </parallel></constraints>
  </gesture></behaviorspec></utterance></definition>)XML";
GestureForm sweepLasting(const Fixture& f, double duration_s) {
  murml::ParseResult r = murml::parse(kSweep, "sweep.murml");
  EXPECT_TRUE(r.ok());
  GestureForm form = mapGesture(r.document->utterances.at(0).gestures.at(0), f.planner.taskSpace(),
                                f.robot, f.planner.motorPlanner().skeleton());
  EXPECT_EQ(form.spec.arms.size(), 1u);
  for (auto& s : form.spec.arms.at(0).segments) s.duration_s = duration_s;
  form.stroke_duration_s = duration_s;
  return form;
}

TEST(StrokeFit, AStrokeTheJointsCanFollowIsLeftAlone) {
  const Fixture f;
  const GestureForm form = sweepLasting(f, 1.5);
  const StrokeFit fit = fitStroke(f.planner.motorPlanner(), form, f.config(), 2.0);
  ASSERT_TRUE(fit.checked);
  EXPECT_FALSE(fit.changed());
  EXPECT_LE(fit.error_m, f.config().bound_m);
}

// The same sweep in 0.4 s asks the shoulder for more than its speed and acceleration limits:
// the target's limiter would cut it and the commanded wrist fall centimetres behind. Slowed (the
// first scale that is enough), its commands follow within the bound.
TEST(StrokeFit, AStrokeFasterThanTheJointsAllowIsSlowedUntilTheCommandsFollowIt) {
  const Fixture f;
  const GestureForm form = sweepLasting(f, 0.4);
  StrokeFit within;
  const StrokeFit fit = fitStroke(f.planner.motorPlanner(), form, f.config(), 2.0, &within);
  ASSERT_TRUE(fit.checked);
  EXPECT_GT(fit.error_m, 2.0 * f.config().bound_m);
  EXPECT_GT(fit.duration_s, fit.natural_s);
  EXPECT_LE(fit.duration_s, f.config().max_time_scale * fit.natural_s + 1e-9);
  EXPECT_LT(fit.fitted_error_m, fit.error_m);
  EXPECT_TRUE(fit.withinBound(f.config())) << fit.fitted_error_m;
  EXPECT_EQ(fit.amplitude, 1.0);
  GestureForm fitted = form;
  applyStrokeFit(fit, fitted);
  EXPECT_DOUBLE_EQ(fitted.stroke_duration_s, fit.duration_s);
  // Slower than needed is not chosen: a quarter of the natural duration less is not enough.
  if (fit.duration_s > 1.25 * fit.natural_s - 1e-9) {
    const GestureForm shorter = sweepLasting(f, fit.duration_s - 0.25 * fit.natural_s);
    const StrokeFit s = fitStroke(f.planner.motorPlanner(), shorter, f.config(), 2.0);
    EXPECT_GT(s.error_m, f.config().bound_m);
  }
  // An affiliate as long as the stroke: the fit that keeps within it is smaller instead, at its
  // own duration, and follows better than the original.
  const StrokeFit tight =
      fitStroke(f.planner.motorPlanner(), form, f.config(), form.stroke_duration_s, &within);
  EXPECT_DOUBLE_EQ(within.duration_s, form.stroke_duration_s);
  EXPECT_LT(within.amplitude, 1.0);
  EXPECT_LT(within.fitted_error_m, 0.75 * within.error_m);
  EXPECT_GT(tight.duration_s, form.stroke_duration_s);  // the first choice is still slower
}

// Reduced about its centre: the path's centre stays, every point comes that much nearer to it,
// and the forward model's stroke start and end move with it.
TEST(StrokeFit, ASmallerStrokeKeepsItsCentre) {
  const Fixture f;
  GestureForm form = sweepLasting(f, 0.5);
  const motor::ArmMovement before = form.spec.arms.at(0);
  const Eigen::Vector3d p0 = before.p_WH_start;
  const Eigen::Vector3d p1 =
      p0 + before.segments.at(0).direction_W * before.segments.at(0).distance_m;
  const Eigen::Vector3d c = 0.5 * (p0 + p1);
  StrokeFit fit;
  fit.checked = true;
  fit.natural_s = 0.5;
  fit.duration_s = 0.6;
  fit.amplitude = 0.5;
  applyStrokeFit(fit, form);
  const motor::ArmMovement& after = form.spec.arms.at(0);
  EXPECT_TRUE(after.p_WH_start.isApprox(c + 0.5 * (p0 - c), 1e-12));
  const Eigen::Vector3d p1_after =
      after.p_WH_start + after.segments.at(0).direction_W * after.segments.at(0).distance_m;
  EXPECT_TRUE(p1_after.isApprox(c + 0.5 * (p1 - c), 1e-12));
  EXPECT_DOUBLE_EQ(form.stroke_duration_s, 0.6);
  ASSERT_TRUE(form.p_start_W[1] && form.p_end_W[1]);
  EXPECT_TRUE(form.p_start_W[1]->isApprox(after.p_WH_start, 1e-12));
  EXPECT_TRUE(form.p_end_W[1]->isApprox(p1_after, 1e-12));
}

}  // namespace
}  // namespace coverbal::scheduler
