// The study's assignment of participants to conditions (assignment.hpp, issue 25 item 1):
// blocked randomisation per stratum gives equal counts, the same seed the same file.
#include "host/study/assignment.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace coverbal::study {
namespace {

TEST(Assignment, ThePapersSixtyAreBalancedPerConditionAndGender) {
  AssignmentOptions o;
  o.participants = 60;
  o.seed = 2012;
  o.strata = {"female", "male"};
  const Assignment a = assign(o);
  ASSERT_EQ(a.rows.size(), 60u);
  std::map<std::pair<std::string, int>, int> count;
  std::set<std::string> ids;
  for (const auto& r : a.rows) {
    ++count[{r.stratum, r.condition}];
    ids.insert(r.participant);
  }
  EXPECT_EQ(ids.size(), 60u);
  for (const char* s : {"female", "male"})
    for (int c = 1; c <= 3; ++c) EXPECT_EQ((count[{s, c}]), 10) << s << " " << c;
  // Every block holds each condition once: balanced at every multiple of 3 within a stratum.
  std::map<std::pair<std::string, int>, std::set<int>> blocks;
  for (const auto& r : a.rows) blocks[{r.stratum, r.block}].insert(r.condition);
  EXPECT_EQ(blocks.size(), 20u);
  for (const auto& [k, conds] : blocks) EXPECT_EQ(conds, (std::set<int>{1, 2, 3}));
  EXPECT_EQ(a.rows.front().participant, "F01");
  EXPECT_EQ(a.rows.back().participant, "M30");
  EXPECT_NE(a.find("M07"), nullptr);
  EXPECT_EQ(a.find("P07"), nullptr);
}

TEST(Assignment, TheSameSeedGivesTheSameFileAnotherSeedAnother) {
  AssignmentOptions o;
  o.participants = 30;
  o.seed = 7;
  const std::string a = toCsv(assign(o));
  EXPECT_EQ(toCsv(assign(o)), a);
  o.seed = 8;
  EXPECT_NE(toCsv(assign(o)), a);
  // Across machines: the committed file (written by `coverbal study assign --participants 12
  // --seed 7 --balance gender`) is what this build makes from the same options.
  AssignmentOptions g;
  g.participants = 12;
  g.seed = 7;
  g.strata = {"female", "male"};
  std::ifstream f("tests/host/study/fixtures/assignment_12_seed7_gender.csv", std::ios::binary);
  ASSERT_TRUE(f) << "run from the repository root";
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(ss.str(), toCsv(assign(g)));
}

TEST(Assignment, TheFileReadsBackAndBadFilesNameTheirLine) {
  const auto dir = std::filesystem::temp_directory_path() / "coverbal-assignment-test";
  std::filesystem::create_directories(dir);
  AssignmentOptions o;
  o.participants = 9;
  o.seed = 3;
  const Assignment a = assign(o);
  { std::ofstream(dir / "a.csv") << toCsv(a); }
  const Assignment b = readAssignment((dir / "a.csv").string());
  ASSERT_EQ(b.rows.size(), a.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(b.rows[i].participant, a.rows[i].participant);
    EXPECT_EQ(b.rows[i].condition, a.rows[i].condition);
    EXPECT_EQ(b.rows[i].block, a.rows[i].block);
  }
  {
    std::ofstream(dir / "bad.csv") << "participant,stratum,condition,block\nP01,,congruent,1\n"
                                      "P02,,sideways,1\n";
  }
  try {
    readAssignment((dir / "bad.csv").string());
    ADD_FAILURE() << "read a bad condition";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3: error: condition 'sideways'"),
              std::string::npos)
        << e.what();
  }
  { std::ofstream(dir / "dup.csv") << "participant,stratum,condition,block\nP01,,1,1\nP01,,2,1\n"; }
  EXPECT_THROW(readAssignment((dir / "dup.csv").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(Assignment, CountsThatCannotBeBalancedAreRefused) {
  AssignmentOptions o;
  o.participants = 61;
  o.seed = 1;
  EXPECT_THROW(assign(o), std::invalid_argument);
  o.participants = 60;
  o.strata = {"a", "b", "c", "d"};  // 60 / (4 × 3) = 5: fine
  EXPECT_NO_THROW(assign(o));
  o.participants = 18;  // not a multiple of 12
  EXPECT_THROW(assign(o), std::invalid_argument);
  o.strata = {"a", "a"};
  o.participants = 12;
  EXPECT_THROW(assign(o), std::invalid_argument);
  o.strata.clear();
  o.conditions = 1;
  EXPECT_THROW(assign(o), std::invalid_argument);
}

}  // namespace
}  // namespace coverbal::study
