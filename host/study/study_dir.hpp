// A study's folder as the tools leave it (default study-sessions/): assignment.csv (study
// assign), P.jsonl session logs (study run), P.answers.jsonl questionnaires (study
// questionnaire), P-performed/ output folders. `coverbal analyze STUDYDIR` reads it directly:
// the answers become the analysis' responses, and each participant's executed behaviour (sync
// errors of the utterances performed) is joined to their answers by participant id.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "host/study/questionnaire.hpp"
#include "host/study/study_form.hpp"

namespace coverbal::study {

struct ParticipantRecord {
  std::string id;
  int condition = 0;  // 1-based
  std::string stratum;
  bool answered = false, complete = false;
  std::map<std::string, std::string> answers;
  // From the session log: utterances done, aborted, failed; each gesture's stroke − affiliate (ms).
  bool session = false;
  int done = 0, aborted = 0, failed = 0;
  std::vector<double> sync_errors_ms;
  int missed = 0;  // arm strokes whose onset was never reached
};

struct StudyData {
  std::string dir;
  std::vector<ParticipantRecord> participants;  // by id
  Responses responses;                          // the form's items, from the answers
  std::vector<std::string> notes;  // incomplete questionnaires, sessions without answers, …
};

// Throws std::runtime_error naming the file for what makes the folder inconsistent: a
// participant with two answer files or two session logs, a file whose participant is not its
// name's, conditions that disagree between the assignment, the session and the answers, no
// answers at all.
StudyData readStudyDir(const std::string& dir, const StudyForm& form);

// One row per participant: condition, stratum, questionnaire complete, utterances done/aborted/
// failed, gestures measured, mean and worst |sync error| (ms), share within ±20 ms, and every
// answer.
std::string participantsCsv(const StudyData& d, const StudyForm& form);
std::string participantsText(const StudyData& d);

}  // namespace coverbal::study
