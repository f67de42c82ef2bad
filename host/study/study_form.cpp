#include "host/study/study_form.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <set>
#include <stdexcept>

#include "shared/util/json.hpp"

namespace coverbal::study {

namespace {

void say(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    text.remove_prefix(static_cast<std::size_t>(n));
  }
}

// One line from fd (without its newline); nullopt at the end of input.
std::optional<std::string> readLine(int fd) {
  std::string line;
  char c = 0;
  for (;;) {
    const ssize_t n = ::read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return line.empty() ? std::nullopt : std::optional<std::string>(line);
    if (c == '\n') break;
    if (c != '\r') line.push_back(c);
  }
  return line;
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return "";
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

std::optional<int> wholeNumber(std::string_view s) {
  int v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || s.empty()) return std::nullopt;
  return v;
}

FormQuestion readQuestion(const json::Value& v, const std::string& section, bool item,
                          int scale_min, int scale_max) {
  FormQuestion q;
  q.id = v.at("id").asString("the question's id");
  q.text = v.at("text").asString("the question's text");
  q.section = section;
  q.item = item;
  q.min = scale_min;
  q.max = scale_max;
  const std::string type = v.stringOr("type", "scale");
  if (type == "scale") {
    q.kind = FormQuestion::Kind::kScale;
  } else if (type == "integer") {
    q.kind = FormQuestion::Kind::kInteger;
    q.min = static_cast<int>(v.at("min").asInt("the smallest answer"));
    q.max = static_cast<int>(v.at("max").asInt("the largest answer"));
  } else if (type == "choice") {
    q.kind = FormQuestion::Kind::kChoice;
    for (const auto& c : v.at("choices").asArray("the choices")) q.choices.push_back(c.asString());
    if (q.choices.size() < 2 || q.choices.size() > 9)
      throw std::runtime_error(v.error("a choice offers 2..9 answers"));
  } else if (type == "text") {
    q.kind = FormQuestion::Kind::kText;
  } else {
    throw std::runtime_error(
        v.error("type '" + type + "': expected scale, integer, choice or text"));
  }
  if (const json::Value* a = v.find("anchors")) {
    for (const auto& x : a->asArray("the scale's anchors")) q.anchors.push_back(x.asString());
    if (q.anchors.size() != 2) throw std::runtime_error(a->error("anchors: [low, high]"));
  }
  if (const json::Value* c = v.find("conditions"))
    for (const auto& x : c->asArray("the conditions it is asked in"))
      q.conditions.push_back(static_cast<int>(x.asInt("a condition number")));
  if (q.min > q.max) throw std::runtime_error(v.error("min must not exceed max"));
  return q;
}

std::string prompt(const FormQuestion& q, std::size_t k, std::size_t n) {
  // Appended piece by piece (GCC 12 warns falsely on literal + temporary string).
  std::string p = "[";
  p.append(std::to_string(k)).append("/").append(std::to_string(n)).append("] ").append(q.text);
  switch (q.kind) {
    case FormQuestion::Kind::kScale:
      p.append(" (").append(std::to_string(q.min));
      if (!q.anchors.empty()) p.append(" = ").append(q.anchors[0]);
      p.append(" … ").append(std::to_string(q.max));
      if (!q.anchors.empty()) p.append(" = ").append(q.anchors[1]);
      p.append(")");
      break;
    case FormQuestion::Kind::kInteger:
      p.append(" (").append(std::to_string(q.min)).append("–").append(std::to_string(q.max));
      p.append(")");
      break;
    case FormQuestion::Kind::kChoice:
      p.append(" (");
      for (std::size_t i = 0; i < q.choices.size(); ++i) {
        if (i) p.append(", ");
        p.append(std::to_string(i + 1)).append(" ").append(q.choices[i]);
      }
      p.append(")");
      break;
    case FormQuestion::Kind::kText:
      p.append(" (one line; empty: nothing)");
      break;
  }
  return p.append(": ");
}

}  // namespace

bool StudyForm::askedIn(const FormQuestion& q, int condition) const {
  return q.conditions.empty() ||
         std::find(q.conditions.begin(), q.conditions.end(), condition) != q.conditions.end();
}

const FormQuestion* StudyForm::find(std::string_view id) const {
  for (const auto& q : questions)
    if (q.id == id) return &q;
  return nullptr;
}

StudyForm loadStudyForm(const std::string& path) {
  const json::Value root = json::parseFile(path);
  StudyForm f;
  f.path = path;
  int lo = 1, hi = 5;
  if (const json::Value* s = root.find("scale")) {
    lo = static_cast<int>(s->at("min").asInt("the scale's minimum"));
    hi = static_cast<int>(s->at("max").asInt("the scale's maximum"));
  }
  for (const auto& sec : root.at("sections").asArray("the questionnaire's sections")) {
    const std::string title = sec.at("title").asString("the section's title");
    for (const auto& q : sec.at("items").asArray("the section's items"))
      f.questions.push_back(readQuestion(q, title, true, lo, hi));
  }
  if (const json::Value* d = root.find("demographics"))
    for (const auto& q : d->asArray("the demographic questions"))
      f.questions.push_back(readQuestion(q, "About you", false, lo, hi));
  if (const json::Value* t = root.find("free_text"))
    for (const auto& q : t->asArray("the free-text questions")) {
      FormQuestion x = readQuestion(q, "Comments", false, lo, hi);
      x.kind = FormQuestion::Kind::kText;
      f.questions.push_back(std::move(x));
    }
  std::set<std::string> ids;
  for (const auto& q : f.questions)
    if (!ids.insert(q.id).second)
      throw std::runtime_error(path + ": error: question id '" + q.id + "' twice");
  if (f.questions.empty()) throw std::runtime_error(path + ": error: the form asks nothing");
  return f;
}

