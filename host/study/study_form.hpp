// The study's questionnaire as a form: its items and scales come from a study file (JSON, beside
// the scenario: examples/kitchen/kitchen.study.json holds the paper's Tables 1 and 2 and the
// demographics), so a new study changes the file, not the code. `coverbal study questionnaire`
// asks it on the terminal, keyboard only: one answer per line, each validated as it is typed
// and written to the participant's answers log (a SessionLog: write + fsync per line), so a
// session cut off anywhere resumes at the first unanswered question.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "host/study/session_log.hpp"

namespace coverbal::study {

struct FormQuestion {
  enum class Kind { kScale, kInteger, kChoice, kText };
  Kind kind = Kind::kScale;
  std::string id;                    // the column of RESPONSES.csv
  std::string text;                  // as the participant reads it
  std::string section;               // its heading
  int min = 1, max = 5;              // kScale, kInteger
  std::vector<std::string> anchors;  // kScale: what min and max mean
  std::vector<std::string> choices;  // kChoice
  std::vector<int> conditions;       // 1-based; empty: asked in every condition
  bool item = false;                 // a questionnaire item (analysed), not a demographic
};

struct StudyForm {
  std::string path;
  std::vector<FormQuestion> questions;  // in the order they are asked
  bool askedIn(const FormQuestion& q, int condition) const;
  const FormQuestion* find(std::string_view id) const;
};

// Throws std::runtime_error "file:line:col: error: …" for a file that is not such a form.
StudyForm loadStudyForm(const std::string& path);

// The stored value of a typed answer, or nullopt with `why` set to what was expected.
std::optional<std::string> validateAnswer(const FormQuestion& q, std::string_view typed,
                                          std::string* why);

struct QuestionnaireSession {
  const StudyForm* form = nullptr;
  std::string participant;
  int condition = 0;  // 1-based
  SessionLog* log = nullptr;
  int in_fd = 0;   // one answer per line; "b" goes back one question, "q" stops (resumable)
  int out_fd = 1;  // the form
};

// 0: complete; 1: the log belongs to another participant or condition (said on out_fd); 3:
// stopped before the end (q or end of input; run again to resume).
int runQuestionnaire(const QuestionnaireSession& s);

// What an answers log holds: the last answer given to each question.
struct Answers {
  std::string participant;
  int condition = 0;
  std::map<std::string, std::string> values;
  bool complete = false;
};
Answers readAnswers(const std::string& log_path);

}  // namespace coverbal::study
