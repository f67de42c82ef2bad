// The run-time scheduler against a scripted robot: one that follows its commands exactly as the
// response model says, one that lags behind it, one that stalls half-way through a preparation
// and one that runs ahead. The robot follows the frames the scheduler hands out (linear between
// them, as delivered a frame lead ahead), so what the feedback corrects is what it moves.
#include "host/scheduler/runtime_scheduler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <optional>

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
  std::unique_ptr<UtterancePlanner> planner;
  explicit Planned(const char* xml = kTwoChunks) {
    PlannerConfig pc;
    pc.forward = forward;
    pc.sampling.strategy = motor::SamplingStrategy::kEveryNth;
    planner = std::make_unique<UtterancePlanner>(robot, hw, pc);
    murml::ParseResult r = murml::parse(xml, "runtime.murml");
    EXPECT_TRUE(r.ok());
    const murml::Utterance& u = r.document->utterances.at(0);
    plan = planner->plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  }
};

const Planned& planned() {
  static const Planned p;
  return p;
}

// One right-arm pointing posture held over a long affiliate, then retracted: the arm stands in
// its hold well before the retraction's first frame is produced.
const char* kHeldPosture = R"XML(<definition><utterance>
  <specification>Please put it <time id="t1"/> over there, on the top shelf beside the window
  and the old clock. <time id="t2"/></specification>
  <behaviorspec>
    <gesture id="g1" scope="right_arm">
      <affiliate onset="t1" end="t2"/>
      <constraints><parallel>
        <static slot="HandShape" value="BSifinger"/>
        <static slot="ExtFingerOrientation" value="1000 -500 0" mode="pointTo"/>
        <static slot="HandLocation" value="LocShoulder LocPeripheryRight LocFar"/>
      </parallel></constraints>
    </gesture>
  </behaviorspec></utterance></definition>)XML";

const Planned& heldPosture() {
  static const Planned p(kHeldPosture);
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

// A robot that reports its joints: the right arm in a configuration other than the one the
// planner settled on for its hold (rest + a shoulder yaw and elbow offset: where a redundant
// arm can be after a tracked gesture). kNaN: the joint state is garbled.
enum class Joints { kNone, kMeasured, kMeasuredNoReplan, kNaN };

struct JointRun {
  std::vector<frames::TaskFrame> frames;
  std::vector<Adaptation> adaptations;
  int replanned = 0;
  std::vector<std::optional<Eigen::Vector3d>> commanded;  // right wrist at `probe` times
};

// probe: the times (given what the run adapted) at which the right wrist's command is read.
using Probe = std::function<std::vector<double>(const std::vector<Adaptation>&)>;

JointRun performWithJoints(Joints joints, const Probe& probe) {
  const Planned& p = heldPosture();
  RuntimeConfig rc;
  rc.feedback = false;
  rc.start_s = -0.5;
  rc.replan_moves = joints != Joints::kMeasuredNoReplan;
  rc.replan_preparations = true;  // the first preparation is decided before any measurement
  RuntimeScheduler s(p.plan, p.forward, rc, &p.planner->motorPlanner());
  const std::vector<double> rest = config::restPose(p.robot, p.hw);
  std::array<model::ArmJoints, 2> q;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < model::kArmDof; ++i)
      q[static_cast<std::size_t>(side)][i] = rest[static_cast<std::size_t>(
          p.robot.arm(static_cast<model::Side>(side)).joint_index[static_cast<std::size_t>(i)])];
  q[1][2] += 1.0;  // shoulder yaw
  q[1][3] -= 0.8;  // elbow
  if (joints == Joints::kNaN) q[1].setConstant(std::nan(""));
  JointRun out;
  frames::TaskFrame held;
  bool have = s.next(held);
  for (double t = rc.start_s; t < p.plan.end_s + 1.0; t += 0.001) {
    if (have) s.revise(held);
    while (have && 1e-9 * static_cast<double>(held.plan_time_ns) - rc.frame_lead_s <= t) {
      out.frames.push_back(held);
      have = s.next(held);
    }
    // The wrists as commanded (what they say does not matter here).
    std::array<Eigen::Vector3d, 2> p_W = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    if (!out.frames.empty()) p_W = {out.frames.back().arm[0].p_WH, out.frames.back().arm[1].p_WH};
    if (joints == Joints::kNone)
      s.observe(t, p_W);
    else
      s.observe(t, p_W, q);
  }
  out.adaptations = s.adaptations();
  out.replanned = s.replannedMoves();
  for (double t : probe(out.adaptations)) out.commanded.push_back(s.commandedWrist(1, t));
  return out;
}

