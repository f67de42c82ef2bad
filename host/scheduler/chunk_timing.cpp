#include "host/scheduler/chunk_timing.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace coverbal::scheduler {

const char* toString(AdaptationKind k) {
  switch (k) {
    case AdaptationKind::kEarlyStart:
      return "early_start";
    case AdaptationKind::kSpeechDelay:
      return "speech_delay";
    case AdaptationKind::kTransition:
      return "transition";
    case AdaptationKind::kLateStroke:
      return "late_stroke";
    case AdaptationKind::kShortenedHold:
      return "shortened_hold";
    case AdaptationKind::kFasterPreparation:
      return "faster_preparation";
    case AdaptationKind::kNearerPosture:
      return "nearer_posture";
    case AdaptationKind::kHeadHandOver:
      return "head_handover";
    case AdaptationKind::kFasterStroke:
      return "faster_stroke";
    case AdaptationKind::kFeedbackRetime:
      return "feedback_retime";
    case AdaptationKind::kReplannedFromState:
      return "replanned_from_state";
    case AdaptationKind::kSlowerStroke:
      return "slower_stroke";
    case AdaptationKind::kSmallerStroke:
      return "smaller_stroke";
  }
  return "?";
}

namespace {

void validate(std::span<const ChunkTimingInput> chunks, const TimingConfig& config) {
  auto bad = [](std::size_t i, const std::string& what) {
    throw std::invalid_argument("chunk " + std::to_string(i) + ": " + what);
  };
  if (!(config.stroke_lead_s >= 0.0)) throw std::invalid_argument("stroke lead must be >= 0 s");
  if (!(config.command_lead_s >= 0.0)) throw std::invalid_argument("command lead must be >= 0 s");
  if (!(config.max_pause_after_first_word_s >= 0.0))
    throw std::invalid_argument("the longest pause after the first word must be >= 0 s");
  double previous_end = 0.0;
  for (std::size_t i = 0; i < chunks.size(); ++i) {
    const auto& c = chunks[i];
    if (!std::isfinite(c.speech_start_s) || !std::isfinite(c.speech_end_s) ||
        c.speech_start_s < 0.0 || c.speech_end_s < c.speech_start_s)
      bad(i, "speech interval must satisfy 0 <= start <= end");
    if (c.speech_start_s + 1e-9 < previous_end) bad(i, "starts before the previous chunk ends");
    previous_end = c.speech_end_s;
    if (!(c.min_pause_s >= 0.0) || !std::isfinite(c.min_pause_s))
      bad(i, "a required pause must be finite and >= 0 s");
    if (!c.gesture) continue;
    const auto& g = *c.gesture;
    if ((g.effectors & (kLeftArm | kRightArm | kHead)) == 0) bad(i, "gesture uses no effector");
    for (double d : {g.stroke_duration_s, g.preparation_from_rest_s, g.preparation_from_previous_s,
                     g.retraction_s, g.arrival_s})
      if (!(d >= 0.0) || !std::isfinite(d)) bad(i, "gesture durations must be finite and >= 0 s");
    if (!(g.affiliate_end_s >= g.affiliate_onset_s)) bad(i, "affiliate ends before it begins");
  }
}

}  // namespace

