#include "host/scheduler/chunk_timing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "host/scheduler/blackboard.hpp"
#include "host/scheduler/forward_model.hpp"
#include "shared/config/hardware_config.hpp"

namespace coverbal::scheduler {
namespace {

ChunkTimingInput chunk(double s0, double s1, double a0, double a1, double prep,
                       unsigned eff = kRightArm) {
  ChunkTimingInput c;
  c.speech_start_s = s0;
  c.speech_end_s = s1;
  GestureTimingInput g;
  g.effectors = eff;
  g.affiliate_onset_s = a0;
  g.affiliate_end_s = a1;
  g.stroke_duration_s = 0.3;
  g.preparation_from_rest_s = prep;
  g.preparation_from_previous_s = prep * 0.6;
  g.retraction_s = 0.5;
  c.gesture = g;
  return c;
}

TEST(ChunkTiming, StrokeOnAffiliateWhenPreparationFits) {
  const std::vector<ChunkTimingInput> in = {chunk(0.0, 2.0, 1.2, 1.6, 0.6)};
  const TimingPlan p = planTiming(in, {});
  ASSERT_TRUE(p.chunks[0].gesture);
  const auto& g = *p.chunks[0].gesture;
  EXPECT_NEAR(g.stroke_start_s, 1.2, 1e-12);
  EXPECT_NEAR(g.preparation_start_s, 0.6, 1e-12);
  EXPECT_NEAR(g.hold_end_s, 1.6, 1e-12);  // short stroke (0.3 s) held to the affiliate's end
  EXPECT_NEAR(g.retraction_end_s, 2.1, 1e-12);
  EXPECT_TRUE(p.adaptations.empty());
  EXPECT_EQ(p.total_pause_s, 0.0);
}

TEST(ChunkTiming, StrokeLeadPlacesStrokeBeforeTheWord) {
  TimingConfig cfg;
  cfg.stroke_lead_s = 0.1;
  const std::vector<ChunkTimingInput> in = {chunk(0.0, 2.0, 1.2, 1.6, 0.6)};
  EXPECT_NEAR(planTiming(in, cfg).chunks[0].gesture->stroke_start_s, 1.1, 1e-12);
}

TEST(ChunkTiming, AffiliateOnFirstWordDelaysSpeech) {
  // Affiliate at 0.1 s, preparation 0.7 s: the stroke cannot make it; speech waits 0.6 s.
  const std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.1, 0.4, 0.7),
                                            chunk(1.6, 3.0, 2.2, 2.5, 0.5, kLeftArm)};
  const TimingPlan p = planTiming(in, {});
  ASSERT_EQ(p.adaptations.size(), 1u);
  EXPECT_EQ(p.adaptations[0].kind, AdaptationKind::kSpeechDelay);
  EXPECT_NEAR(p.adaptations[0].amount_s, 0.6, 1e-12);
  EXPECT_NEAR(p.chunks[0].pause_before_s, 0.6, 1e-12);
  EXPECT_NEAR(p.chunks[0].gesture->stroke_start_s, p.chunks[0].gesture->affiliate_onset_s, 1e-12);
  EXPECT_NEAR(p.chunks[0].gesture->affiliate_onset_s, 0.7, 1e-12);
  EXPECT_NEAR(p.chunks[0].gesture->preparation_start_s, 0.0, 1e-12);
  // Every later entry shifts by the same pause.
  EXPECT_NEAR(p.chunks[1].speech_start_s, 2.2, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 2.8, 1e-12);
  EXPECT_NEAR(p.total_pause_s, 0.6, 1e-12);
}

TEST(ChunkTiming, CommandLeadCountsAgainstTheStartOfTheUtterance) {
  TimingConfig cfg;
  cfg.command_lead_s = 0.1;
  // Preparation 0.5 s for a stroke at 0.55 s: commands would start at -0.05 s → 0.05 s delay.
  const std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.55, 0.8, 0.5)};
  const TimingPlan p = planTiming(in, cfg);
  ASSERT_EQ(p.adaptations.size(), 1u);
  EXPECT_NEAR(p.adaptations[0].amount_s, 0.05, 1e-12);
}

