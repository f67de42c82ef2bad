// Cross-modal timing of an utterance's chunks: where each gesture phase goes so the stroke meets
// its affiliate, when a preparation starts early, when speech must wait, and when a retraction
// becomes a transition into the next gesture (coarticulation). Pure computation on times (s, plan
// time: 0 is the start of the audio before any inserted pause).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

namespace coverbal::scheduler {

// Effectors a gesture uses (bit mask).
enum Effector : unsigned { kLeftArm = 1u, kRightArm = 2u, kHead = 4u };

struct GestureTimingInput {
  unsigned effectors = kRightArm;
  double affiliate_onset_s = 0.0;  // on the TTS timeline without inserted pauses
  double affiliate_end_s = 0.0;
  double stroke_duration_s = 0.3;
  // Preparation durations from the forward model (or the planner's nominal estimate): from rest to
  // the stroke start, and from the previous gesture's final pose on the same effector (used when
  // the retraction becomes a transition; ignored for the first gesture of an effector).
  double preparation_from_rest_s = 0.5;
  double preparation_from_previous_s = 0.5;
  double retraction_s = 0.5;  // stroke end → rest
  // The same preparations at the most the planner may ask of the joints (forward model:
  // PlannerConfig::fast_limit_fraction instead of limit_fraction); <= the nominal ones.
  // Negative: none (the nominal ones are the fastest).
  double fast_preparation_from_rest_s = -1.0;
  double fast_preparation_from_previous_s = -1.0;
  // The shortest the stroke may take at the same fast limits (its path time-scaled); negative:
  // it cannot be sped up. Where the next gesture on its arm needs the arm earlier, the stroke is
  // sped up towards this, never ending before its affiliate does.
  double fastest_stroke_s = -1.0;
  // How long after the stroke onset (the hand within the onset radius of its stroke start) the
  // motor program's stroke begins (s, >= 0): the hand's last stretch into the stroke start, a
  // few ms into a moving stroke, a few hundred where the preparation comes to rest in a posture
  // (UtterancePlanner finds it on the motion). The stroke and its hold come after it, so the arm
  // is free for the next gesture only from stroke end + this: a transition that started earlier
  // would cut the hand's way into this stroke short and it would miss its onset.
  double arrival_s = 0.0;
};

struct ChunkTimingInput {
  double speech_start_s = 0.0;  // the chunk's intonation phrase on the TTS timeline
  double speech_end_s = 0.0;
  std::optional<GestureTimingInput> gesture;
  // Whether silence may be inserted before this chunk's speech (false for a chunk that starts
  // inside an intonation phrase, or has no speech): then a preparation that cannot fit makes the
  // stroke late instead, recorded as kLateStroke.
  bool pause_allowed = true;
  // Silence (s) inserted before this chunk's speech whatever its own gesture needs (pause_allowed
  // chunks only): the pauses another performance of the same speech needs, so that every study
  // condition of an utterance speaks the same audio. The chunk's own needs come on top.
  double min_pause_s = 0.0;
};

struct TimingConfig {
  // Stroke onset this long before the affiliate onset (≥ 0: with or just before the word).
  double stroke_lead_s = 0.0;
  // Commands lead the executed motion by this lag (the forward model's servo lag); 0 = plan as
  // if the robot had no lag (the original ACE behaviour on a virtual body).
  double command_lead_s = 0.0;
  // Whether preparations may start before their chunk's speech begins (into the previous chunk).
  bool allow_early_start = true;
  // The longest silence (s) that may be inserted once the first word has been spoken (speech may
  // wait as long as it must before it: the robot lifts its arm before it speaks). Infinite: no
  // bound. What the pause cannot buy, the gesture gives up first: the previous gesture's
  // post-stroke hold, then a faster preparation; the rest is a late stroke.
  double max_pause_after_first_word_s = 0.30;
};

// Executed plan times (s) of one gesture's phases. The command stream for the robot is these
// times minus command_lead_s.
struct GesturePhases {
  double preparation_start_s = 0.0;
  double stroke_start_s = 0.0;
  double stroke_end_s = 0.0;
  double hold_end_s = 0.0;        // post-stroke hold to the affiliate's end (== stroke_end if none)
  double retraction_end_s = 0.0;  // == hold_end_s when it does not retract
  bool retracts = true;           // false: the retraction became a transition into the next gesture
  bool from_previous = false;     // its preparation starts from the previous gesture's pose
  double affiliate_onset_s = 0.0;  // shifted by inserted pauses
  double affiliate_end_s = 0.0;
};

struct ChunkTiming {
  double pause_before_s = 0.0;  // silence inserted at this chunk's intonation boundary
  double speech_start_s = 0.0;  // after all pauses up to and including this chunk's
  double speech_end_s = 0.0;
  std::optional<GesturePhases> gesture;
};

enum class AdaptationKind {
  kEarlyStart,
  kSpeechDelay,
  kTransition,
  kLateStroke,
  kShortenedHold,       // the previous gesture's post-stroke hold cut (amount: s cut)
  kFasterPreparation,   // the preparation at the fast limits (amount: s saved)
  kNearerPosture,       // the stroke moved nearer to where its preparation starts (s saved)
  kHeadHandOver,        // the head leaves an earlier gesture (other arm) for this one (s cut)
  kFasterStroke,        // the stroke time-scaled within the joints' limits (amount: s saved)
  kFeedbackRetime,      // run time: the rest of a preparation re-timed from the measured wrist
                        // (amount: s its arm's commands moved ahead; < 0 behind)
  kReplannedFromState,  // run time: a joint move re-planned from the arm's measured joints
  kSlowerStroke,        // the stroke time-scaled for the body to follow it (amount: s added)
  kSmallerStroke,       // the stroke's path reduced about its centre (amount: 0; the reason
                        // gives the scale)
};
const char* toString(AdaptationKind k);

struct Adaptation {
  int chunk = 0;
  AdaptationKind kind = AdaptationKind::kEarlyStart;
  double amount_s = 0.0;
  std::string reason;
};

struct TimingPlan {
  std::vector<ChunkTiming> chunks;
  std::vector<Adaptation> adaptations;
  double total_pause_s = 0.0;
};

// Throws std::invalid_argument (naming the chunk) for inconsistent input: negative durations,
// affiliates outside their chunk's speech, chunks out of order.
TimingPlan planTiming(std::span<const ChunkTimingInput> chunks, const TimingConfig& config);

}  // namespace coverbal::scheduler