TimingPlan planTiming(std::span<const ChunkTimingInput> chunks, const TimingConfig& config) {
  validate(chunks, config);
  TimingPlan plan;
  plan.chunks.resize(chunks.size());
  double delay = 0.0;  // total silence inserted so far (s)
  // Per effector bit: the chunk of the last gesture that used it (-1 none).
  int last_on[3] = {-1, -1, -1};
  const double lead = config.command_lead_s;
  bool spoken = false;  // a chunk with words lies before this one

  for (std::size_t i = 0; i < chunks.size(); ++i) {
    const ChunkTimingInput& in = chunks[i];
    ChunkTiming& out = plan.chunks[i];
    if (in.pause_allowed && in.min_pause_s > 0.0) {
      delay += in.min_pause_s;
      out.pause_before_s = in.min_pause_s;
    }
    if (in.gesture) {
      const GestureTimingInput& g = *in.gesture;
      // The previous gesture sharing an arm with this one, if any (a gaze-only gesture: sharing
      // the head). The head alone does not chain two gestures: a gaze shift takes a few hundred
      // ms at most, so the head is handed over (below) instead of holding the arms back.
      const unsigned arms = g.effectors & (kLeftArm | kRightArm);
      const unsigned chained = arms != 0 ? arms : g.effectors;
      int prev = -1;
      for (int b = 0; b < 3; ++b)
        if (chained & (1u << b)) prev = std::max(prev, last_on[b]);
      GesturePhases* prev_phases =
          prev >= 0 ? &*plan.chunks[static_cast<std::size_t>(prev)].gesture : nullptr;
      const double stroke_start_nominal = g.affiliate_onset_s + delay - config.stroke_lead_s;
      // The earliest executed preparation start once the effector is free at free_s. Commands
      // cannot precede plan time 0, so executed motion cannot start before `lead`; without early
      // starts a preparation may not begin before its own chunk's speech.
      auto startOnceFree = [&](double free_s) {
        double e = std::max(lead, free_s);
        if (!config.allow_early_start && i > 0) e = std::max(e, in.speech_start_s + delay);
        return e;
      };
      bool from_previous = false;
      double preparation = g.preparation_from_rest_s;
      double free_s = lead;
      const GestureTimingInput* prev_in =
          prev >= 0 ? &*chunks[static_cast<std::size_t>(prev)].gesture : nullptr;
      // The previous gesture holds its arm until its hold ends, and at least until its motor
      // program's stroke has ended (its arrival after the onset, GestureTimingInput::arrival_s).
      auto busyUntil = [&](double hold_end_s) {
        return std::max(hold_end_s, prev_phases->stroke_end_s + prev_in->arrival_s);
      };
      if (prev_phases) {
        // Retract fully and prepare from rest only if both fit before the stroke; otherwise the
        // retraction becomes a transition straight into this preparation.
        const double retract_done = busyUntil(prev_phases->hold_end_s) + prev_in->retraction_s;
        if (retract_done + g.preparation_from_rest_s <= stroke_start_nominal) {
          free_s = retract_done;
        } else {
          from_previous = true;
          preparation = g.preparation_from_previous_s;
          free_s = busyUntil(prev_phases->hold_end_s);
        }
      }
      double earliest = startOnceFree(free_s);
      double preparation_start = stroke_start_nominal - preparation;
      // What fits without help; then, where speech could not wait long enough (after the first
      // word it may wait only briefly), in order what the gesture gives up.
      const double bound =
          spoken ? config.max_pause_after_first_word_s : std::numeric_limits<double>::infinity();
      auto deficit = [&] { return earliest - preparation_start; };
      // Short by more than a pause here may buy (the bound, less what is already inserted at
      // this boundary; nothing where no pause may be inserted). Only then does the gesture give
      // anything up: a hold cut short moves the arm off a pose it was settling into, which costs
      // the next onset more than a short pause costs the speech.
      auto beyondPause = [&] {
        return deficit() > 1e-9 &&
               (!in.pause_allowed || deficit() > bound - out.pause_before_s + 1e-9);
      };
      if (beyondPause() && from_previous && prev_phases &&
          prev_phases->hold_end_s > busyUntil(prev_phases->stroke_end_s) + 1e-9) {
        // 1. The previous gesture's post-stroke hold ends early: the transition starts as soon
        // as it is needed (never before that stroke has ended, its arrival included).
        const double new_hold_end =
            std::max({busyUntil(prev_phases->stroke_end_s), preparation_start, lead});
        if (new_hold_end < prev_phases->hold_end_s - 1e-9) {
          plan.adaptations.push_back({prev, AdaptationKind::kShortenedHold,
                                      prev_phases->hold_end_s - new_hold_end,
                                      "post-stroke hold cut so the transition into chunk " +
                                          std::to_string(i) + " starts in time"});
          prev_phases->hold_end_s = new_hold_end;
          prev_phases->retraction_end_s = new_hold_end;
          earliest = startOnceFree(new_hold_end);
        }
      }
      if (beyondPause() && from_previous && prev_phases && prev_in->fastest_stroke_s >= 0.0) {
        // 2. The previous stroke, where it outlasts its affiliate, sped up within the joints'
        // limits as far as needed (never ending before that affiliate does).
        const double floor_s = std::max(prev_phases->stroke_start_s + prev_in->fastest_stroke_s,
                                        prev_phases->affiliate_end_s);
        const double new_end = std::max({floor_s, preparation_start - prev_in->arrival_s, lead});
        const double old_end = prev_phases->stroke_end_s;
        if (new_end < old_end - 1e-9 && prev_phases->hold_end_s <= old_end + 1e-9) {
          char why[160];
          std::snprintf(why, sizeof why,
                        "stroke sped up %.2fx within the joints' limits so the transition into "
                        "chunk %zu starts in time",
                        (old_end - prev_phases->stroke_start_s) /
                            std::max(1e-9, new_end - prev_phases->stroke_start_s),
                        i);
          plan.adaptations.push_back({prev, AdaptationKind::kFasterStroke, old_end - new_end, why});
          prev_phases->stroke_end_s = new_end;
          prev_phases->hold_end_s = new_end;
          prev_phases->retraction_end_s = new_end;
          earliest = startOnceFree(busyUntil(new_end));
        }
      }
      if (beyondPause()) {
        // 3. The preparation as fast as the joints may go.
        const double fast =
            from_previous ? g.fast_preparation_from_previous_s : g.fast_preparation_from_rest_s;
        if (fast >= 0.0 && fast < preparation - 1e-9) {
          plan.adaptations.push_back(
              {static_cast<int>(i), AdaptationKind::kFasterPreparation, preparation - fast,
               "preparation at the fast joint limits (" + std::to_string(fast) + " s instead of " +
                   std::to_string(preparation) + " s)"});
          preparation = fast;
          preparation_start = stroke_start_nominal - preparation;
        }
      }
      double late = 0.0;  // stroke after its affiliate
      if (deficit() > 1e-9) {
        // (One pause per boundary: what is already inserted there counts against the bound.)
        const double pause =
            in.pause_allowed ? std::min(deficit(), std::max(0.0, bound - out.pause_before_s)) : 0.0;
        if (pause > 1e-9) {
          // 4. This chunk's speech waits (a pause at its intonation boundary), within the bound.
          delay += pause;
          out.pause_before_s += pause;
          plan.adaptations.push_back({static_cast<int>(i), AdaptationKind::kSpeechDelay, pause,
                                      "preparation needs " + std::to_string(preparation) +
                                          " s but the effector is free only " +
                                          std::to_string(stroke_start_nominal - earliest) +
                                          " s before the stroke; " +
                                          (in.speech_end_s > in.speech_start_s || spoken
                                               ? "speech waits"
                                               : "the utterance starts later (no speech yet)")});
          preparation_start += pause;
        }
        if (deficit() > 1e-9) {
          // 5. Last resort: the stroke follows its affiliate.
          late = deficit();
          plan.adaptations.push_back(
              {static_cast<int>(i), AdaptationKind::kLateStroke, late,
               !in.pause_allowed
                   ? "preparation cannot fit and no pause can be inserted here; "
                     "the stroke follows its affiliate"
                   : "preparation cannot fit within the longest pause after the "
                     "first word (" +
                         std::to_string(bound) + " s); the stroke follows its affiliate"});
        }
        preparation_start = earliest;
      }
      // The chunk begins at its intonation boundary, before any pause inserted there: a
      // preparation running during its own pause is not an early start.
      const double chunk_start = in.speech_start_s + delay - out.pause_before_s;
      if (preparation_start < chunk_start && i > 0) {
        plan.adaptations.push_back({static_cast<int>(i), AdaptationKind::kEarlyStart,
                                    chunk_start - preparation_start,
                                    "preparation starts before its chunk, in the previous one"});
      }
      if (from_previous && prev_phases) {
        prev_phases->retracts = false;
        prev_phases->retraction_end_s = prev_phases->hold_end_s;
        plan.adaptations.push_back(
            {prev, AdaptationKind::kTransition, 0.0,
             "retraction replaced by a transition into chunk " + std::to_string(i)});
      }
      // The head turns to this gesture while another gesture (on the other arm) still holds
      // it: that gesture's gaze ends where this one's preparation begins.
      const int head_prev = last_on[2];
      if ((g.effectors & kHead) && head_prev >= 0 && head_prev != prev) {
        const GesturePhases& hp = *plan.chunks[static_cast<std::size_t>(head_prev)].gesture;
        const double head_free_s = hp.retracts ? hp.retraction_end_s : hp.hold_end_s;
        if (head_free_s > preparation_start + 1e-9)
          plan.adaptations.push_back(
              {static_cast<int>(i), AdaptationKind::kHeadHandOver,
               head_free_s - std::max(preparation_start, hp.stroke_start_s),
               "the head turns from chunk " + std::to_string(head_prev) +
                   "'s gaze to this gesture before that gesture ends (its arm is not needed)"});
      }
      GesturePhases ph;
      ph.from_previous = from_previous;
      ph.affiliate_onset_s = g.affiliate_onset_s + delay;
      ph.affiliate_end_s = g.affiliate_end_s + delay;
      ph.preparation_start_s = preparation_start;
      ph.stroke_start_s = ph.affiliate_onset_s - config.stroke_lead_s + late;
      ph.stroke_end_s = ph.stroke_start_s + g.stroke_duration_s;
      ph.hold_end_s = std::max(ph.stroke_end_s, ph.affiliate_end_s);
      ph.retraction_end_s = ph.hold_end_s + g.retraction_s;
      out.gesture = ph;
      for (int b = 0; b < 3; ++b)
        if (g.effectors & (1u << b)) last_on[b] = static_cast<int>(i);
    }
    out.speech_start_s = in.speech_start_s + delay;
    out.speech_end_s = in.speech_end_s + delay;
    spoken = spoken || in.speech_end_s > in.speech_start_s;
  }
  plan.total_pause_s = delay;
  return plan;
}

}  // namespace coverbal::scheduler