TEST(ChunkTiming, EarlyStartIntoPreviousChunk) {
  // Chunk 1's affiliate is its first word; its preparation (0.8 s) reaches back into chunk 0.
  const std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.1, 0.5, kLeftArm),
                                            chunk(1.6, 3.0, 1.7, 2.0, 0.8)};
  const TimingPlan p = planTiming(in, {});
  ASSERT_EQ(p.adaptations.size(), 1u);
  EXPECT_EQ(p.adaptations[0].kind, AdaptationKind::kEarlyStart);
  EXPECT_EQ(p.adaptations[0].chunk, 1);
  EXPECT_NEAR(p.adaptations[0].amount_s, 0.7, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 1.7, 1e-12);
  EXPECT_EQ(p.total_pause_s, 0.0);
  // Without early starts the same input delays speech instead.
  TimingConfig strict;
  strict.allow_early_start = false;
  strict.max_pause_after_first_word_s = std::numeric_limits<double>::infinity();
  const TimingPlan q = planTiming(in, strict);
  ASSERT_EQ(q.adaptations.size(), 1u);
  EXPECT_EQ(q.adaptations[0].kind, AdaptationKind::kSpeechDelay);
  EXPECT_NEAR(q.adaptations[0].amount_s, 0.7, 1e-12);
  // The preparation runs during the chunk's own pause, from its intonation boundary at 1.6 s.
  EXPECT_NEAR(q.chunks[1].gesture->preparation_start_s, 1.6, 1e-12);
  EXPECT_NEAR(q.chunks[1].speech_start_s, 2.3, 1e-12);
}

TEST(ChunkTiming, CoarticulationOnlyWhenTheEffectorIsNeededAgainSoon) {
  // Same arm, next stroke soon after: no time to retract (0.5 s) and prepare from rest (0.6 s).
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.1, 0.6),
                                      chunk(1.5, 3.0, 1.9, 2.2, 0.6)};
  TimingPlan p = planTiming(in, {});
  EXPECT_FALSE(p.chunks[0].gesture->retracts);
  EXPECT_TRUE(p.chunks[1].gesture->from_previous);
  EXPECT_NEAR(p.chunks[0].gesture->retraction_end_s, p.chunks[0].gesture->hold_end_s, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->preparation_start_s, 1.9 - 0.36, 1e-12);
  EXPECT_EQ(p.adaptations.front().kind, AdaptationKind::kTransition);
  // Plenty of time between the gestures: retract to rest.
  in[1] = chunk(1.5, 5.0, 3.5, 3.8, 0.6);
  p = planTiming(in, {});
  EXPECT_TRUE(p.chunks[0].gesture->retracts);
  EXPECT_FALSE(p.chunks[1].gesture->from_previous);
  // The next gesture on the other arm never coarticulates with this one.
  in[1] = chunk(1.5, 3.0, 1.9, 2.2, 0.6, kLeftArm);
  p = planTiming(in, {});
  EXPECT_TRUE(p.chunks[0].gesture->retracts);
  EXPECT_FALSE(p.chunks[1].gesture->from_previous);
}

