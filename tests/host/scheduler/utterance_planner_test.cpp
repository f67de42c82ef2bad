#include "host/scheduler/utterance_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "host/murml/parser.hpp"
#include "host/scheduler/calibration.hpp"
#include "host/speech/espeak_synthesizer.hpp"
#include "host/speech/speech_source.hpp"
#include "shared/util/json.hpp"

namespace coverbal::scheduler {
namespace {

struct Fixture {
  config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  ForwardCalibration calibration =
      loadCalibration(simCalibrationPath(config::referenceHardwarePath()));
  // The reference robot's calibrated figures without its response model: the constant lead and
  // rest allowance place the onsets (the planner's path where no model was identified).
  PlannerConfig scalar() const {
    PlannerConfig c;
    applyCalibration(calibration, c.forward);
    c.forward.servo = {};
    return c;
  }
  // With the response model: each onset where the model predicts the executed wrist enters.
  PlannerConfig predicted() const {
    PlannerConfig c;
    applyCalibration(calibration, c.forward);
    return c;
  }
};

murml::Utterance parseUtterance(const std::string& xml) {
  murml::ParseResult r = murml::parse(xml, "test.murml");
  for (const auto& d : r.diagnostics) ADD_FAILURE() << d.str();
  EXPECT_TRUE(r.ok());
  return r.document->utterances.at(0);
}

// The paper's Fig. 3 gesture, at a location the right arm reaches (the original's
// "LocShoulder LocCenterLeft LocStretched" lies beyond it: see ReportsWhatTheArmCannotReach).
const char* kBathroom = R"XML(<definition><utterance>
  <specification>The bathroom is <time id="t1"/> over there. <time id="t2"/></specification>
  <behaviorspec><gesture id="g1" scope="hand">
    <affiliate onset="t1" end="t2" focus="there"/>
    <constraints><parallel>
      <static slot="HandShape" value="BSflat (FBround all o)"/>
      <static slot="ExtFingerOrientation" value="DirA"/>
      <static slot="PalmOrientation" value="DirR"/>
      <static slot="HandLocation" value="LocChest LocCenterRight LocNorm"/>
    </parallel></constraints>
  </gesture></behaviorspec></utterance></definition>)XML";

// The affiliate is the very first word: no preparation can make it without delaying speech.
const char* kFirstWord = R"XML(<definition><utterance>
  <specification><time id="t1"/> There <time id="t2"/> is the door.</specification>
  <behaviorspec><gesture id="g1" scope="right_arm">
    <affiliate onset="t1" end="t2"/>
    <constraints><parallel>
      <static slot="HandShape" value="BSifinger"/>
      <static slot="ExtFingerOrientation" value="1000 -300 0" mode="pointTo"/>
    </parallel></constraints>
  </gesture></behaviorspec></utterance></definition>)XML";

TEST(UtterancePlanner, StrokeOnAffiliateOnThePlannedTimeline) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.scalar());
  const murml::Utterance u = parseUtterance(kBathroom);
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_EQ(p.gestures.size(), 1u);
  const auto& g = p.gestures[0];
  const speech::Marker* t1 = p.speech.findMarker("t1");
  ASSERT_NE(t1, nullptr);
  EXPECT_NEAR(g.phases.stroke_start_s, t1->time_ms / 1000.0, 1e-3);
  EXPECT_NEAR(g.phases.affiliate_onset_s, t1->time_ms / 1000.0, 1e-3);
  EXPECT_GE(g.phases.preparation_start_s - g.command_lead_s, -1e-9);
  EXPECT_GT(g.command_lead_s, 0.0);
  EXPECT_FALSE(p.frames.empty());
  EXPECT_TRUE(p.sampling.within_tolerance);
  // The frames reach the stroke start pose by the (command-time) stroke onset, a posture's
  // rest-arrival allowance later; the posture is held where the target's IK holds the wrist for
  // its hand orientation, within a few cm of where it was asked.
  motor::PlanSample s, held;
  const double onset_c = g.phases.stroke_start_s - g.command_lead_s;
  p.motion.evaluate(onset_c + planner.forwardModel().config().rest_arrival_early_s + 1e-3, s);
  p.motion.evaluate(onset_c + g.arrival_s, held);
  EXPECT_TRUE(s.arm[1].active);
  EXPECT_LT((s.arm[1].p_WH - held.arm[1].p_WH).norm(), planner.config().onset_radius_m);
  EXPECT_LT((held.arm[1].p_WH - *g.form.p_start_W[1]).norm(), 0.03);
  // The timeline is valid JSON with the chunk's life cycle.
  const json::Value tl = json::parse(UtterancePlanner::timelineJson(p), "timeline.json");
  EXPECT_EQ(tl.at("chunks").asArray().size(), p.chunks.size());
  EXPECT_EQ(tl.at("chunks").asArray()[0].at("states").asArray().back().at("state").asString(),
            "Done");
}

