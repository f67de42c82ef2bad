// The condition transforms on the kitchen scenario's gesture list, and their application to
// the MURML files.
#include "host/conditions/conditions.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>

namespace coverbal::conditions {
namespace {

const Scenario& kitchen() {
  static const Scenario s = loadScenario("examples/kitchen/kitchen.scenario.json");
  return s;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + what.size())) ++n;
  return n;
}

std::string speechOf(const std::string& murml) {
  const auto b = murml.find("<specification>"), e = murml.find("</specification>");
  return murml.substr(b, e - b);
}

std::set<std::string> incongruentIds(const ConditionPlan& p) {
  std::set<std::string> out;
  for (const auto& d : p.gestures)
    if (d.action == GestureDecision::Action::kIncongruent) out.insert(d.gesture_id);
  return out;
}

TEST(StudyConditions, UnimodalStripsEveryGestureAndGaze) {
  const ConditionPlan p = planCondition(kitchen(), Condition::kUnimodal);
  ASSERT_EQ(p.gestures.size(), kitchen().gestures.size());
  for (const auto& d : p.gestures)
    EXPECT_EQ(d.action, GestureDecision::Action::kStripped) << d.gesture_id;
  EXPECT_EQ(p.incongruent, 0);
  for (const auto& u : kitchen().utterances) {
    const std::string in = readFile(u.file);
    const std::string out = applyToMurml(in, p, u.id);
    EXPECT_EQ(countOf(out, "<gesture"), 0) << u.id;
    EXPECT_EQ(countOf(out, "GazeDirection"), 0) << u.id;  // the head does not move either
    EXPECT_EQ(countOf(out, "<behaviorspec"), 0) << u.id;
    EXPECT_EQ(speechOf(out), speechOf(in)) << u.id;  // the same speech in every condition
  }
}

TEST(StudyConditions, CongruentKeepsEverythingAsWritten) {
  const ConditionPlan p = planCondition(kitchen(), Condition::kCongruent);
  for (const auto& d : p.gestures) EXPECT_EQ(d.action, GestureDecision::Action::kAsWritten);
  const auto& u = kitchen().utterances[1];
  const std::string in = readFile(u.file), out = applyToMurml(in, p, u.id);
  EXPECT_EQ(countOf(out, "<gesture "), countOf(in, "<gesture "));
  EXPECT_EQ(countOf(out, "$upper_cupboard_right"), 2);
}

TEST(StudyConditions, IncongruentDefaultChangesElevenOfTwentyOne) {
  const ConditionPlan p = planCondition(kitchen(), Condition::kIncongruent);
  EXPECT_EQ(p.incongruent, 11);
  int instruction_gestures = 0, matching = 0;
  for (const auto& d : p.gestures) {
    const bool instruction = kitchen().utterance(d.utterance)->role == "instruction";
    instruction_gestures += instruction;
    matching += instruction && d.action == GestureDecision::Action::kAsWritten;
    if (!instruction) {
      EXPECT_EQ(d.action, GestureDecision::Action::kAsWritten) << d.gesture_id;
    }
  }
  EXPECT_EQ(instruction_gestures, 21);
  EXPECT_EQ(matching, 10);  // 47.6 % match, 52.4 % do not
  const auto* d = p.decision("g02_deictic_upper_cupboard_right");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->transform, Transform::kMirrorLeftRight);
  EXPECT_EQ(d->note,
            "mirror_left_right: points at upper_cupboard_left instead of upper_cupboard_right");
  EXPECT_EQ(p.decision("g01_iconic_thermos")->note,
            "swap_size: shows a short, wide object instead of a tall, slim cylinder");
}