// After the first word speech waits at most max_pause_after_first_word_s; the gesture gives up
// the rest, in order: the previous gesture's post-stroke hold, a faster preparation, and only
// then the stroke's timing (late, reported). Before the first word speech may wait as needed.
TEST(ChunkTiming, PauseAfterTheFirstWordIsBounded) {
  // Same arm; chunk 1's transition (0.9 s from the previous pose) would need the effector from
  // 1.2 s, but gesture 0 holds its posture to its affiliate's end at 1.5 s.
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.5, 0.6),
                                      chunk(1.5, 3.0, 2.1, 2.4, 1.5)};
  in[1].gesture->fast_preparation_from_previous_s = 0.8;
  // Short of 0.3 s or less: speech waits that long (the hold is not disturbed).
  TimingPlan p = planTiming(in, {});
  EXPECT_NEAR(p.total_pause_s, 0.3, 1e-12);
  EXPECT_NEAR(p.chunks[0].gesture->hold_end_s, 1.5, 1e-12);
  // 1. 0.4 s short: the hold is cut to where the transition must begin (2.1 - 1.0 = 1.1 s, the
  // stroke's end): no pause at all.
  in[1].gesture->preparation_from_previous_s = 1.0;
  p = planTiming(in, {});
  EXPECT_EQ(p.total_pause_s, 0.0);
  EXPECT_NEAR(p.chunks[0].gesture->hold_end_s, 1.1, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 2.1, 1e-12);
  bool shortened = false;
  for (const auto& a : p.adaptations)
    shortened |= a.kind == AdaptationKind::kShortenedHold && a.chunk == 0 &&
                 std::abs(a.amount_s - 0.4) < 1e-12;
  EXPECT_TRUE(shortened);

  // A transition of 1.6 s: the hold gives up all it has (to the stroke's end at 1.1 s: free
  // from 1.1 s, 0.6 s short); the fast preparation (1.2 s) saves 0.4 s; speech waits 0.2 s.
  in[1].gesture->preparation_from_previous_s = 1.6;
  in[1].gesture->fast_preparation_from_previous_s = 1.2;
  p = planTiming(in, {});
  EXPECT_NEAR(p.chunks[0].gesture->hold_end_s, 1.1, 1e-12);
  EXPECT_NEAR(p.chunks[1].pause_before_s, 0.2, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 2.3, 1e-12);  // on its (shifted) affiliate
  EXPECT_NEAR(p.chunks[1].gesture->affiliate_onset_s, 2.3, 1e-12);

  // 2.4 s even at the fast limits: the pause stops at the bound, the stroke is late by the rest.
  in[1].gesture->preparation_from_previous_s = 2.6;
  in[1].gesture->fast_preparation_from_previous_s = 2.4;
  p = planTiming(in, {});
  EXPECT_NEAR(p.chunks[1].pause_before_s, 0.30, 1e-12);
  const auto& g = *p.chunks[1].gesture;
  EXPECT_NEAR(g.affiliate_onset_s, 2.4, 1e-12);
  EXPECT_NEAR(g.stroke_start_s, 1.1 + 2.4, 1e-12);  // from where the effector is free
  bool late = false;
  for (const auto& a : p.adaptations)
    late |= a.kind == AdaptationKind::kLateStroke && std::abs(a.amount_s - 1.1) < 1e-12;
  EXPECT_TRUE(late);
  // Unbounded, speech waits for all of it and the gesture gives up nothing.
  TimingConfig unbounded;
  unbounded.max_pause_after_first_word_s = std::numeric_limits<double>::infinity();
  p = planTiming(in, unbounded);
  EXPECT_NEAR(p.chunks[1].pause_before_s, 2.0, 1e-12);
  EXPECT_NEAR(p.chunks[0].gesture->hold_end_s, 1.5, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, p.chunks[1].gesture->affiliate_onset_s, 1e-12);

  // Before the first word there is no bound: the robot lifts its arm before it speaks.
  const std::vector<ChunkTimingInput> first = {chunk(0.0, 1.5, 0.2, 0.5, 1.0)};
  p = planTiming(first, {});
  EXPECT_NEAR(p.chunks[0].pause_before_s, 0.8, 1e-12);
  EXPECT_NEAR(p.chunks[0].gesture->stroke_start_s, 1.0, 1e-12);
}