// The stroke onset is the time the planned wrist comes within the onset radius of its stroke
// start (what the executed onset measures on the robot): on the affiliate to the ms, for a
// posture (the preparation arrives at rest, arrival_s later) as for a moving stroke (entered at
// speed: a few ms).
TEST(UtterancePlanner, PlannedWristReachesTheStrokeStartAtTheOnset) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.scalar());
  for (const char* xml : {kBathroom, kFirstWord}) {
    const murml::Utterance u = parseUtterance(xml);
    const PlannedUtterance p =
        planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
    ASSERT_EQ(p.gestures.size(), 1u);
    const auto& g = p.gestures[0];
    EXPECT_GT(g.arrival_s, 0.02);  // a posture: the last centimetre takes a while
    const double onset_c = g.phases.stroke_start_s - g.command_lead_s;
    motor::PlanSample at;
    p.motion.evaluate(onset_c + g.arrival_s, at);
    ASSERT_TRUE(at.arm[1].active);
    double entry = -1.0;
    for (double t = g.phases.preparation_start_s - g.command_lead_s; t <= onset_c + g.arrival_s;
         t += 1e-4) {
      motor::PlanSample s;
      p.motion.evaluate(t, s);
      if ((s.arm[1].p_WH - at.arm[1].p_WH).norm() <= planner.config().onset_radius_m) {
        entry = t;
        break;
      }
    }
    // A posture's preparation comes to rest in it: the plant's wrist enters the radius earlier
    // than the command does, so the plan enters that much after the onset.
    EXPECT_NEAR(entry, onset_c + planner.forwardModel().config().rest_arrival_early_s, 1e-3);
  }
}

// With the robot's response model the onset goes where the model predicts the executed wrist
// enters the onset radius (plus the calibrated entry bias of the kind of arrival), on each
// gesture's own planned motion: checked here by running the model over the planned wrist.
TEST(UtterancePlanner, PredictedEntryIsOnTheOnset) {
  Fixture f;
  ASSERT_TRUE(f.calibration.servo.valid());
  const PlannerConfig config = f.predicted();
  UtterancePlanner planner(f.robot, f.hw, config);
  const char* kStroke = R"XML(<definition><utterance>
    <specification>This is <time id="t1"/> really <time id="t2"/> important.</specification>
    <behaviorspec><gesture id="g1" scope="right_arm">
      <affiliate onset="t1" end="t2"/>
      <constraints><parallel>
        <static slot="HandShape" value="BSfist"/>
        <dynamic slot="HandLocation"><dynamicElement type="linear">
          <value type="start" name="LocChest LocCenterRight LocNorm"/>
          <value type="direction" name="DirD"/><value type="distance" name="10"/>
        </dynamicElement></dynamic>
      </parallel></constraints>
    </gesture></behaviorspec></utterance></definition>)XML";
  for (const char* xml : {kBathroom, kStroke}) {
    const murml::Utterance u = parseUtterance(xml);
    const PlannedUtterance p =
        planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
    ASSERT_EQ(p.gestures.size(), 1u);
    const auto& g = p.gestures[0];
    const double onset_c = g.phases.stroke_start_s - g.command_lead_s;
    motor::PlanSample at;
    p.motion.evaluate(onset_c + g.arrival_s, at);
    ASSERT_TRUE(at.arm[1].active);
    const ServoModel& m = config.forward.servo;
    const double from = g.phases.preparation_start_s - g.command_lead_s;
    const double t0 = from - 0.5;
    // The response model runs on the wrist the target commands for the plan (its IK and joint
    // limiter, MotorPlanner::trackedWrists at the control period), sampled at the model's step.
    const double dt = 1.0 / f.hw.control_rate_hz;
    motor::MotorPlanner::TrackedWrists commanded;
    planner.motorPlanner().trackedWrists(p.motion, onset_c + g.arrival_s + 0.6, dt, commanded);
    std::vector<Eigen::Vector3d> x;
    for (double t = t0; t <= onset_c + g.arrival_s + 0.5; t += m.dt_s)
      x.push_back(commanded.at(1, t));
    const auto entry = predictedEntry(m, x, t0, from, at.arm[1].p_WH, config.onset_radius_m);
    ASSERT_TRUE(entry);
    const double bias =
        g.arrives_at_rest ? config.forward.entry_bias_rest_s : config.forward.entry_bias_moving_s;
    EXPECT_NEAR(*entry + bias, g.phases.stroke_start_s, 1e-3) << g.id;
  }
}