// Joint moves from a standstill are re-planned from the measured joints: the right arm's
// retraction from its hold starts from where the arm really is (lengthened where it would ask
// more of the joints than the planner's limit fraction: PerformRuntime.ARetractionStartsWhere-
// TheArmIs). Its frames differ from the plan's, joined to them exactly at both ends (the same
// pose where it starts, rest where it ends), every other frame unchanged; it is reported.
// Without joints, with re-planning off or with a garbled joint state, the frames are the plan's.
TEST(RuntimeScheduler, AJointMoveIsReplannedFromTheMeasuredJoints) {
  const Planned& p = heldPosture();
  const motor::LocalMotorProgram* retraction = nullptr;
  for (const motor::LocalMotorProgram& l :
       p.plan.motion.arm(model::Side::kRight).programs(motor::Channel::kPosition))
    if (l.phase == motor::Phase::kRetraction && l.jointMove()) retraction = &l;
  ASSERT_NE(retraction, nullptr) << "the plan retracts the right arm in joint space";
  const double t0 = retraction->start(), t1 = retraction->end();
  // Where the re-planned retraction ends: later by what it was lengthened.
  auto lengthened = [](const std::vector<Adaptation>& as) {
    for (const Adaptation& a : as)
      if (a.kind == AdaptationKind::kReplannedFromState) return a.amount_s;
    return 0.0;
  };
  const Probe ends = [&](const std::vector<Adaptation>& as) {
    return std::vector<double>{t0 + 1e-6, t1 + lengthened(as) - 1e-6};
  };
  const JointRun plain = performWithJoints(Joints::kNone, ends);
  const JointRun off = performWithJoints(Joints::kMeasuredNoReplan, ends);
  const JointRun garbled = performWithJoints(Joints::kNaN, ends);
  const JointRun replanned = performWithJoints(Joints::kMeasured, ends);
  EXPECT_EQ(plain.replanned, 0);
  EXPECT_EQ(off.replanned, 0);
  EXPECT_EQ(garbled.replanned, 0);
  EXPECT_GE(replanned.replanned, 1);
  bool reported = false;
  for (const Adaptation& a : replanned.adaptations)
    reported |= a.kind == AdaptationKind::kReplannedFromState &&
                a.reason.find("retraction of g1") != std::string::npos &&
                a.reason.find("measured joints") != std::string::npos &&
                a.reason.find("rad from the planned start configuration") != std::string::npos;
  EXPECT_TRUE(reported);
  const double t1r = t1 + lengthened(replanned.adaptations);

  ASSERT_EQ(off.frames.size(), plain.frames.size());
  ASSERT_EQ(garbled.frames.size(), plain.frames.size());
  ASSERT_GE(replanned.frames.size(), plain.frames.size());
  double differs_m = 0.0;
  // The frames' command time is their stamp (no feedback: no lead).
  for (std::size_t k = 0; k < plain.frames.size(); ++k) {
    const double t = 1e-9 * static_cast<double>(plain.frames[k].plan_time_ns);
    EXPECT_EQ(off.frames[k].arm[1].p_WH, plain.frames[k].arm[1].p_WH) << k;
    EXPECT_EQ(garbled.frames[k].arm[1].p_WH, plain.frames[k].arm[1].p_WH) << k;
    if (replanned.frames[k].plan_time_ns != plain.frames[k].plan_time_ns) {
      // The plain stream's last frame is at the plan's end, off the grid the longer one goes on.
      EXPECT_EQ(k + 1, plain.frames.size()) << "the streams' stamps part at frame " << k;
      continue;
    }
    EXPECT_TRUE(replanned.frames[k].arm[1].p_WH.allFinite());
    const double d = (replanned.frames[k].arm[1].p_WH - plain.frames[k].arm[1].p_WH).norm();
    if (t <= t0 || t >= t1r) {
      EXPECT_EQ(replanned.frames[k].arm[1].p_WH, plain.frames[k].arm[1].p_WH) << "t " << t;
    } else {
      differs_m = std::max(differs_m, d);
      EXPECT_TRUE(replanned.frames[k].arm[1].active) << "commanded till it ends, t " << t;
    }
  }
  EXPECT_GT(differs_m, 0.01) << "the re-planned retraction takes another wrist path";
  ASSERT_EQ(replanned.commanded.size(), 2u);
  ASSERT_TRUE(replanned.commanded[0] && plain.commanded[0]);
  EXPECT_LT((*replanned.commanded[0] - *plain.commanded[0]).norm(), 1e-3) << "where it starts";
  // Where it ends: the plan's rest pose (the plain run's command just before its own end).
  const JointRun plain_end = performWithJoints(Joints::kNone, [&](const std::vector<Adaptation>&) {
    return std::vector<double>{t1 - 1e-6};
  });
  ASSERT_TRUE(replanned.commanded[1] && plain_end.commanded[0]);
  EXPECT_LT((*replanned.commanded[1] - *plain_end.commanded[0]).norm(), 1e-3) << "where it ends";
}

TEST(RuntimeScheduler, RefusesAConfigOutOfRange) {
  RuntimeConfig rc;
  rc.frame_lead_s = rc.frame_period_s;  // less than the two periods the target needs
  EXPECT_THROW(RuntimeScheduler(planned().plan, planned().forward, rc), std::invalid_argument);
}

}  // namespace
}  // namespace coverbal::scheduler