// A gesture whose motor program's stroke begins after its onset (the hand's last stretch into a
// posture, GestureTimingInput::arrival_s) keeps its arm till that stroke has ended: the
// transition into the next gesture on the arm starts no earlier, a cut hold ends no earlier, and
// what the next gesture then lacks comes from its own adaptations (here a pause).
TEST(ChunkTiming, TheArmIsBusyUntilItsStrokeHasEndedArrivalIncluded) {
  // As in PauseAfterTheFirstWordIsBounded, 1.: the hold is cut to the stroke's end at 1.1 s.
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.5, 0.6),
                                      chunk(1.5, 3.0, 2.1, 2.4, 1.5)};
  in[1].gesture->preparation_from_previous_s = 1.0;
  TimingPlan p = planTiming(in, {});
  EXPECT_NEAR(p.chunks[0].gesture->hold_end_s, 1.1, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->preparation_start_s, 1.1, 1e-12);
  // The program's stroke ends 0.25 s later: the hold is cut only to 1.35 s, the transition
  // starts there, and speech waits the 0.25 s it then lacks.
  in[0].gesture->arrival_s = 0.25;
  p = planTiming(in, {});
  EXPECT_NEAR(p.chunks[0].gesture->hold_end_s, 1.35, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->preparation_start_s, 1.35, 1e-12);
  EXPECT_NEAR(p.chunks[1].pause_before_s, 0.25, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 2.35, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->affiliate_onset_s, 2.35, 1e-12);
  // A retraction, where there is time for it, starts after the arrival too: the next gesture
  // prepares from rest only if the retraction from 1.1 + 0.25 s and its preparation fit.
  in[1] = chunk(1.5, 3.0, 2.9, 3.0, 0.3);
  in[1].gesture->retraction_s = 0.5;
  in[0].gesture->affiliate_end_s = 1.1;  // hold 0 s: the stroke ends at 1.1 s
  in[0].gesture->arrival_s = 0.0;
  p = planTiming(in, {});
  EXPECT_FALSE(p.chunks[1].gesture->from_previous);  // 1.1 + 0.5 + 0.3 <= 2.9
  in[0].gesture->arrival_s = 1.2;                    // busy till 2.3 s: 2.3 + 0.5 + 0.3 > 2.9
  p = planTiming(in, {});
  EXPECT_TRUE(p.chunks[1].gesture->from_previous);
  EXPECT_GE(p.chunks[1].gesture->preparation_start_s, 2.3 - 1e-12);
  // Negative or non-finite arrivals are refused.
  in[0].gesture->arrival_s = -0.1;
  EXPECT_THROW(planTiming(in, {}), std::invalid_argument);
}

// A required pause (another condition's, so that all speak the same audio) is inserted whatever
// the chunk's own gesture needs, and what it needs comes on top within the bound.
TEST(ChunkTiming, RequiredPausesAreInserted) {
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.1, 0.6),
                                      chunk(1.5, 3.0, 2.5, 2.8, 0.5)};
  in[1].gesture.reset();
  in[1].min_pause_s = 0.25;
  TimingPlan p = planTiming(in, {});
  EXPECT_NEAR(p.chunks[1].pause_before_s, 0.25, 1e-12);
  EXPECT_NEAR(p.chunks[1].speech_start_s, 1.75, 1e-12);
  EXPECT_NEAR(p.total_pause_s, 0.25, 1e-12);
  in[1].pause_allowed = false;  // no boundary there: nothing can be inserted
  p = planTiming(in, {});
  EXPECT_EQ(p.total_pause_s, 0.0);
  in[1].min_pause_s = -1.0;
  EXPECT_THROW(planTiming(in, {}), std::invalid_argument);
}

// Two gestures on different arms that both turn the head: the second arm is free, so its
// preparation does not wait for the first gesture's long stroke; the head is handed over, and
// the hand-over is reported. The same two gestures on one arm still chain (a transition).
TEST(ChunkTiming, TheHeadAloneDoesNotChainGesturesOnDifferentArms) {
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.1, 0.6, kRightArm | kHead),
                                      chunk(1.5, 3.0, 2.0, 2.8, 1.0, kLeftArm | kHead)};
  in[0].gesture->stroke_duration_s = 2.5;  // runs to 3.3 s, past the second affiliate
  TimingConfig cfg;
  cfg.max_pause_after_first_word_s = 0.3;
  TimingPlan p = planTiming(in, cfg);
  const GesturePhases& second = *p.chunks[1].gesture;
  EXPECT_FALSE(second.from_previous);
  EXPECT_NEAR(second.stroke_start_s, 2.0, 1e-12);  // on its word: no pause, nothing late
  EXPECT_NEAR(second.preparation_start_s, 1.0, 1e-12);
  EXPECT_EQ(p.total_pause_s, 0.0);
  bool handover = false;
  for (const Adaptation& a : p.adaptations) {
    EXPECT_NE(a.kind, AdaptationKind::kLateStroke);
    if (a.kind == AdaptationKind::kHeadHandOver) {
      handover = true;
      EXPECT_EQ(a.chunk, 1);
      EXPECT_NEAR(a.amount_s, (0.8 + 2.5 + 0.5) - 1.0, 1e-12);  // first gaze's rest end − prep
    }
  }
  EXPECT_TRUE(handover);
  EXPECT_STREQ(toString(AdaptationKind::kHeadHandOver), "head_handover");

  in[1].gesture->effectors = kRightArm | kHead;
  p = planTiming(in, cfg);
  EXPECT_TRUE(p.chunks[1].gesture->from_previous);
  for (const Adaptation& a : p.adaptations) EXPECT_NE(a.kind, AdaptationKind::kHeadHandOver);
  EXPECT_GT(p.chunks[1].gesture->stroke_start_s, 2.0 + 0.3);  // waits for the same arm's stroke
}

