#include "host/study/study_dir.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "host/study/assignment.hpp"
#include "host/study/session_log.hpp"

namespace coverbal::study {

namespace fs = std::filesystem;

namespace {

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", x);
  return b;
}

struct SyncFigures {
  double mean_abs = 0.0, worst = 0.0, within = 0.0;
};
SyncFigures figures(const std::vector<double>& e) {
  SyncFigures f;
  if (e.empty()) return f;
  int in = 0;
  for (double x : e) {
    f.mean_abs += std::abs(x);
    f.worst = std::max(f.worst, std::abs(x));
    in += std::abs(x) <= 20.0;
  }
  f.mean_abs /= static_cast<double>(e.size());
  f.within = static_cast<double>(in) / static_cast<double>(e.size());
  return f;
}

}  // namespace

StudyData readStudyDir(const std::string& dir, const StudyForm& form) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir + ": error: not a study folder");
  StudyData d;
  d.dir = dir;
  std::map<std::string, ParticipantRecord> by_id;
  std::map<std::string, std::string> answers_file, session_file;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::optional<Assignment> assignment;
  if (fs::exists(fs::path(dir) / "assignment.csv"))
    assignment = readAssignment((fs::path(dir) / "assignment.csv").string());
  for (const fs::path& f : files) {
    const std::string name = f.filename().string();
    if (endsWith(name, ".answers.jsonl")) {
      const Answers a = readAnswers(f.string());
      const std::string stem = name.substr(0, name.size() - std::string(".answers.jsonl").size());
      if (a.participant.empty()) {
        d.notes.push_back(f.string() + ": no questionnaire started; skipped");
        continue;
      }
      if (a.participant != stem)
        throw std::runtime_error(f.string() + ": error: holds participant '" + a.participant +
                                 "', not '" + stem + "' as its name says (mixed files?)");
      if (!answers_file.emplace(a.participant, f.string()).second)
        throw std::runtime_error(f.string() + ": error: participant '" + a.participant +
                                 "' answered twice (also " + answers_file[a.participant] + ")");
      ParticipantRecord& p = by_id[a.participant];
      p.id = a.participant;
      if (p.condition != 0 && p.condition != a.condition)
        throw std::runtime_error(f.string() + ": error: participant '" + p.id +
                                 "' answered in condition " + std::to_string(a.condition) +
                                 " but was performed for in condition " +
                                 std::to_string(p.condition));
      p.condition = a.condition;
      p.answered = true;
      p.complete = a.complete;
      p.answers = a.values;
    } else if (endsWith(name, ".jsonl")) {
      const std::vector<json::Value> lines = readLogLines(f.string());
      const std::string stem = name.substr(0, name.size() - 6);
      std::string who;
      int condition = 0;
      ParticipantRecord scratch;
      for (const json::Value& line : lines) {
        const std::string event = line.stringOr("event", "");
        if (event == "session_start") {
          who = line.at("participant").asString();
          const auto c = parseCondition(line.at("condition").asString());
          condition = c ? *c + 1 : 0;
        } else if (event == "done" || event == "aborted" || event == "failed") {
          (event == "done"      ? scratch.done
           : event == "aborted" ? scratch.aborted
                                : scratch.failed)++;
          if (event == "done")
            if (const json::Value* s = line.find("sync_errors"))
              for (const auto& g : s->asArray()) {
                const json::Value* m = g.find("missed");
                if (m && m->asBool())
                  ++scratch.missed;
                else
                  scratch.sync_errors_ms.push_back(g.at("stroke_minus_affiliate_ms").asNumber());
              }
        }
      }
      if (who.empty()) continue;  // not a session log
      if (who != stem)
        throw std::runtime_error(f.string() + ": error: the session of participant '" + who +
                                 "', not '" + stem + "' as its name says (mixed files?)");
      if (!session_file.emplace(who, f.string()).second)
        throw std::runtime_error(f.string() + ": error: participant '" + who +
                                 "' has two session logs");
      ParticipantRecord& p = by_id[who];
      p.id = who;
      if (p.condition != 0 && p.condition != condition)
        throw std::runtime_error(f.string() + ": error: participant '" + who +
                                 "' was performed for in condition " + std::to_string(condition) +
                                 " but answered in condition " + std::to_string(p.condition));
      p.condition = condition;
      p.session = true;
      p.done = scratch.done;
      p.aborted = scratch.aborted;
      p.failed = scratch.failed;
      p.sync_errors_ms = std::move(scratch.sync_errors_ms);
      p.missed = scratch.missed;
    }
  }
  if (answers_file.empty())
    throw std::runtime_error(dir +
                             ": error: no questionnaire answers (*.answers.jsonl) in the "
                             "folder");
  for (auto& [id, p] : by_id) {
    if (assignment) {
      const Assignment::Row* row = assignment->find(id);
      if (!row)
        throw std::runtime_error(dir + "/assignment.csv: error: participant '" + id +
                                 "' took part but is not in the assignment");
      if (row->condition != p.condition)
        throw std::runtime_error(dir + "/assignment.csv: error: participant '" + id +
                                 "' is assigned to condition " + std::to_string(row->condition) +
                                 " but took part in condition " + std::to_string(p.condition));
      p.stratum = row->stratum;
    }
    if (p.answered && !p.complete) d.notes.push_back(id + ": questionnaire not complete");
    if (!p.answered) d.notes.push_back(id + ": a session without answers; not in the analysis");
    if (!p.session) d.notes.push_back(id + ": answers without a session log");
    d.participants.push_back(p);
  }
  // The responses: the form's items, as RESPONSES.csv would give them.
  for (const auto& q : form.questions)
    if (q.item) d.responses.items.push_back(q.id);
  d.responses.values.resize(d.responses.items.size());
  for (const ParticipantRecord& p : d.participants) {
    if (!p.answered || p.condition < 1 || p.condition > kNumConditions) continue;
    const auto c = static_cast<std::size_t>(p.condition - 1);
    ++d.responses.participants[c];
    for (std::size_t i = 0; i < d.responses.items.size(); ++i) {
      const auto it = p.answers.find(d.responses.items[i]);
      if (it != p.answers.end()) d.responses.values[i][c].push_back(std::stod(it->second));
    }
  }
  return d;
}