// A posture's arrival (its stroke start after the onset, arrival_s) can push its hold's end
// past the planned one; the retraction then keeps the duration the joints' limits gave it and
// ends that much later, instead of being squeezed into what is left.
TEST(UtterancePlanner, ARetractionKeepsItsDurationWhenTheArrivalPushesTheHold) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.predicted());
  for (const char* xml : {kBathroom, kFirstWord}) {
    const murml::Utterance u = parseUtterance(xml);
    const PlannedUtterance p =
        planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
    ASSERT_EQ(p.gestures.size(), 1u);
    const PlannedGesture& g = p.gestures[0];
    ASSERT_TRUE(g.phases.retracts);
    const motor::LocalMotorProgram* retraction = nullptr;
    for (const motor::LocalMotorProgram& l :
         p.motion.arm(model::Side::kRight).programs(motor::Channel::kPosition))
      if (l.phase == motor::Phase::kRetraction) retraction = &l;
    ASSERT_NE(retraction, nullptr);
    EXPECT_NEAR(retraction->end() - retraction->start(),
                g.phases.retraction_end_s - g.phases.hold_end_s, 1e-9)
        << g.id << " (arrival " << g.arrival_s << " s)";
  }
}

// Two right-arm postures at the given locations in consecutive short chunks, one on each chunk's
// second word.
std::string twoPostures(const std::string& first, const std::string& second) {
  return R"XML(<definition><utterance>
    <specification>Put it <time id="a1"/> here <time id="a2"/> now, <time id="cb" chunkborder="true"/> and <time id="b1"/> there <time id="b2"/> too.</specification>
    <behaviorspec>
      <gesture id="g1" scope="right_arm"><affiliate onset="a1" end="a2"/>
        <constraints><parallel><static slot="HandShape" value="BSflat"/>
          <static slot="HandLocation" value=")XML" +
         first + R"XML("/>
        </parallel></constraints></gesture>
      <gesture id="g2" scope="right_arm"><affiliate onset="b1" end="b2"/>
        <constraints><parallel><static slot="HandShape" value="BSflat"/>
          <static slot="HandLocation" value=")XML" +
         second + R"XML("/>
        </parallel></constraints></gesture>
    </behaviorspec></utterance></definition>)XML";
}

// A pointing posture moved nearer still points at its referent: its extended fingers aim from
// the moved wrist at the pointTo target (they were aimed from where it was asked).
TEST(UtterancePlanner, ANearerPointingPostureStillPointsAtItsReferent) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.predicted());
  std::string xml =
      twoPostures("LocShoulder LocPeripheryRight LocFar", "LocBelt LocCenterRight LocNorm");
  const std::string second = R"(value="LocBelt LocCenterRight LocNorm"/>)";
  const auto at = xml.find(second);
  ASSERT_NE(at, std::string::npos);
  xml.insert(at + second.size(),
             R"(<static slot="ExtFingerOrientation" value="1000 -800 -200" mode="pointTo"/>)");
  const murml::Utterance u = parseUtterance(xml);
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_EQ(p.gestures.size(), 2u);
  bool nearer = false;
  for (const auto& a : p.timing.adaptations)
    nearer |= a.kind == AdaptationKind::kNearerPosture && a.chunk == p.gestures[1].chunk;
  ASSERT_TRUE(nearer) << "the case needs the nearer posture";
  const GestureForm& form = p.gestures[1].form;
  ASSERT_TRUE(form.point_target_W);
  ASSERT_EQ(form.spec.arms.size(), 1u);
  const motor::ArmMovement& arm = form.spec.arms.front();
  const Eigen::Vector3d aim = (*form.point_target_W - arm.p_WH_start).normalized();
  EXPECT_GT(arm.orientation.ext_finger_W.normalized().dot(aim), std::cos(1e-6));
}