// A stroke that outlasts its affiliate, followed on the same arm by a gesture that needs the arm
// sooner: the stroke is sped up as far as needed, never below the fastest the joints allow and
// never ending before its affiliate; reported on the stroke's own chunk.
TEST(ChunkTiming, ALongStrokeIsSpedUpForTheNextGestureOnItsArm) {
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.5, 0.8, 1.2, 0.6),
                                      chunk(1.5, 3.0, 2.2, 2.8, 0.5)};
  in[0].gesture->stroke_duration_s = 1.6;            // to 2.4 s
  in[1].gesture->preparation_from_previous_s = 0.8;  // needs the arm from 1.4 s
  in[0].gesture->fastest_stroke_s = 0.3;
  TimingConfig cfg;
  cfg.max_pause_after_first_word_s = 0.0;  // nothing from the speech
  TimingPlan p = planTiming(in, cfg);
  EXPECT_NEAR(p.chunks[0].gesture->stroke_end_s, 1.4, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 2.2, 1e-12);  // on its word
  bool faster = false;
  for (const Adaptation& a : p.adaptations) {
    EXPECT_NE(a.kind, AdaptationKind::kLateStroke);
    if (a.kind == AdaptationKind::kFasterStroke) {
      faster = true;
      EXPECT_EQ(a.chunk, 0);
      EXPECT_NEAR(a.amount_s, 1.0, 1e-12);
    }
  }
  EXPECT_TRUE(faster);
  // Never before its affiliate ends (1.2 s) nor faster than the joints allow (0.8 + 0.5 s).
  in[0].gesture->fastest_stroke_s = 0.5;
  in[1].gesture->preparation_from_previous_s = 1.3;
  p = planTiming(in, cfg);
  EXPECT_NEAR(p.chunks[0].gesture->stroke_end_s, 1.3, 1e-12);
  EXPECT_NEAR(p.chunks[1].gesture->stroke_start_s, 2.6, 1e-12);  // late by the rest
  in[0].gesture->fastest_stroke_s = 0.1;
  p = planTiming(in, cfg);
  EXPECT_NEAR(p.chunks[0].gesture->stroke_end_s, 1.2, 1e-12);
  // A stroke the joints cannot speed up keeps its duration.
  in[0].gesture->fastest_stroke_s = -1.0;
  p = planTiming(in, cfg);
  EXPECT_NEAR(p.chunks[0].gesture->stroke_end_s, 2.4, 1e-12);
  for (const Adaptation& a : p.adaptations) EXPECT_NE(a.kind, AdaptationKind::kFasterStroke);
}

TEST(ChunkTiming, RejectsInconsistentInput) {
  std::vector<ChunkTimingInput> in = {chunk(0.0, 1.0, 0.5, 0.4, 0.3)};
  EXPECT_THROW(planTiming(in, {}), std::invalid_argument);
  in = {chunk(1.0, 2.0, 1.5, 1.6, 0.3), chunk(0.5, 3.0, 1.5, 1.6, 0.3)};
  EXPECT_THROW(planTiming(in, {}), std::invalid_argument);
  in = {chunk(0.0, 1.0, 0.5, 0.6, -0.3)};
  EXPECT_THROW(planTiming(in, {}), std::invalid_argument);
}

