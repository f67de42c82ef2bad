// The questionnaire as a terminal form (study_form.hpp, issue 25 item 2): the paper's items from
// the study file in its order, answers validated as typed and logged one per line, resumable.
#include "host/study/study_form.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <fstream>
#include <string>

namespace coverbal::study {
namespace {

namespace fs = std::filesystem;

const char* kForm = "examples/kitchen/kitchen.study.json";

// Runs the form with `typed` as the keyboard; returns its exit code and what it showed.
std::pair<int, std::string> answer(const StudyForm& form, const std::string& who, int condition,
                                   const std::string& log_path, const std::string& typed) {
  int in[2], out[2];
  EXPECT_EQ(::pipe(in), 0);
  EXPECT_EQ(::pipe(out), 0);
  EXPECT_EQ(::write(in[1], typed.data(), typed.size()), static_cast<ssize_t>(typed.size()));
  ::close(in[1]);
  ::fcntl(out[1], F_SETPIPE_SZ, 1 << 20);
  SessionLog log(log_path);
  QuestionnaireSession s{&form, who, condition, &log, in[0], out[1]};
  const int rc = runQuestionnaire(s);
  ::close(out[1]);
  std::string shown;
  char buf[4096];
  for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) shown.append(buf, n);
  ::close(in[0]);
  ::close(out[0]);
  return {rc, shown};
}

TEST(StudyForm, ThePapersItemsInItsOrderAndTheConditionsTheyAreAskedIn) {
  const StudyForm f = loadStudyForm(kForm);
  std::vector<std::string> items;
  for (const auto& q : f.questions)
    if (q.item) items.push_back(q.id);
  EXPECT_EQ(items, (std::vector<std::string>{
                       "gesture_quantity", "gesture_speed", "gesture_fluidity", "content_match",
                       "timing_match", "naturalness", "sympathetic", "competent", "lively",
                       "active", "engaged", "friendly", "communicative", "fun-loving"}));
  // The gesture items are asked only where there were gestures, quantity everywhere.
  EXPECT_TRUE(f.askedIn(*f.find("gesture_quantity"), 1));
  EXPECT_FALSE(f.askedIn(*f.find("timing_match"), 1));
  EXPECT_TRUE(f.askedIn(*f.find("timing_match"), 3));
  std::string why;
  EXPECT_EQ(validateAnswer(*f.find("friendly"), " 4 ", &why), "4");
  EXPECT_FALSE(validateAnswer(*f.find("friendly"), "6", &why));
  EXPECT_EQ(why, "expected a whole number from 1 to 5, got '6'");
  EXPECT_FALSE(validateAnswer(*f.find("friendly"), "4.5", &why));
  EXPECT_EQ(validateAnswer(*f.find("gender"), "2", &why), "male");
  EXPECT_FALSE(validateAnswer(*f.find("age"), "7", &why));
}

TEST(StudyForm, AnswersAreValidatedLoggedAndASessionCutOffResumes) {
  const fs::path dir = fs::temp_directory_path() / ("coverbal-form-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const StudyForm f = loadStudyForm(kForm);
  const std::string log = (dir / "P03.answers.jsonl").string();
  // Condition 2 asks all 14 items and the 5 others. A bad answer is asked again; "b" goes back
  // and the new answer counts; "q" stops.
  auto [rc, shown] = answer(f, "P03", 2, log, "3\n7\n4\nb\n5\n4\nq\n");
  EXPECT_EQ(rc, 3) << shown;
  EXPECT_NE(shown.find("[1/19] The quantity of the robot's gestures was (1 = too few … 5 = too "
                       "many)"),
            std::string::npos)
      << shown;
  EXPECT_NE(shown.find("expected a whole number from 1 to 5, got '7'"), std::string::npos);
  EXPECT_NE(shown.find("stopped: 3 of 19 answered"), std::string::npos) << shown;
  Answers a = readAnswers(log);
  EXPECT_FALSE(a.complete);
  EXPECT_EQ(a.values.at("gesture_quantity"), "3");
  EXPECT_EQ(a.values.at("gesture_speed"), "5");  // re-answered after "b"
  EXPECT_EQ(a.values.at("gesture_fluidity"), "4");
  // Resumed: the next question is the fourth; the rest answered to the end.
  std::tie(rc, shown) =
      answer(f, "P03", 2, log, "4\n4\n4\n5\n5\n5\n5\n5\n5\n5\n5\n27\nfemale\n1\n4\nGood.\n");
  EXPECT_EQ(rc, 0) << shown;
  EXPECT_NE(shown.find("resumed: 3 answered before"), std::string::npos) << shown;
  EXPECT_NE(shown.find("[4/19] The match of speech and gesture in content"), std::string::npos)
      << shown;
  a = readAnswers(log);
  EXPECT_TRUE(a.complete);
  EXPECT_EQ(a.participant, "P03");
  EXPECT_EQ(a.condition, 2);
  EXPECT_EQ(a.values.size(), 19u);
  EXPECT_EQ(a.values.at("age"), "27");
  EXPECT_EQ(a.values.at("gender"), "female");
  EXPECT_EQ(a.values.at("comments"), "Good.");
  // The log is this participant's: another, or another condition, is refused.
  std::tie(rc, shown) = answer(f, "P04", 2, log, "3\n");
  EXPECT_EQ(rc, 1);
  EXPECT_NE(shown.find("belongs to participant 'P03' in condition 2"), std::string::npos);
  // Condition 1 skips the gesture items but quantity.
  std::tie(rc, shown) = answer(f, "P05", 1, (dir / "P05.answers.jsonl").string(), "q\n");
  EXPECT_NE(shown.find("14 questions"), std::string::npos) << shown;
  fs::remove_all(dir);
}

// Reading answers for the analysis changes nothing: a missing file is not created, a cut-off
// last line is dropped from what is read but stays in the file (an archived study folder may be
// read-only).
TEST(StudyForm, ReadingAnswersLeavesTheFilesAsTheyAre) {
  const fs::path dir = fs::temp_directory_path() / ("coverbal-read-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path missing = dir / "nobody.answers.jsonl";
  const Answers none = readAnswers(missing.string());
  EXPECT_TRUE(none.values.empty());
  EXPECT_FALSE(fs::exists(missing));
  const fs::path cut = dir / "P01.answers.jsonl";
  const std::string text =
      "{\"seq\":1,\"event\":\"questionnaire_start\",\"participant\":\"P01\",\"condition\":2}\n"
      "{\"seq\":2,\"event\":\"answer\",\"item\":\"friendly\",\"value\":\"4\"}\n"
      "{\"seq\":3,\"event\":\"answ";
  { std::ofstream(cut, std::ios::binary) << text; }
  const Answers a = readAnswers(cut.string());
  EXPECT_EQ(a.participant, "P01");
  EXPECT_EQ(a.values.at("friendly"), "4");
  std::ifstream in(cut, std::ios::binary);
  std::stringstream back;
  back << in.rdbuf();
  EXPECT_EQ(back.str(), text);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace coverbal::study