// Two postures of one arm far apart in consecutive short chunks: after the first word speech
// may wait only 0.3 s, the hold and a faster preparation do not make up the rest, so the second
// posture moves nearer to the first (reported; only as far as the arm can still make it), and
// its stroke stays on its word.
TEST(UtterancePlanner, ANearerPostureIsTheLastResortBeforeALateStroke) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.predicted());
  const murml::Utterance u = parseUtterance(
      twoPostures("LocShoulder LocPeripheryRight LocFar", "LocBelt LocCenterRight LocNorm"));
  const speech::Utterance audio = speech::synthesize(UtterancePlanner::speechInput(u));
  const PlannedUtterance p = planner.plan(u, audio);
  ASSERT_EQ(p.gestures.size(), 2u);
  bool nearer = false;
  for (const auto& a : p.timing.adaptations) {
    EXPECT_NE(a.kind, AdaptationKind::kLateStroke) << a.reason;
    nearer |= a.kind == AdaptationKind::kNearerPosture && a.chunk == p.gestures[1].chunk;
  }
  EXPECT_TRUE(nearer);
  for (std::size_t c = 1; c < p.timing.chunks.size(); ++c)
    EXPECT_LE(p.timing.chunks[c].pause_before_s, 0.30 + 1e-9);
  const auto& g1 = p.gestures[0];
  const auto& g2 = p.gestures[1];
  EXPECT_NEAR(g2.phases.stroke_start_s, g2.phases.affiliate_onset_s, 1e-9);
  // Unbounded, the posture stays where it was asked, farther from the first.
  PlannerConfig unbounded = f.predicted();
  unbounded.max_speech_pause_s = 1e9;
  UtterancePlanner patient(f.robot, f.hw, unbounded);
  const PlannedUtterance q = patient.plan(u, audio);
  ASSERT_EQ(q.gestures.size(), 2u);
  const double near_m = (*g2.form.p_start_W[1] - *g1.form.p_end_W[1]).norm();
  const double far_m = (*q.gestures[1].form.p_start_W[1] - *q.gestures[0].form.p_end_W[1]).norm();
  EXPECT_LT(near_m, far_m - 0.05);
  EXPECT_GT(near_m, 0.2 * far_m);  // still recognisably apart
}

// Two postures of one arm in consecutive short chunks, the first's hold cut for the transition
// into the second. As planned by default, that transition starts before the hand has come to
// rest in the first posture (its motor program's stroke begins arrival_s after the onset);
// with PlannerConfig::hold_arm_through_arrival it starts only once that stroke has ended.
TEST(UtterancePlanner, HoldingTheArmThroughItsArrivalHandsItOverOnlyAfterTheStroke) {
  Fixture f;
  const murml::Utterance u = parseUtterance(
      twoPostures("LocShoulder LocPeripheryRight LocFar", "LocBelt LocCenterRight LocNorm"));
  const speech::Utterance audio = speech::synthesize(UtterancePlanner::speechInput(u));
  // How far the hand-over comes before the first gesture's program stroke ends (s; > 0: it cuts
  // the hand's way into the posture short).
  auto cut = [](const PlannedUtterance& p) {
    const auto& g0 = p.gestures.at(0);
    return g0.phases.stroke_end_s + g0.arrival_s - p.gestures.at(1).phases.preparation_start_s;
  };
  const PlannedUtterance handed = UtterancePlanner(f.robot, f.hw, f.predicted()).plan(u, audio);
  ASSERT_EQ(handed.gestures.size(), 2u);
  ASSERT_TRUE(handed.gestures[1].phases.from_previous);
  EXPECT_GT(handed.gestures[0].arrival_s, 0.05) << "a posture: the hand comes to rest after";
  EXPECT_GT(cut(handed), 0.05) << "the case needs a hand-over inside the arrival";
  PlannerConfig holding = f.predicted();
  holding.hold_arm_through_arrival = true;
  const PlannedUtterance held = UtterancePlanner(f.robot, f.hw, holding).plan(u, audio);
  ASSERT_EQ(held.gestures.size(), 2u);
  EXPECT_LE(cut(held), 2e-3);
  // The first posture keeps its onset; the second's lack is made up by its adaptations, all
  // reported, the pause after the first word within its bound.
  EXPECT_NEAR(held.gestures[0].phases.stroke_start_s, held.gestures[0].phases.affiliate_onset_s,
              1e-9);
  for (std::size_t c = 1; c < held.timing.chunks.size(); ++c)
    EXPECT_LE(held.timing.chunks[c].pause_before_s, 0.30 + 1e-9);
}

// Between these two postures every point on the straight way nearer lies too close to the
// shoulder or in self-collision (a nearer posture there was not taken, and the stroke came
// late). The nearer posture at that fraction of the arm's joint path is one the arm can make: it
// is taken, reported as such, the stroke is on its word and the posture itself is reachable.
TEST(UtterancePlanner, ANearerPostureTheStraightWayCannotMakeIsTakenAlongTheJointPath) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.predicted());
  const murml::Utterance u = parseUtterance(
      twoPostures("LocUpperChest LocPeripheryRight LocFar", "LocBelt LocCCenterLeft LocNear"));
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_EQ(p.gestures.size(), 2u);
  bool late = false, along_joints = false;
  for (const auto& a : p.timing.adaptations) {
    late |= a.kind == AdaptationKind::kLateStroke;
    along_joints |= a.kind == AdaptationKind::kNearerPosture &&
                    a.reason.find("of its joint path") != std::string::npos;
  }
  EXPECT_FALSE(late);
  EXPECT_TRUE(along_joints);
  EXPECT_NEAR(p.gestures[1].phases.stroke_start_s, p.gestures[1].phases.affiliate_onset_s, 1e-9);
  for (const auto& issue : p.motion.report().infeasible)
    EXPECT_NE(issue.gesture, "g2") << issue.reason << " (the posture itself, not its way there)";
}

