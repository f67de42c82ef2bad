// The run-time scheduler against a scripted robot: one that follows its commands exactly as the
// response model says, one that lags behind it, one that stalls half-way through a preparation
// and one that runs ahead. The robot follows the frames the scheduler hands out (linear between
// them, as delivered a frame lead ahead), so what the feedback corrects is what it moves.
#include "host/scheduler/runtime_scheduler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>

#include "host/murml/parser.hpp"
#include "host/speech/espeak_synthesizer.hpp"

namespace coverbal::scheduler {
namespace {

// Two gestures on the right arm, the second after a chunk border: chunk 1 is produced while
// chunk 0 runs, and its preparation starts from chunk 0's stroke.
const char* kTwoChunks = R"XML(<definition><utterance>
  <specification>Please take the <time id="t1"/> cup <time id="t2" chunkborder="true"/> and
  put it over <time id="t3"/> there. <time id="t4"/></specification>
  <behaviorspec>
    <gesture id="g1" scope="right_arm">
      <affiliate onset="t1" end="t2"/>
      <constraints><parallel>
        <static slot="HandShape" value="BSfist"/>
        <static slot="PalmOrientation" value="DirL"/>
        <static slot="ExtFingerOrientation" value="DirA"/>
        <dynamic slot="HandLocation"><dynamicElement type="linear">
          <value type="start" name="LocStomach LocCenterRight LocNorm"/>
          <value type="end" name="LocChest LocCenterRight LocNorm"/>
        </dynamicElement></dynamic>
      </parallel></constraints>
    </gesture>
    <gesture id="g2" scope="right_arm">
      <affiliate onset="t3" end="t4"/>
      <constraints><parallel>
        <static slot="HandShape" value="BSifinger"/>
        <static slot="ExtFingerOrientation" value="1000 -500 0" mode="pointTo"/>
        <static slot="HandLocation" value="LocShoulder LocPeripheryRight LocFar"/>
      </parallel></constraints>
    </gesture>
  </behaviorspec></utterance></definition>)XML";

// A robot whose response is a pure delay of 20 ms: the response model below is then exact.
ForwardModelConfig pureDelay() {
  ForwardModelConfig f;
  f.servo_lag_s = 0.020;
  f.servo.dt_s = 0.005;
  f.servo.delay_samples = 4;
  f.servo.a = {0.0};
  f.servo.b = {1.0};
  return f;
}

struct Planned {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  PlannedUtterance plan;
  ForwardModelConfig forward = pureDelay();
  Planned() {
    PlannerConfig pc;
    pc.forward = forward;
    pc.sampling.strategy = motor::SamplingStrategy::kEveryNth;
    UtterancePlanner planner(robot, hw, pc);
    murml::ParseResult r = murml::parse(kTwoChunks, "two_chunks.murml");
    EXPECT_TRUE(r.ok());
    const murml::Utterance& u = r.document->utterances.at(0);
    plan = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  }
};

const Planned& planned() {
  static const Planned p;
  return p;
}

// kGarbled: a sensor that reports NaN for the right wrist from half-way through the second
// preparation on (a dead encoder, a broken joint-state message).
enum class Robot { kOnModel, kLags, kStalls, kRunsAhead, kGarbled };

struct Performance {
  std::vector<Blackboard> blackboards;
  std::vector<Adaptation> adaptations;
  std::vector<RuntimeOnset> onsets;
  std::vector<frames::TaskFrame> frames;
  double right_lead_s = 0.0;
};

// The robot's wrist at t: the delivered frames' command (linear between them) 20 ms ago, plus
// its own extra delay; a stalled robot holds where it was at the stall.
Performance perform(Robot robot, bool feedback) {
  const Planned& p = planned();
  RuntimeConfig rc;
  rc.feedback = feedback;
  rc.start_s = -0.5;
  RuntimeScheduler s(p.plan, p.forward, rc);
  const double extra = robot == Robot::kLags ? 0.060 : robot == Robot::kRunsAhead ? -0.040 : 0.0;
  const PlannedGesture& g2 = p.plan.gestures.at(1);
  const double stall_at = 0.5 * (g2.phases.preparation_start_s + g2.phases.stroke_start_s);
  Performance out;
  frames::TaskFrame held;
  bool have = s.next(held);
  auto command = [&](int side, double t) -> Eigen::Vector3d {
    const auto& f = out.frames;
    if (f.empty()) return Eigen::Vector3d::Zero();
    std::size_t k = 0;
    while (k + 1 < f.size() && 1e-9 * static_cast<double>(f[k + 1].plan_time_ns) <= t) ++k;
    if (k + 1 >= f.size() || 1e-9 * static_cast<double>(f[k].plan_time_ns) > t)
      return f[k].arm[static_cast<std::size_t>(side)].p_WH;
    const double t0 = 1e-9 * static_cast<double>(f[k].plan_time_ns);
    const double t1 = 1e-9 * static_cast<double>(f[k + 1].plan_time_ns);
    const double u = (t - t0) / (t1 - t0);
    return (1.0 - u) * f[k].arm[static_cast<std::size_t>(side)].p_WH +
           u * f[k + 1].arm[static_cast<std::size_t>(side)].p_WH;
  };
  Eigen::Vector3d stalled = Eigen::Vector3d::Constant(std::nan(""));
  const double end = p.plan.end_s + 1.0;
  for (double t = rc.start_s; t < end; t += 0.001) {
    if (have) s.revise(held);
    while (have && 1e-9 * static_cast<double>(held.plan_time_ns) - rc.frame_lead_s <= t) {
      out.frames.push_back(held);
      have = s.next(held);
    }
    std::array<Eigen::Vector3d, 2> p_W;
    for (int side = 0; side < 2; ++side)
      p_W[static_cast<std::size_t>(side)] = command(side, t - p.forward.servo_lag_s - extra);
    if (robot == Robot::kStalls && t >= stall_at) {
      if (!stalled.allFinite()) stalled = p_W[1];
      p_W[1] = stalled;
    }
    if (robot == Robot::kGarbled && t >= stall_at) p_W[1] = Eigen::Vector3d::Constant(std::nan(""));
    s.observe(t, p_W);
  }
  EXPECT_FALSE(have) << "the stream ended";
  out.blackboards = s.blackboards();
  out.adaptations = s.adaptations();
  out.onsets = s.onsets();
  out.right_lead_s = s.armLead(1, 1e300);
  return out;
}

// Every chunk ran the whole life cycle, in order, time never going back, each chunk produced
// no later than the chunk before it started running.
void expectLifeCycles(const Performance& r) {
  ASSERT_EQ(r.blackboards.size(), 2u);
  const std::vector<ChunkState> order = {
      ChunkState::kInPrep,    ChunkState::kPending,   ChunkState::kLurking, ChunkState::kActivated,
      ChunkState::kExecuting, ChunkState::kSubsiding, ChunkState::kDone};
  for (const Blackboard& b : r.blackboards) {
    ASSERT_EQ(b.log().size(), order.size()) << "chunk " << b.chunk();
    for (std::size_t k = 0; k < order.size(); ++k) {
      EXPECT_EQ(b.log()[k].to, order[k]) << "chunk " << b.chunk() << " step " << k;
      if (k > 0) {
        EXPECT_GE(b.log()[k].time_s, b.log()[k - 1].time_s);
      }
    }
  }
  const double produced = r.blackboards[1].log()[1].time_s;
  EXPECT_LE(produced, r.blackboards[1].log()[3].time_s);  // produced before it starts
  EXPECT_GE(produced, r.blackboards[0].log()[3].time_s);  // while chunk 0 runs
}

double onsetError(const Performance& r, int gesture) {
  const PlannedGesture& g = planned().plan.gestures.at(static_cast<std::size_t>(gesture));
  return *r.onsets.at(static_cast<std::size_t>(gesture)).onset_s - g.phases.stroke_start_s;
}

TEST(RuntimeScheduler, ARobotOnItsModelRunsThePlanUncorrected) {
  ASSERT_EQ(planned().plan.gestures.size(), 2u);
  const Performance r = perform(Robot::kOnModel, true);
  expectLifeCycles(r);
  EXPECT_TRUE(r.adaptations.empty()) << r.adaptations.front().reason;
  EXPECT_EQ(r.right_lead_s, 0.0);
  for (int g = 0; g < 2; ++g) {
    ASSERT_TRUE(r.onsets[static_cast<std::size_t>(g)].onset_s) << g;
    EXPECT_LE(std::abs(onsetError(r, g)), 0.020) << g;
  }
  EXPECT_NE(r.blackboards[1].log()[4].why.find("confirmed on track"), std::string::npos)
      << r.blackboards[1].log()[4].why;
  EXPECT_NE(r.blackboards[0].log()[5].why.find("stroke onset measured"), std::string::npos);
  // Deterministic: the same robot gives the same frames.
  const Performance again = perform(Robot::kOnModel, true);
  ASSERT_EQ(again.frames.size(), r.frames.size());
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    EXPECT_EQ(again.frames[k].plan_time_ns, r.frames[k].plan_time_ns);
    EXPECT_EQ(again.frames[k].arm[1].p_WH, r.frames[k].arm[1].p_WH);
  }
}