TEST(Blackboard, LifeCycleAndCancelInEveryState) {
  Blackboard b(0);
  b.planned(0.1);
  b.lurking(0.2);
  b.activated(0.5, "first command");
  b.executing(0.6);
  b.subsiding(1.0);
  b.done(1.5);
  EXPECT_EQ(b.state(), ChunkState::kDone);
  EXPECT_EQ(b.log().size(), 7u);
  EXPECT_DOUBLE_EQ(b.log()[3].time_s, 0.5);
  EXPECT_EQ(b.log()[3].why, "first command");
  EXPECT_STREQ(toString(b.log()[4].to), "Executing");
  EXPECT_THROW(b.activated(2.0), std::logic_error);
  EXPECT_FALSE(b.cancel(2.0, "late"));
  for (int stop_after = 0; stop_after < 6; ++stop_after) {
    Blackboard c(1);
    void (Blackboard::*steps[])(double, std::string) = {
        &Blackboard::planned, &Blackboard::lurking, &Blackboard::activated, &Blackboard::executing,
        &Blackboard::subsiding};
    for (int k = 0; k < stop_after && k < 5; ++k) (c.*steps[k])(0.1 * k, "step");
    EXPECT_TRUE(c.cancel(1.0, "operator abort"));
    EXPECT_EQ(c.state(), ChunkState::kCancelled);
    EXPECT_EQ(c.log().back().why, "operator abort");
  }
  // Time never runs backwards on a blackboard.
  Blackboard d(2, 1.0);
  EXPECT_THROW(d.planned(0.5), std::logic_error);
}

TEST(ForwardModel, MinimumJerkDurationRespectsBothLimits) {
  // Velocity-bound: 1 rad at 1 rad/s → 1.875 s; acceleration-bound for short moves.
  EXPECT_NEAR(minimumJerkDuration(1.0, 1.0, 1000.0), 1.875, 1e-12);
  EXPECT_NEAR(minimumJerkDuration(-0.01, 100.0, 1.0), std::sqrt(10.0 / std::sqrt(3.0) * 0.01),
              1e-12);
  EXPECT_EQ(minimumJerkDuration(0.0, 1.0, 1.0), 0.0);
  const auto m = model::RobotModel::load(config::referenceUrdfPath());
  ForwardModel fm(m);
  std::vector<double> a(14, 0.0), b(14, 0.0);
  b[0] = -1.0;  // left shoulder pitch: 2 rad/s, 8 rad/s² at 80 %
  EXPECT_NEAR(fm.movementDuration(a, b),
              std::max(1.875 / 1.6, std::sqrt(10.0 / std::sqrt(3.0) / 6.4)), 1e-12);
  EXPECT_NEAR(fm.movementDuration(a, a), 0.2, 1e-12);  // the natural minimum
  EXPECT_THROW(fm.movementDuration(a, std::vector<double>(3, 0.0)), std::invalid_argument);
}

// The joint-space preparation's duration: the shortest T at which the quintic with its arrival
// velocity keeps every joint within 80 % of its limits — at rest-to-rest the minimum-jerk bound
// of the slowest joint, longer with an arrival speed against the move, and the cap where the
// arrival speed alone breaks a limit.
// Non-finite joints or end velocities (a failed solve upstream) never give a NaN duration: the
// longest preparation the model allows.
TEST(ForwardModel, JointMoveDurationOfNonFiniteJointsIsTheLongestPreparation) {
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  ForwardModel fm(robot);
  const model::Side R = model::Side::kRight;
  const model::ArmJoints zero = model::ArmJoints::Zero();
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    model::ArmJoints q = zero;
    q[2] = bad;
    EXPECT_EQ(fm.jointMoveDuration(R, zero, q, zero), fm.config().max_preparation_s) << bad;
    EXPECT_EQ(fm.jointMoveDuration(R, q, zero, zero), fm.config().max_preparation_s) << bad;
    EXPECT_EQ(fm.jointMoveDuration(R, zero, zero, q), fm.config().max_preparation_s) << bad;
  }
}