TEST(UtterancePlanner, AffiliateOnFirstWordDelaysSpeech) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw);
  const murml::Utterance u = parseUtterance(kFirstWord);
  const speech::Utterance audio = speech::synthesize(UtterancePlanner::speechInput(u));
  const double t1_before = audio.findMarker("t1")->time_ms / 1000.0;
  const PlannedUtterance p = planner.plan(u, audio);
  ASSERT_EQ(p.gestures.size(), 1u);
  ASSERT_FALSE(p.timing.adaptations.empty());
  EXPECT_EQ(p.timing.adaptations[0].kind, AdaptationKind::kSpeechDelay);
  const double pause = p.timing.total_pause_s;
  EXPECT_GT(pause, 0.1);
  // The speech moved by exactly the pause (to the sample), and the stroke is on the word.
  EXPECT_NEAR(p.speech.findMarker("t1")->time_ms / 1000.0, t1_before + pause,
              1.0 / audio.sample_rate_hz + 1e-9);
  EXPECT_NEAR(p.gestures[0].phases.stroke_start_s, p.speech.findMarker("t1")->time_ms / 1000.0,
              1e-3);
  EXPECT_NEAR(p.gestures[0].phases.preparation_start_s - p.gestures[0].command_lead_s, 0.0, 1e-9);
  EXPECT_TRUE(p.gestures[0].form.deictic);
  EXPECT_TRUE(p.gestures[0].form.spec.gaze.has_value());  // the head looks at the target
}

TEST(UtterancePlanner, WithoutForwardModelNoCommandLead) {
  Fixture f;
  PlannerConfig cfg;
  cfg.use_forward_model = false;
  UtterancePlanner planner(f.robot, f.hw, cfg);
  const murml::Utterance u = parseUtterance(kBathroom);
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_EQ(p.gestures.size(), 1u);
  EXPECT_EQ(p.gestures[0].command_lead_s, 0.0);
  EXPECT_NEAR(p.gestures[0].phases.stroke_start_s, p.speech.findMarker("t1")->time_ms / 1000.0,
              1e-3);
}

TEST(UtterancePlanner, ReportsWhatTheArmCannotReach) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw);
  std::string xml = kBathroom;
  xml.replace(xml.find("LocChest LocCenterRight LocNorm"), 31,
              "LocShoulder LocCenterLeft LocStretched");
  const murml::Utterance u = parseUtterance(xml);
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_FALSE(p.motion.report().infeasible.empty());
  bool reported = false;
  for (const auto& w : p.warnings)
    reported |= w.find("projected to the nearest reachable pose") != std::string::npos;
  EXPECT_TRUE(reported);
}

// The frames are sampled beside the feasibility check (on the planner's second thread), from the
// plan before the check changes it, and again where the check projects poses: either way they are
// the frames of the final plan, bit for bit, as sampling it afresh on this thread gives.
TEST(UtterancePlanner, FramesAreThoseOfTheFinalPlan) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw);
  std::string beyond = kBathroom;  // a linear stroke out to where the arm cannot reach
  beyond.replace(
      beyond.find(R"(<static slot="HandLocation" value="LocChest LocCenterRight LocNorm"/>)"),
      std::string(R"(<static slot="HandLocation" value="LocChest LocCenterRight LocNorm"/>)")
          .size(),
      R"(<dynamic slot="HandLocation"><dynamicElement type="linear">
        <value type="start" name="LocChest LocCenterRight LocNorm"/>
        <value type="end" name="LocShoulder LocCenterLeft LocStretched"/>
      </dynamicElement></dynamic>)");
  bool projected = false;
  for (const std::string& xml : {std::string(kBathroom), beyond}) {
    const murml::Utterance u = parseUtterance(xml);
    const PlannedUtterance p =
        planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
    projected = projected || p.motion.projected();
    motor::SamplingReport report;
    const std::vector<frames::TaskFrame> again =
        motor::FrameSampler::sample(p.motion, planner.config().sampling, report);
    ASSERT_EQ(p.frames.size(), again.size());
    EXPECT_EQ(p.sampling.samples, report.samples);
    EXPECT_EQ(p.sampling.worst.position_m, report.worst.position_m);
    for (std::size_t i = 0; i < again.size(); ++i) {
      EXPECT_EQ(p.frames[i].plan_time_ns, again[i].plan_time_ns) << i;
      for (int a = 0; a < 2; ++a) {
        EXPECT_EQ(p.frames[i].arm[a].active, again[i].arm[a].active) << i;
        EXPECT_TRUE(p.frames[i].arm[a].p_WH == again[i].arm[a].p_WH) << i;
        EXPECT_TRUE(p.frames[i].arm[a].R_WH.coeffs() == again[i].arm[a].R_WH.coeffs()) << i;
      }
    }
  }
  EXPECT_TRUE(projected) << "no plan with projected poses: the re-sampling is not exercised";
}