TEST(RuntimeScheduler, ALaggingRobotIsCaughtUpWithinTheHeadroom) {
  const Performance open = perform(Robot::kLags, false);
  const Performance closed = perform(Robot::kLags, true);
  expectLifeCycles(closed);
  EXPECT_TRUE(open.adaptations.empty());
  ASSERT_FALSE(closed.adaptations.empty());
  for (const Adaptation& a : closed.adaptations) {
    EXPECT_EQ(a.kind, AdaptationKind::kFeedbackRetime);
    EXPECT_GT(a.amount_s, 0.0);  // commands moved ahead
    EXPECT_NE(a.reason.find("behind the response model"), std::string::npos) << a.reason;
  }
  EXPECT_GT(closed.right_lead_s, 0.0);
  EXPECT_LE(closed.right_lead_s, 0.060 + 1e-9);  // never more than the robot lags
  // Both onsets come out earlier (nearer their affiliates) than without the feedback.
  for (int g = 0; g < 2; ++g) {
    ASSERT_TRUE(open.onsets[static_cast<std::size_t>(g)].onset_s);
    ASSERT_TRUE(closed.onsets[static_cast<std::size_t>(g)].onset_s);
    EXPECT_LT(onsetError(closed, g), onsetError(open, g) - 0.005) << g;
  }
  // The commands the robot got stay in plan-time order and a frame period apart.
  for (std::size_t k = 1; k < closed.frames.size(); ++k) {
    EXPECT_GT(closed.frames[k].plan_time_ns, closed.frames[k - 1].plan_time_ns);
    EXPECT_GT(closed.frames[k].sequence, closed.frames[k - 1].sequence);
  }
}

