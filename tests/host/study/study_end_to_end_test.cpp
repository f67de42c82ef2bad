// The whole study from one tool (issue 25 item 4): a synthetic study of 12 participants through
// assign → run (the Wizard-of-Oz console driven through its keys, the simulated robot performing)
// → questionnaire (scripted keystrokes) → analyze of the study folder, the tables checked against
// a hand computation.
#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "host/conditions/place_bindings.hpp"
#include "host/murml/task_space.hpp"
#include "host/study/analysis.hpp"
#include "host/study/assignment.hpp"
#include "host/study/report.hpp"
#include "host/study/sim_performer.hpp"
#include "host/study/study_dir.hpp"
#include "host/study/study_form.hpp"
#include "shared/config/hardware_config.hpp"
#include "tests/host/study/console_test_support.hpp"

namespace coverbal::study {
namespace {

namespace fs = std::filesystem;
using namespace console_test;

// Keystrokes for the questionnaire of a participant in `condition` (1..3), the k-th of it: every
// scale item is answered condition + k % 2 (so per condition the answers are c, c+1, c, c+1 for
// the four participants, M = c + 0.5 and SD = sqrt(1/3)), then age, gender, the two scales, a
// comment.
std::string keystrokes(const StudyForm& f, int condition, int k) {
  std::string s;
  for (const auto& q : f.questions) {
    if (!f.askedIn(q, condition)) continue;
    switch (q.kind) {
      case FormQuestion::Kind::kScale:
        s += std::to_string(condition + k % 2) + "\n";
        break;
      case FormQuestion::Kind::kInteger:
        s += std::to_string(20 + k) + "\n";
        break;
      case FormQuestion::Kind::kChoice:
        s += "1\n";
        break;
      case FormQuestion::Kind::kText:
        s += "fine\n";
        break;
    }
  }
  return s;
}

TEST(StudyEndToEnd, AssignRunQuestionnaireAnalyze) {
  const fs::path dir = fs::temp_directory_path() / ("coverbal-e2e-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // 1. Assignment: 12 participants, gender-balanced, 4 per condition.
  AssignmentOptions ao;
  ao.participants = 12;
  ao.seed = 2026;
  ao.strata = {"female", "male"};
  { std::ofstream(dir / "assignment.csv") << toCsv(assign(ao)); }
  const Assignment as = readAssignment((dir / "assignment.csv").string());
  ASSERT_EQ(as.rows.size(), 12u);

  const conditions::Scenario s = conditions::loadScenario("examples/kitchen/kitchen.scenario.json");
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  const StudyForm form = loadStudyForm("examples/kitchen/kitchen.study.json");
  std::array<int, 3> seen{};
  for (const Assignment::Row& row : as.rows) {
    // 2. The session: the greeting skipped, the first instruction performed on the simulated
    // robot, then quit.
    const auto condition = static_cast<conditions::Condition>(row.condition - 1);
    const conditions::ConditionPlan plan = conditions::planCondition(s, condition);
    std::unique_ptr<Performer> perf =
        makeSimPerformer((dir / (row.participant + "-performed")).string());
    {
      SessionLog log((dir / (row.participant + ".jsonl")).string());
      ConsoleSession cs;
      cs.scenario = &s;
      cs.plan = &plan;
      cs.participant = row.participant;
      cs.bindings = conditions::placeBindings(s, murml::TaskSpace(robot));
      cs.performer = perf.get();
      cs.log = &log;
      PipedConsole console(cs);
      ASSERT_TRUE(console.ok());
      ASSERT_TRUE(console.waitFor("next: greeting", 60)) << console.out();
      console.key('s');
      ASSERT_TRUE(console.waitFor("next: instruction1", 60)) << console.out();
      console.key('n');
      ASSERT_TRUE(console.waitFor("done: instruction1", 300)) << console.out();
      console.key('q');
      EXPECT_EQ(console.join(), 0);
    }
    // 3. The questionnaire, typed.
    {
      const std::string typed = keystrokes(form, row.condition, seen[row.condition - 1]++);
      int in[2], out[2];
      ASSERT_EQ(::pipe(in), 0);
      ASSERT_EQ(::pipe(out), 0);
      ::fcntl(out[1], F_SETPIPE_SZ, 1 << 20);
      ASSERT_EQ(::write(in[1], typed.data(), typed.size()), static_cast<ssize_t>(typed.size()));
      ::close(in[1]);
      SessionLog answers((dir / (row.participant + ".answers.jsonl")).string());
      QuestionnaireSession qs{&form, row.participant, row.condition, &answers, in[0], out[1]};
      EXPECT_EQ(runQuestionnaire(qs), 0) << row.participant;
      for (int fd : {in[0], out[0], out[1]}) ::close(fd);
    }
  }
  EXPECT_EQ(seen, (std::array<int, 3>{4, 4, 4}));

  // 4. The analysis of the folder.
  const StudyData data = readStudyDir(dir.string(), form);
  ASSERT_EQ(data.participants.size(), 12u);
  for (const ParticipantRecord& p : data.participants) {
    EXPECT_TRUE(p.complete) << p.id;
    EXPECT_EQ(p.done, 1) << p.id;
    EXPECT_FALSE(p.stratum.empty());
    // Unimodal performs no gesture: nothing to measure; the others have their two, measured or
    // missed (instruction 1's two-handed iconic can miss its onset: issue 21).
    EXPECT_EQ(p.sync_errors_ms.size() + static_cast<std::size_t>(p.missed),
              p.condition == 1 ? 0u : 2u)
        << p.id;
  }
  const Analysis an = analyze(data.responses);
  EXPECT_EQ(an.participants, (std::array<int, 3>{4, 4, 4}));
  const ItemAnalysis* sym = nullptr;
  const ItemAnalysis* timing = nullptr;
  for (const auto& it : an.items) {
    if (it.item == "sympathetic") sym = &it;
    if (it.item == "timing_match") timing = &it;
  }
  ASSERT_NE(sym, nullptr);
  ASSERT_NE(timing, nullptr);
  // By hand: per condition c the answers c, c+1, c, c+1: M = c + 0.5, SD = sqrt(1/3).
  const double sd = std::sqrt(1.0 / 3.0);
  for (int c = 0; c < 3; ++c) {
    ASSERT_TRUE(sym->groups[static_cast<std::size_t>(c)]);
    EXPECT_EQ(sym->groups[static_cast<std::size_t>(c)]->n, 4);
    EXPECT_NEAR(sym->groups[static_cast<std::size_t>(c)]->mean, c + 1.5, 1e-12);
    EXPECT_NEAR(sym->groups[static_cast<std::size_t>(c)]->sd, sd, 1e-12);
  }
  // Equal variances: Student's t; 1–3: diff −2, SE = sd · sqrt(2/4), t(6) = −2 / SE; d = −2 / sd.
  const PairComparison& p13 = sym->pairs.at(1);
  EXPECT_EQ(p13.chosen, ChosenTest::kStudent);
  EXPECT_NEAR(p13.student.df, 6.0, 1e-12);
  EXPECT_NEAR(p13.student.t, -2.0 / (sd * std::sqrt(0.5)), 1e-9);
  EXPECT_NEAR(p13.d, -2.0 / sd, 1e-9);
  // The timing item is not asked in condition 1.
  EXPECT_FALSE(timing->groups[0]);
  EXPECT_EQ(timing->pairs.size(), 1u);
  const std::string text = formatText(an) + participantsText(data);
  EXPECT_NE(text.find("t(6) = -4.90"), std::string::npos) << text;
  EXPECT_NE(participantsCsv(data, form).find(",2,female,yes,1,0,0,2,"), std::string::npos)
      << participantsCsv(data, form);
  EXPECT_NE(participantsCsv(data, form).find(",1,female,yes,1,0,0,0,0,,,"), std::string::npos)
      << participantsCsv(data, form);

  // A duplicate participant (the same answers again under another name) is refused.
  fs::copy_file(dir / (as.rows[0].participant + ".answers.jsonl"), dir / "X99.answers.jsonl");
  EXPECT_THROW(readStudyDir(dir.string(), form), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace coverbal::study