TEST(UtterancePlanner, UnknownAffiliateIsAnError) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw);
  murml::Utterance u = parseUtterance(kBathroom);
  u.gestures[0].affiliate->onset = "t9";
  speech::Utterance audio = speech::synthesize(UtterancePlanner::speechInput(u));
  EXPECT_THROW(planner.plan(u, audio), std::runtime_error);
}

// ACE's gesture-only utterances (the corpus's .us files): no <specification>, absolute
// <timing onset end> in seconds. A short, slow linear stroke (within every joint's limits at the
// author's duration, so the stroke fit leaves it) and a posture held over its timing.
const char* kGestureOnly = R"XML(<definition><utterance><behaviorspec>
  <gesture id="lift" scope="right_arm">
    <timing onset="1.5" end="3.0"/>
    <constraints><parallel>
      <static slot="HandShape" value="BSflat"/>
      <dynamic slot="HandLocation"><dynamicElement type="linear">
        <value type="start" name="LocChest LocCenterRight LocNorm"/>
        <value type="end" name="LocUpperChest LocCenterRight LocNorm"/>
      </dynamicElement></dynamic>
    </parallel></constraints>
  </gesture></behaviorspec>
  <behaviorspec><gesture id="rest_left" scope="left_arm">
    <timing onset="3.5" end="4.5"/>
    <constraints><parallel>
      <static slot="HandShape" value="BSfist"/>
      <static slot="HandLocation" value="LocChest LocCenterLeft LocNorm"/>
    </parallel></constraints>
  </gesture></behaviorspec></utterance></definition>)XML";

TEST(UtterancePlanner, GestureOnlyUtteranceSpansItsTimingWithoutSpeech) {
  Fixture f;
  PlannerConfig c = f.predicted();
  c.fit_strokes = false;  // the author's timing as given (the fit is checked below)
  UtterancePlanner planner(f.robot, f.hw, c);
  const murml::Utterance u = parseUtterance(kGestureOnly);
  const speech::SpeechInput in = UtterancePlanner::speechInput(u);
  EXPECT_FALSE(speech::hasWords(in));
  const PlannedUtterance p = planner.plan(u, speech::speak(in, {}));
  EXPECT_TRUE(p.speech.words.empty());
  EXPECT_TRUE(p.speech.pcm.empty());
  ASSERT_EQ(p.gestures.size(), 2u);
  const PlannedGesture& lift = p.gestures[0];
  const PlannedGesture& left = p.gestures[1];
  EXPECT_EQ(lift.onset_goal, OnsetGoal::kTiming);
  // A preparation from rest fits before 1.5 s: no delay, the stroke spans the author's timing
  // (its end honoured, not the amplitude law's duration).
  EXPECT_NEAR(p.timing.total_pause_s, 0.0, 1e-9);
  EXPECT_NEAR(lift.phases.stroke_start_s, 1.5, 1e-9);
  EXPECT_NEAR(lift.phases.stroke_end_s, 3.0, 1e-9);
  // The posture is held over its timing.
  EXPECT_NEAR(left.phases.stroke_start_s, 3.5, 1e-9);
  EXPECT_NEAR(left.phases.hold_end_s, 4.5, 1e-9);
  EXPECT_GT(p.end_s, 4.5);

  // With the stroke fit, the author's duration is what the fit starts from; where it lengthens
  // the stroke it reports the new end against the timing's.
  UtterancePlanner fitting(f.robot, f.hw, f.predicted());
  const PlannedUtterance q = fitting.plan(u, speech::speak(in, {}));
  const PlannedGesture& fitted = q.gestures.at(0);
  EXPECT_NEAR(fitted.phases.stroke_start_s, 1.5, 1e-9);
  double added_s = 0.0;
  for (const Adaptation& a : q.timing.adaptations)
    if (a.kind == AdaptationKind::kSlowerStroke) {
      added_s += a.amount_s;
      EXPECT_NE(a.reason.find("from 1.500 s"), std::string::npos) << a.reason;
      EXPECT_NE(a.reason.find("after its <timing> end"), std::string::npos) << a.reason;
    }
  EXPECT_NEAR(fitted.phases.stroke_end_s, 3.0 + added_s, 1e-9);
}