TEST(ForwardModel, JointMoveDurationKeepsTheQuinticWithinTheLimits) {
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  ForwardModel fm(robot);
  const model::Side R = model::Side::kRight;
  const model::ArmChain& chain = robot.arm(R);
  auto limits = [&](int j) {
    return robot.joints()[static_cast<std::size_t>(chain.joint_index[static_cast<std::size_t>(j)])]
        .limits;
  };
  model::ArmJoints a = model::ArmJoints::Zero(), b = model::ArmJoints::Zero();
  b[0] = -1.0;  // shoulder pitch only
  const double rest_to_rest = fm.jointMoveDuration(R, a, b, model::ArmJoints::Zero());
  EXPECT_NEAR(
      rest_to_rest,
      minimumJerkDuration(1.0, 0.8 * limits(0).velocity_rad_s, 0.8 * limits(0).acceleration_rad_s2),
      2e-3);  // the 64-point sampling of the profile
  // Arriving with speed back towards the start: slower.
  model::ArmJoints back = model::ArmJoints::Zero();
  back[0] = 0.5;
  const double T = fm.jointMoveDuration(R, a, b, back);
  EXPECT_GT(T, rest_to_rest);
  // At T every sampled speed and acceleration of the quintic is within 80 % (+ rounding).
  for (int i = 0; i <= 1000; ++i) {
    const double t = i / 1000.0, t2 = t * t, t3 = t2 * t;
    const double dh = 30 * t2 - 60 * t3 + 30 * t2 * t2, ddh = 60 * t - 180 * t2 + 120 * t3;
    const double dg = -12 * t2 + 28 * t3 - 15 * t2 * t2, ddg = -24 * t + 84 * t2 - 60 * t3;
    EXPECT_LE(std::abs(-1.0 * dh / T + back[0] * dg), 0.8 * limits(0).velocity_rad_s * 1.01) << t;
    EXPECT_LE(std::abs(-1.0 * ddh / (T * T) + back[0] * ddg / T),
              0.8 * limits(0).acceleration_rad_s2 * 1.01)
        << t;
  }
  // An arrival faster than the joint may move: no duration helps; the cap.
  model::ArmJoints fast = model::ArmJoints::Zero();
  fast[0] = -2.0 * limits(0).velocity_rad_s;
  EXPECT_EQ(fm.jointMoveDuration(R, a, b, fast), fm.config().max_preparation_s);
  // No move: the natural minimum (or what the caller asks at least).
  EXPECT_EQ(fm.jointMoveDuration(R, a, a, model::ArmJoints::Zero()), fm.config().min_preparation_s);
  EXPECT_EQ(fm.jointMoveDuration(R, a, a, model::ArmJoints::Zero(), 0.7), 0.7);
}

// From the rest pose to the chest with the hand turned: the target's IK turns the shoulder
// yaw fast early on (the arm is nearly straight), so the move needs longer on the IK's joint path
// than the joint-space interpolation says, and longer than a small move without a turn.
TEST(ForwardModel, TrackedDurationFollowsTheIksJointPath) {
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  const std::vector<double> rest = config::restPose(robot, hw);
  ForwardModel fm(robot);
  ArmMove m;
  m.side = model::Side::kRight;
  model::ArmJoints other;
  for (int j = 0; j < model::kArmDof; ++j) {
    m.q_from[j] = rest[static_cast<std::size_t>(robot.arm(model::Side::kRight).joint_index[j])];
    other[j] = rest[static_cast<std::size_t>(robot.arm(model::Side::kLeft).joint_index[j])];
  }
  model::ArmData fk;
  model::forwardKinematics(robot.arm(model::Side::kRight), m.q_from, fk);
  m.p_from_W = fk.X_WT.translation();
  m.R_from_W = Eigen::Quaterniond(fk.X_WT.linear()).normalized();
  // A small straight move, orientation free: never shorter than the joint-space estimate.
  m.p_to_W = m.p_from_W + Eigen::Vector3d(0.03, 0.0, 0.03);
  m.R_to_W = m.R_from_W;
  const double small = fm.trackedArmDuration(m, other, 0.5);
  EXPECT_GE(small, 0.5);
  // Up to the chest, the fist turned forward (the beat example's stroke start).
  m.p_to_W = Eigen::Vector3d(0.26, -0.18, 0.30);
  m.R_to_W = Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(-1.4, Eigen::Vector3d::UnitY()));
  m.w_orientation_H = Eigen::Vector3d(1.0, 1.0, 0.1);
  const double tracked = fm.trackedArmDuration(m, other, 0.5);
  EXPECT_GT(tracked, small);
  EXPECT_GT(tracked, 1.0);
  EXPECT_LE(tracked, fm.config().max_preparation_s);
}