std::string participantsCsv(const StudyData& d, const StudyForm& form) {
  std::string s =
      "participant,condition,stratum,questionnaire_complete,utterances_done,aborted,failed,"
      "gestures,missed,mean_abs_sync_ms,worst_abs_sync_ms,within_20ms";
  for (const auto& q : form.questions) s += "," + q.id;
  s += "\n";
  for (const auto& p : d.participants) {
    const SyncFigures f = figures(p.sync_errors_ms);
    s += p.id + "," + std::to_string(p.condition) + "," + p.stratum + "," +
         (p.complete ? "yes" : "no") + "," + std::to_string(p.done) + "," +
         std::to_string(p.aborted) + "," + std::to_string(p.failed) + "," +
         std::to_string(p.sync_errors_ms.size() + static_cast<std::size_t>(p.missed)) + "," +
         std::to_string(p.missed) + ",";
    if (!p.sync_errors_ms.empty())
      s += num(f.mean_abs) + "," + num(f.worst) + "," + num(f.within);
    else
      s += ",,";
    for (const auto& q : form.questions) {
      const auto it = p.answers.find(q.id);
      std::string v = it == p.answers.end() ? "" : it->second;
      if (v.find_first_of(",\"\n") != std::string::npos) {
        std::string quoted = "\"";
        for (char c : v) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        v = quoted + "\"";
      }
      s += "," + v;
    }
    s += "\n";
  }
  return s;
}

std::string participantsText(const StudyData& d) {
  std::string s =
      "\nParticipants (executed behaviour from the session logs; |sync| = |stroke − "
      "affiliate|):\n";
  char b[256];
  for (const auto& p : d.participants) {
    const SyncFigures f = figures(p.sync_errors_ms);
    std::snprintf(b, sizeof b, "  %-8s cond %d %-8s %-10s %2d done %d aborted %d failed",
                  p.id.c_str(), p.condition, p.stratum.c_str(),
                  p.complete ? "answered" : (p.answered ? "incomplete" : "no answers"), p.done,
                  p.aborted, p.failed);
    s += b;
    if (!p.sync_errors_ms.empty() || p.missed > 0) {
      std::snprintf(b, sizeof b,
                    "  %zu gestures (%d missed), mean |sync| %.1f ms, worst %.1f ms, %.0f %% "
                    "within ±20 ms",
                    p.sync_errors_ms.size() + static_cast<std::size_t>(p.missed), p.missed,
                    f.mean_abs, f.worst, 100.0 * f.within);
      s += b;
    }
    s += "\n";
  }
  for (const auto& n : d.notes) s += "  note: " + n + "\n";
  return s;
}

}  // namespace coverbal::study