TEST(UtterancePlanner, GestureOnlyUtteranceStartsLaterWhenItsFirstPreparationCannotFit) {
  Fixture f;
  PlannerConfig c = f.predicted();
  c.fit_strokes = false;
  UtterancePlanner planner(f.robot, f.hw, c);
  std::string xml = kGestureOnly;
  xml.replace(xml.find("onset=\"1.5\" end=\"3.0\""), 21, "onset=\"0.2\" end=\"1.7\"");
  xml.replace(xml.find("onset=\"3.5\" end=\"4.5\""), 21, "onset=\"2.2\" end=\"3.2\"");
  const murml::Utterance u = parseUtterance(xml);
  const PlannedUtterance p = planner.plan(u, speech::speak(UtterancePlanner::speechInput(u), {}));
  ASSERT_EQ(p.gestures.size(), 2u);
  // The whole utterance waits for the first preparation (as speech waits before its first word):
  // every author's time keeps its place relative to the others, and nothing is late.
  const double d = p.timing.total_pause_s;
  EXPECT_GT(d, 0.1);
  EXPECT_NEAR(p.gestures[0].phases.stroke_start_s, 0.2 + d, 1e-9);
  EXPECT_NEAR(p.gestures[0].phases.stroke_end_s, 1.7 + d, 1e-9);
  EXPECT_NEAR(p.gestures[1].phases.stroke_start_s, 2.2 + d, 1e-9);
  bool delayed = false;
  for (const Adaptation& a : p.timing.adaptations) {
    EXPECT_NE(a.kind, AdaptationKind::kLateStroke) << a.reason;
    if (a.kind == AdaptationKind::kSpeechDelay) {
      delayed = true;
      EXPECT_NE(a.reason.find("the utterance starts later"), std::string::npos) << a.reason;
    }
  }
  EXPECT_TRUE(delayed);
}

TEST(UtterancePlanner, ABareGestureStartsItsStrokeAsSoonAsItIsPrepared) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.predicted());
  // murml-description (the ASAP lexicon's form): no speech, no timing, no id.
  murml::ParseResult r = murml::parse(
      R"XML(<murml-description xmlns="http://www.techfak.uni-bielefeld.de/ags/soa/murml">
        <parallel><static slot="HandShape" value="BSfist"/>
        <static slot="HandLocation" value="LocChest LocCenterRight LocNorm"/></parallel>
      </murml-description>)XML",
      "dir/bare_fist.xml");
  ASSERT_TRUE(r.ok());
  const murml::Utterance& u = r.document->utterances.at(0);
  EXPECT_EQ(u.gestures.at(0).id, "bare_fist");  // named after its file
  const PlannedUtterance p = planner.plan(u, speech::speak(UtterancePlanner::speechInput(u), {}));
  ASSERT_EQ(p.gestures.size(), 1u);
  const PlannedGesture& g = p.gestures[0];
  EXPECT_EQ(g.onset_goal, OnsetGoal::kNone);
  // Its onset is where its preparation from rest ends (no adaptation: nothing asked for more).
  EXPECT_NEAR(g.phases.stroke_start_s - g.phases.preparation_start_s, g.preparation_s, 1e-9);
  EXPECT_NEAR(g.phases.preparation_start_s, g.command_lead_s, 1e-6);
  for (const Adaptation& a : p.timing.adaptations)
    EXPECT_NE(a.kind, AdaptationKind::kLateStroke) << a.reason;
  bool warned = false;
  for (const auto& w : p.warnings)
    warned |= w.find("its stroke starts as soon as its preparation allows") != std::string::npos;
  EXPECT_TRUE(warned);
}

