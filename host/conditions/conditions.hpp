// The study's three conditions as a property of a run, applied to the scenario's gesture list
// by a pure function (no files, no clock, no global random state):
//  - unimodal: every gesture (and with it every gaze movement) is stripped; the robot holds still;
//  - congruent: every gesture as written;
//  - incongruent: a chosen, reproducible subset of the deictic and iconic gestures (by default the
//    scenario's 11 of 21) takes its non-matching variant — the deictic points and looks at the
//    mirrored place, the iconic shows the swapped size — the rest stay as written.
// The plan lists every decision, for the session log.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "host/conditions/scenario.hpp"

namespace coverbal::conditions {

// SplitMix64 (Steele, Lea, Flood 2014): the next number of the sequence `state` seeds. Fully
// specified, so a seed gives the same draws on every platform and library (std::shuffle and the
// std distributions are not): the incongruent subset, the study's assignment.
std::uint64_t splitmix64(std::uint64_t& state);

enum class Condition { kUnimodal, kCongruent, kIncongruent };
const char* toString(Condition c);
// "unimodal" | "congruent" | "incongruent" or 1 | 2 | 3.
std::optional<Condition> parseConditionArg(std::string_view s);

// Which gestures the incongruent condition changes.
struct IncongruentSelection {
  enum class Kind { kDefault, kExplicit, kSeeded };
  Kind kind = Kind::kDefault;
  std::vector<std::string> ids;  // kExplicit
  int count = 11;                // kSeeded: how many of the eligible gestures
  std::uint64_t seed = 0;        // kSeeded
};

struct GestureDecision {
  enum class Action { kStripped, kAsWritten, kIncongruent };
  std::string gesture_id;
  std::string utterance;
  Action action = Action::kAsWritten;
  std::optional<Transform> transform;  // kIncongruent
  std::vector<Replacement> replace;    // kIncongruent: value substitutions inside the gesture
  std::string note;                    // one line for the session log
};
const char* toString(GestureDecision::Action a);

struct ConditionPlan {
  Condition condition = Condition::kCongruent;
  std::vector<GestureDecision> gestures;  // one per scenario gesture, scenario order
  int incongruent = 0;                    // how many take their variant
  const GestureDecision* decision(std::string_view gesture_id) const;
};

// Throws std::invalid_argument for a selection naming an unknown gesture, one without a variant,
// a duplicate, or a seeded count outside 0..(number of eligible gestures). A selection other than
// the default is only accepted for the incongruent condition.
ConditionPlan planCondition(const Scenario& s, Condition c, const IncongruentSelection& sel = {});

// Applies a plan's decisions for one utterance to its MURML text: stripped gestures are removed
// (a <behaviorspec> left empty goes too), incongruent ones get their substitutions. The speech is
// untouched. Returns the new document text; throws std::runtime_error for text that is not XML.
std::string applyToMurml(std::string_view murml, const ConditionPlan& plan,
                         std::string_view utterance_id);

}  // namespace coverbal::conditions