std::optional<std::string> validateAnswer(const FormQuestion& q, std::string_view typed,
                                          std::string* why) {
  const std::string t = trim(typed);
  switch (q.kind) {
    case FormQuestion::Kind::kScale:
    case FormQuestion::Kind::kInteger: {
      const auto v = wholeNumber(t);
      if (v && *v >= q.min && *v <= q.max) return std::to_string(*v);
      if (why)
        *why = "expected a whole number from " + std::to_string(q.min) + " to " +
               std::to_string(q.max) + ", got '" + t + "'";
      return std::nullopt;
    }
    case FormQuestion::Kind::kChoice: {
      const auto v = wholeNumber(t);
      if (v && *v >= 1 && *v <= static_cast<int>(q.choices.size()))
        return q.choices[static_cast<std::size_t>(*v - 1)];
      for (const auto& c : q.choices)
        if (c == t) return c;
      if (why)
        *why = "expected 1.." + std::to_string(q.choices.size()) +
               " (or the answer's name), got '" + t + "'";
      return std::nullopt;
    }
    case FormQuestion::Kind::kText:
      if (t.size() <= 2000) return t;
      if (why) *why = "at most 2000 characters";
      return std::nullopt;
  }
  return std::nullopt;
}

namespace {

// What the lines of an answers log say (the last answer to each question counts).
Answers answersOf(const std::vector<json::Value>& lines) {
  Answers a;
  for (const json::Value& line : lines) {
    const std::string event = line.stringOr("event", "");
    if (event == "questionnaire_start") {
      a.participant = line.at("participant").asString();
      a.condition = static_cast<int>(line.at("condition").asInt());
    } else if (event == "answer") {
      a.values[line.at("item").asString()] = line.at("value").asString();
    } else if (event == "complete") {
      a.complete = true;
    }
  }
  return a;
}

}  // namespace

Answers readAnswers(const std::string& log_path) {
  return answersOf(readLogLines(log_path));
}

int runQuestionnaire(const QuestionnaireSession& s) {
  const StudyForm& form = *s.form;
  const Answers before = answersOf(s.log->previous());
  std::map<std::string, std::string> answered = before.values;
  const std::string& logged_participant = before.participant;
  const int logged_condition = before.condition;
  if (!logged_participant.empty() &&
      (logged_participant != s.participant || logged_condition != s.condition)) {
    say(s.out_fd, s.log->path() + " belongs to participant '" + logged_participant +
                      "' in condition " + std::to_string(logged_condition) + ", not '" +
                      s.participant + "' in " + std::to_string(s.condition) + "\n");
    return 1;
  }
  if (logged_participant.empty())
    s.log->append(LogLine("questionnaire_start")
                      .str("participant", s.participant)
                      .integer("condition", s.condition)
                      .str("form", form.path));
  std::vector<const FormQuestion*> asked;
  for (const auto& q : form.questions)
    if (form.askedIn(q, s.condition)) asked.push_back(&q);
  say(s.out_fd, "Questionnaire for " + s.participant + ": " + std::to_string(asked.size()) +
                    " questions, one answer per line (b: back, q: stop and resume later).\n");
  if (!answered.empty())
    say(s.out_fd, "resumed: " + std::to_string(answered.size()) + " answered before\n");
  std::string section;
  std::size_t k = 0;
  while (k < asked.size()) {
    const FormQuestion& q = *asked[k];
    if (answered.count(q.id)) {
      ++k;
      continue;
    }
    if (q.section != section) {
      section = q.section;
      say(s.out_fd, "\n" + section + "\n");
    }
    say(s.out_fd, prompt(q, k + 1, asked.size()));
    const auto line = readLine(s.in_fd);
    if (!line || trim(*line) == "q") {
      say(s.out_fd, "\nstopped: " + std::to_string(answered.size()) + " of " +
                        std::to_string(asked.size()) +
                        " answered; run the same command again to go on\n");
      return 3;
    }
    if (trim(*line) == "b") {
      if (k > 0) {
        --k;
        answered.erase(asked[k]->id);  // asked again; its new answer is the one that counts
        section.clear();
      }
      continue;
    }
    std::string why;
    const auto v = validateAnswer(q, *line, &why);
    if (!v) {
      say(s.out_fd, "  " + why + "\n");
      continue;
    }
    s.log->append(LogLine("answer").str("item", q.id).str("value", *v));
    answered[q.id] = *v;
    ++k;
  }
  s.log->append(LogLine("complete").integer("answers", static_cast<long long>(answered.size())));
  say(s.out_fd, "\nThank you: all " + std::to_string(asked.size()) + " questions answered.\n");
  return 0;
}

}  // namespace coverbal::study