// The same posture twice in a row: the hand is in the second one's stroke start before its
// preparation begins, so there is nothing to arrive. (The arrival search once chased it along
// the plan: a 5 s utterance planned 2251 s long, and `perform` simulated all of it.)
TEST(UtterancePlanner, TheSamePostureTwiceHasNothingToArriveAndEndsWithItsSpeech) {
  Fixture f;
  UtterancePlanner planner(f.robot, f.hw, f.predicted());
  const std::string posture = R"XML(<constraints><parallel>
      <static slot="HandShape" value="BSflat"/>
      <static slot="HandLocation" value="LocChest LocCenterRight LocNorm"/>
    </parallel></constraints>)XML";
  const murml::Utterance u = parseUtterance(
      "<definition><utterance><specification>It is <time id=\"t1\"/> this big. <time id=\"t2\"/> "
      "And <time id=\"t3\"/> this.</specification><behaviorspec><gesture id=\"a\" "
      "scope=\"right_arm\"><affiliate onset=\"t1\" end=\"t2\"/>" +
      posture +
      "</gesture></behaviorspec><behaviorspec><gesture id=\"b\" scope=\"right_arm\">"
      "<affiliate onset=\"t3\"/>" +
      posture + "</gesture></behaviorspec></utterance></definition>");
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_EQ(p.gestures.size(), 2u);
  for (const PlannedGesture& g : p.gestures) EXPECT_LE(g.arrival_s, 1.0) << g.id;
  EXPECT_EQ(p.gestures[1].arrival_s, 0.0);
  EXPECT_LT(p.end_s, p.speech.durationMs() / 1000.0 + 3.0);
}

// BML 1.0 (issue 22 item 2): sync references drive the schedule — to the speech's sync points
// and start, to absolute seconds, and to other behaviours (in dependency order, with offsets).
TEST(UtterancePlanner, BmlSyncReferencesDriveTheSchedule) {
  Fixture f;
  PlannerConfig c = f.predicted();
  c.fit_strokes = false;
  UtterancePlanner planner(f.robot, f.hw, c);
  murml::ParseResult r = murml::parse(
      R"XML(<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="b1">
        <speech id="s1"><text>Put the cup <sync id="t1"/> over there, <sync id="t2"/> next to
          the plate.</text></speech>
        <head id="nod1" lexeme="NOD" strokeStart="point1:strokeEnd + 0.25"/>
        <pointing id="point1" target="100 -30 0" strokeStart="s1:t1" strokeEnd="s1:t2"/>
        <gaze id="look1" target="100 0 0" start="s1:start"/>
      </bml>)XML",
      "t.bml");
  for (const auto& d : r.diagnostics) ADD_FAILURE() << d.str();
  ASSERT_TRUE(r.ok());
  const murml::Utterance& u = r.document->utterances.at(0);
  const PlannedUtterance p = planner.plan(u, speech::synthesize(UtterancePlanner::speechInput(u)));
  ASSERT_EQ(p.gestures.size(), 3u);
  auto find = [&](const std::string& id) -> const PlannedGesture& {
    for (const PlannedGesture& g : p.gestures)
      if (g.id == id) return g;
    throw std::runtime_error("no gesture " + id);
  };
  // (The speech's markers after the pauses inserted before them; affiliates shift with them.)
  const double t1 = p.speech.findMarker("t1")->time_ms / 1000.0;
  const double t2 = p.speech.findMarker("t2")->time_ms / 1000.0;
  const double tol = p.timing.total_pause_s + 1e-4;  // the 22.05 kHz sample grid
  const PlannedGesture& point = find("point1");
  EXPECT_EQ(point.onset_goal, OnsetGoal::kAffiliate);
  EXPECT_NEAR(point.phases.affiliate_onset_s, t1, tol);
  EXPECT_NEAR(point.phases.affiliate_end_s, t2, tol);
  EXPECT_TRUE(point.form.deictic);
  // The nod is timed by the pointing's stroke end (a behaviour after it in the file, and after it
  // in the dependency order) plus its offset.
  EXPECT_NEAR(find("nod1").phases.affiliate_onset_s, t2 + 0.25, tol);
  // start="s1:start": the stroke one predicted preparation after the speech's first word.
  EXPECT_GT(find("look1").phases.affiliate_onset_s, p.speech.words.front().time.begin_ms / 1000.0);

  // A reference cycle is an error naming the behaviour.
  murml::ParseResult cyc = murml::parse(
      R"XML(<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="b2">
        <head id="a" lexeme="NOD" strokeStart="b:strokeEnd"/>
        <head id="b" lexeme="SHAKE" strokeStart="a:strokeEnd"/>
      </bml>)XML",
      "cycle.bml");
  ASSERT_TRUE(cyc.ok());
  const murml::Utterance& cu = cyc.document->utterances.at(0);
  try {
    planner.plan(cu, speech::speak(UtterancePlanner::speechInput(cu), {}));
    ADD_FAILURE() << "a cycle was planned";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cycle.bml:2:9: error: behaviour 'a'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace coverbal::scheduler