TEST(RuntimeScheduler, AStalledPreparationIsAMissedOnsetAndTheChunkStillEnds) {
  const Performance r = perform(Robot::kStalls, true);
  expectLifeCycles(r);
  EXPECT_TRUE(r.onsets[0].onset_s);
  EXPECT_TRUE(r.onsets[1].missed);
  EXPECT_FALSE(r.onsets[1].onset_s);
  EXPECT_NE(r.blackboards[1].log()[5].why.find("MISSED"), std::string::npos)
      << r.blackboards[1].log()[5].why;
}

TEST(RuntimeScheduler, ARobotAheadOfItsModelIsLeftAlone) {
  const Performance r = perform(Robot::kRunsAhead, true);
  expectLifeCycles(r);
  EXPECT_TRUE(r.adaptations.empty());  // earliness is the calibrated entry bias's to place
  EXPECT_EQ(r.right_lead_s, 0.0);
  ASSERT_TRUE(r.onsets[0].onset_s);
  EXPECT_LT(onsetError(r, 0), 0.0);
}

// Measurements that are not numbers change nothing they could corrupt: no correction is made
// from them, the frames stay finite and in order, the onset they hide is missed, and every chunk
// still ends.
TEST(RuntimeScheduler, ANaNMeasurementIsNeitherACorrectionNorAnOnset) {
  const Performance r = perform(Robot::kGarbled, true);
  expectLifeCycles(r);
  EXPECT_TRUE(r.adaptations.empty());
  EXPECT_TRUE(std::isfinite(r.right_lead_s));
  EXPECT_TRUE(r.onsets[1].missed);
  for (const auto& f : r.frames)
    for (const auto& a : f.arm) EXPECT_TRUE(a.p_WH.allFinite());
}

TEST(RuntimeScheduler, RefusesAConfigOutOfRange) {
  RuntimeConfig rc;
  rc.frame_lead_s = rc.frame_period_s;  // less than the two periods the target needs
  EXPECT_THROW(RuntimeScheduler(planned().plan, planned().forward, rc), std::invalid_argument);
}

}  // namespace
}  // namespace coverbal::scheduler