TEST(StudyConditions, IncongruentVariantsRewriteTheGesturesOnly) {
  const ConditionPlan p = planCondition(kitchen(), Condition::kIncongruent);
  const Utterance& u = *kitchen().utterance("instruction1");
  const std::string in = readFile(u.file), out = applyToMurml(in, p, u.id);
  EXPECT_EQ(speechOf(out), speechOf(in));
  // g02 points and looks at the left side while the speech says right.
  EXPECT_EQ(countOf(out, "\"$upper_cupboard_right\""), 0);
  EXPECT_EQ(countOf(out, "\"$upper_cupboard_left\""), 2);
  // g01 shows a short, wide object: both substitutions applied, simultaneously.
  EXPECT_EQ(countOf(out, "\"LocStomach LocCenterRight LocNorm\""), 1);
  EXPECT_EQ(countOf(out, "\"LocLowerChest LocCenterRight LocNorm\""), 1);
  EXPECT_EQ(countOf(out, "LocCCenterRight"), 0);
  // g20's substitutions chain (the second's result is the first's source): applied to the text
  // as written, each value changes once.
  const Utterance& u9 = *kitchen().utterance("instruction9");
  const std::string out9 = applyToMurml(readFile(u9.file), p, u9.id);
  EXPECT_EQ(countOf(out9, "\"LocStomach LocCCenterRight LocNear\""), 1);
  EXPECT_EQ(countOf(out9, "\"LocStomach LocCCenterRight LocNorm\""), 1);
  EXPECT_EQ(countOf(out9, "\"LocStomach LocCenterRight LocNorm\""), 0);
  EXPECT_THROW(applyToMurml("<definition><utterance>", p, "broken"), std::runtime_error);
}

TEST(StudyConditions, SeededSelectionIsReproducible) {
  IncongruentSelection sel;
  sel.kind = IncongruentSelection::Kind::kSeeded;
  sel.count = 11;
  sel.seed = 42;
  const auto a = incongruentIds(planCondition(kitchen(), Condition::kIncongruent, sel));
  const auto b = incongruentIds(planCondition(kitchen(), Condition::kIncongruent, sel));
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 11u);
  for (const auto& id : a) EXPECT_TRUE(kitchen().gesture(id)->incongruent.has_value());
  bool some_differ = false;
  for (std::uint64_t seed = 1; seed < 6; ++seed) {
    sel.seed = seed;
    some_differ =
        some_differ || incongruentIds(planCondition(kitchen(), Condition::kIncongruent, sel)) != a;
  }
  EXPECT_TRUE(some_differ);
  // The algorithm is fully specified (SplitMix64 + partial Fisher–Yates over the eligible gestures
  // in scenario order), so a seed names the same subset on every platform. Expected subset from an
  // independent re-implementation (a few lines of Python over the scenario JSON).
  sel.seed = 42;
  sel.count = 3;
  const auto pinned = incongruentIds(planCondition(kitchen(), Condition::kIncongruent, sel));
  EXPECT_EQ(pinned, (std::set<std::string>{"g02_deictic_upper_cupboard_right", "g03_iconic_eggcup",
                                           "g07_deictic_upper_cupboard_left"}));
  sel.count = 0;
  EXPECT_EQ(planCondition(kitchen(), Condition::kIncongruent, sel).incongruent, 0);
  sel.count = 17;  // 9 deictic + 7 iconic are eligible
  EXPECT_THROW(planCondition(kitchen(), Condition::kIncongruent, sel), std::invalid_argument);
}

TEST(StudyConditions, ExplicitSelectionIsChecked) {
  IncongruentSelection sel;
  sel.kind = IncongruentSelection::Kind::kExplicit;
  sel.ids = {"g07_deictic_upper_cupboard_left", "g18_iconic_round_board"};
  const auto p = planCondition(kitchen(), Condition::kIncongruent, sel);
  EXPECT_EQ(incongruentIds(p),
            (std::set<std::string>{"g07_deictic_upper_cupboard_left", "g18_iconic_round_board"}));
  sel.ids = {"g08_pantomimic_ladle"};
  EXPECT_THROW(planCondition(kitchen(), Condition::kIncongruent, sel), std::invalid_argument);
  sel.ids = {"g99_nothing"};
  EXPECT_THROW(planCondition(kitchen(), Condition::kIncongruent, sel), std::invalid_argument);
  sel.ids = {"g18_iconic_round_board", "g18_iconic_round_board"};
  EXPECT_THROW(planCondition(kitchen(), Condition::kIncongruent, sel), std::invalid_argument);
  sel.ids = {"g18_iconic_round_board"};
  EXPECT_THROW(planCondition(kitchen(), Condition::kCongruent, sel), std::invalid_argument);
}

TEST(StudyConditions, ConditionNames) {
  EXPECT_EQ(parseConditionArg("unimodal"), Condition::kUnimodal);
  EXPECT_EQ(parseConditionArg("2"), Condition::kCongruent);
  EXPECT_EQ(parseConditionArg("incongruent"), Condition::kIncongruent);
  EXPECT_FALSE(parseConditionArg("mixed").has_value());
}

}  // namespace
}  // namespace coverbal::conditions