// A wrist path made by a known joint motion (the elbow swinging q = q0 + A·sin(ωt), the other
// joints still): the IK tracks it joint for joint, so the speed margin is the closed form's,
// min(v_max / (A ω), √(a_max / (A ω²))), and it halves when the same path is asked in half the
// time, as a time-scaled path's must.
TEST(ForwardModel, PathSpeedMarginIsTheJointsHeadroomAlongThePath) {
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  const std::vector<double> rest = config::restPose(robot, hw);
  ForwardModel fm(robot);
  const model::Side R = model::Side::kRight;
  const model::ArmChain& chain = robot.arm(R);
  model::ArmJoints q0, other;
  for (int j = 0; j < model::kArmDof; ++j) {
    q0[j] = rest[static_cast<std::size_t>(chain.joint_index[j])];
    other[j] = rest[static_cast<std::size_t>(robot.arm(model::Side::kLeft).joint_index[j])];
  }
  q0[0] = -0.9;  // shoulder pitch: forearm in front of the body, elbow bent
  q0[3] = -1.2;
  const double A = 0.3, T = 1.0, omega = 2.0 * 3.141592653589793 / T;  // one swing per second
  std::vector<Eigen::Vector3d> p_W;
  std::vector<Eigen::Quaterniond> R_W;
  const int n = 200;
  for (int i = 0; i <= n; ++i) {
    model::ArmJoints q = q0;
    q[3] += A * std::sin(omega * T * i / n);
    model::ArmData d;
    model::forwardKinematics(chain, q, d);
    p_W.push_back(d.X_WT.translation());
    R_W.push_back(Eigen::Quaterniond(d.X_WT.linear()).normalized());
  }
  const Eigen::Vector3d w(1.0, 1.0, 1.0);  // the whole pose: one joint configuration meets it
  const model::JointLimits& lim =
      robot.joints()[static_cast<std::size_t>(chain.joint_index[3])].limits;
  const double expected = std::min(lim.velocity_rad_s / (A * omega),
                                   std::sqrt(lim.acceleration_rad_s2 / (A * omega * omega)));
  const double k = fm.pathSpeedMargin(R, p_W, R_W, w, q0, other, T, 1.0);
  EXPECT_NEAR(k, expected, 0.03 * expected);
  EXPECT_NEAR(fm.pathSpeedMargin(R, p_W, R_W, w, q0, other, T, 0.5), expected * std::sqrt(0.5),
              0.03 * expected);
  // The same path in half the time: half the margin where acceleration bounds it (it does here).
  EXPECT_LT(lim.acceleration_rad_s2 / (A * omega * omega),
            (lim.velocity_rad_s / (A * omega)) * (lim.velocity_rad_s / (A * omega)));
  EXPECT_NEAR(fm.pathSpeedMargin(R, p_W, R_W, w, q0, other, 0.5 * T, 1.0), 0.5 * expected,
              0.03 * expected);
  // A path that does not move: no joint limits it.
  const std::vector<Eigen::Vector3d> still(5, p_W.front());
  const std::vector<Eigen::Quaterniond> still_R(5, R_W.front());
  EXPECT_TRUE(std::isinf(fm.pathSpeedMargin(R, still, still_R, w, q0, other, T, 1.0)));
  EXPECT_THROW(
      fm.pathSpeedMargin(R, std::span(p_W).first(2), std::span(R_W).first(2), w, q0, other, T, 1.0),
      std::invalid_argument);
}

TEST(ForwardModel, EstimatesLagFromATrace) {
  std::vector<double> t, ref, act;
  for (int i = 0; i < 400; ++i) {
    const double ti = i * 0.005;
    t.push_back(ti);
    ref.push_back(std::sin(3 * ti));
    ref.push_back(std::cos(2 * ti));
    act.push_back(std::sin(3 * (ti - 0.085)));
    act.push_back(std::cos(2 * (ti - 0.085)));
  }
  EXPECT_NEAR(estimateServoLag(t, ref, act, 2), 0.085, 0.0051);
}

}  // namespace
}  // namespace coverbal::scheduler
