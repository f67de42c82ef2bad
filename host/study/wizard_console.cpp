#include "host/study/wizard_console.hpp"

#include "host/murml/lexicon.hpp"

#include <poll.h>
#include <filesystem>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <optional>
#include <sstream>
#include <thread>

namespace coverbal::study {

namespace {

// An utterance's own speech in the study's speech folder: <id>.wav with <id>.pho (MBROLA) or
// <id>.realised_durations (MaryTTS) beside it.
speech::SpeechSource speechFromDir(speech::SpeechSource base, const std::string& dir,
                                   const std::string& id) {
  namespace fs = std::filesystem;
  base.audio_path = (fs::path(dir) / (id + ".wav")).string();
  for (const char* ext : {".pho", ".realised_durations"}) {
    const fs::path d = fs::path(dir) / (id + ext);
    if (fs::exists(d)) base.durations_path = d.string();
  }
  if (base.durations_path.empty())
    throw std::runtime_error(dir + " has neither " + id + ".pho nor " + id +
                             ".realised_durations for the audio " + base.audio_path);
  return base;
}

class RawTerminal {
 public:
  explicit RawTerminal(int fd) : fd_(fd) {
    if (::isatty(fd) == 0 || ::tcgetattr(fd, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    raw.c_cc[VMIN] = 1;
    raw.c_cc[VTIME] = 0;
    active_ = ::tcsetattr(fd, TCSANOW, &raw) == 0;
  }
  ~RawTerminal() {
    if (active_) ::tcsetattr(fd_, TCSANOW, &saved_);
  }
  RawTerminal(const RawTerminal&) = delete;
  RawTerminal& operator=(const RawTerminal&) = delete;

 private:
  int fd_;
  termios saved_{};
  bool active_ = false;
};

class Display {
 public:
  explicit Display(int fd) : fd_(fd) {}
  void print(const std::string& s) const {
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(fd_, s.data() + done, s.size() - done);
      if (n <= 0) return;  // the display is gone; the log still has everything
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  int fd_;
};

std::string jsonStringArray(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) s += ',';
    s += json::quote(v[i]);
  }
  s += ']';
  return s;
}

std::string decisionJson(const conditions::GestureDecision& d) {
  std::string s = "{\"gesture\":" + json::quote(d.gesture_id) +
                  ",\"utterance\":" + json::quote(d.utterance) +
                  ",\"action\":" + json::quote(conditions::toString(d.action));
  if (d.transform) s += ",\"transform\":" + json::quote(conditions::toString(*d.transform));
  if (!d.replace.empty()) {
    s += ",\"replace\":[";
    for (std::size_t i = 0; i < d.replace.size(); ++i) {
      if (i > 0) s += ',';
      s += "{\"from\":";
      s += json::quote(d.replace[i].from);
      s += ",\"to\":";
      s += json::quote(d.replace[i].to);
      s += '}';
    }
    s += "]";
  }
  return s + ",\"note\":" + json::quote(d.note) + "}";
}

std::string decisionsJson(const conditions::ConditionPlan& plan, const std::string* utterance) {
  std::string s = "[";
  bool first = true;
  for (const auto& d : plan.gestures) {
    if (utterance != nullptr && d.utterance != *utterance) continue;
    if (!first) s += ',';
    s += decisionJson(d);
    first = false;
  }
  return s + "]";
}

std::vector<std::string> incongruentIds(const conditions::ConditionPlan& plan) {
  std::vector<std::string> ids;
  for (const auto& d : plan.gestures)
    if (d.action == conditions::GestureDecision::Action::kIncongruent) ids.push_back(d.gesture_id);
  return ids;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": error: cannot open the file for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const json::Value* member(const json::Value& v, std::string_view name) {
  return v.find(name);
}

std::string stringMember(const json::Value& v, std::string_view name) {
  const json::Value* m = member(v, name);
  return m != nullptr && m->kind() == json::Value::Kind::kString ? m->asString() : std::string();
}

}  // namespace

int runWizardConsole(const ConsoleSession& cs) {
  const conditions::Scenario& sc = *cs.scenario;
  const conditions::ConditionPlan& plan = *cs.plan;
  SessionLog& log = *cs.log;
  const Display out(cs.out_fd);
  const std::size_t n = sc.utterances.size();
  const std::string condition = conditions::toString(plan.condition);
  const std::vector<std::string> incongruent = incongruentIds(plan);

  // Resume: the same session, continuing after the last utterance done.
  std::size_t next = 0;
  std::optional<std::size_t> last_done;
  bool resumed = false;
  for (const json::Value& v : log.previous()) {
    const std::string ev = stringMember(v, "event");
    if (ev == "session_start") {
      resumed = true;
      const std::string p = stringMember(v, "participant"), c = stringMember(v, "condition");
      std::vector<std::string> ids;
      if (const json::Value* a = member(v, "incongruent");
          a != nullptr && a->kind() == json::Value::Kind::kArray)
        for (const json::Value& e : a->asArray()) ids.push_back(e.asString());
      if (p != cs.participant || c != condition || ids != incongruent) {
        out.print(log.path() + ": error: this log belongs to participant '" + p + "', condition '" +
                  c + "' (or another incongruent set); give this session its own --log\n");
        return 1;
      }
    } else if (ev == "done" || ev == "skipped") {
      const json::Value* i = member(v, "index");
      if (i != nullptr && i->kind() == json::Value::Kind::kNumber) {
        const auto k = static_cast<std::size_t>(i->asInt("index"));
        if (k < n && k + 1 > next) next = k + 1;
        if (k < n && ev == "done") last_done = k;
      }
    }
  }
  try {
    if (resumed) {
      log.append(LogLine("resume")
                     .str("participant", cs.participant)
                     .str("condition", condition)
                     .integer("next_index", static_cast<long long>(next))
                     .boolean("dropped_cut_off_line", log.droppedCutOffLine()));
    } else {
      log.append(LogLine("session_start")
                     .str("participant", cs.participant)
                     .str("condition", condition)
                     .str("scenario", sc.name)
                     .str("performer", cs.performer->name())
                     .raw("incongruent", jsonStringArray(incongruent))
                     .raw("gestures", decisionsJson(plan, nullptr)));
    }
  } catch (const std::exception& e) {
    out.print(std::string(e.what()) + "\n");
    return 1;
  }

  const RawTerminal raw(cs.in_fd);
  auto label = [&](std::size_t i) {
    const conditions::Utterance& u = sc.utterances[i];
    return u.id + (u.item.empty() ? "" : " (" + u.item + ")");
  };
  auto showState = [&]() {
    std::string s = "\n── participant " + cs.participant + " · condition " + condition + " · " +
                    cs.performer->name() + " · log " + log.path() + " ──\n";
    for (std::size_t i = 0; i < n; ++i)
      s += std::string(i < next ? "  done  " : (i == next ? "  next→ " : "        ")) + label(i) +
           "\n";
    if (next < n)
      s += "next: " + label(next) + " — [n]ext";
    else
      s += "sequence complete —";
    if (last_done) s += "  [r]epeat " + sc.utterances[*last_done].id;
    if (next < n) s += "  [s]kip";
    s += "  [q]uit\n";
    out.print(s);
  };
  if (resumed)
    out.print("resumed " + log.path() + " at " + (next < n ? label(next) : "the end") + "\n");
  showState();

  std::atomic<bool> abort{false};
  std::atomic<bool> finished{false};
  std::optional<PerformResult> result;
  std::thread worker;
  std::size_t running = n;  // index running, n: none
  bool running_repeat = false;
  auto start = [&](std::size_t i, bool repeat) {
    const conditions::Utterance& u = sc.utterances[i];
    PerformRequest req;
    req.utterance = &u;
    req.condition = plan.condition;
    req.bindings = cs.bindings;
    req.speech = cs.speech;
    // The utterance is performed from a copy in its output folder: its lexicons are the ones
    // beside the scenario's file.
    req.lexicons = murml::lexiconsBeside(u.file);
    req.progress = [&out](const std::string& stage) { out.print("  · " + stage + "\n"); };
    try {
      req.murml = conditions::applyToMurml(readText(u.file), plan, u.id);
      if (!cs.speech_dir.empty()) req.speech = speechFromDir(cs.speech, cs.speech_dir, u.id);
    } catch (const std::exception& e) {
      out.print(std::string("cannot prepare ") + u.id + ": " + e.what() + "\n");
      return;
    }
    log.append(LogLine("trigger")
                   .str("utterance", u.id)
                   .integer("index", static_cast<long long>(i))
                   .boolean("repeat", repeat)
                   .str("condition", condition)
                   .raw("gestures", decisionsJson(plan, &u.id)));
    out.print("RUNNING " + label(i) + (repeat ? " (repeat)" : "") + " … [a] abort\n");
    abort = false;
    finished = false;
    running = i;
    running_repeat = repeat;
    worker = std::thread([&, req = std::move(req)]() {
      result = cs.performer->perform(req, abort);
      finished = true;
    });
  };
  auto finish = [&]() {
    worker.join();
    const conditions::Utterance& u = sc.utterances[running];
    const PerformResult& r = *result;
    std::string sync = "[";
    double worst = 0.0;
    for (std::size_t k = 0; k < r.sync.size(); ++k) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f", r.sync[k].stroke_minus_affiliate_ms);
      if (k > 0) sync += ',';
      sync += "{\"gesture\":";
      sync += json::quote(r.sync[k].gesture);
      sync += ",\"stroke_minus_affiliate_ms\":";
      sync += r.sync[k].missed ? "null,\"missed\":true" : buf;
      sync += '}';
      if (!r.sync[k].missed) worst = std::max(worst, std::abs(r.sync[k].stroke_minus_affiliate_ms));
    }
    sync += "]";
    log.append(LogLine(toString(r.status))
                   .str("utterance", u.id)
                   .integer("index", static_cast<long long>(running))
                   .boolean("repeat", running_repeat)
                   .num("duration_s", r.duration_s)
                   .str("message", r.message)
                   .str("sync_source", r.sync_source)
                   .raw("sync_errors", sync)
                   .raw("warnings", jsonStringArray(r.warnings))
                   .raw("robot_events", jsonStringArray(r.robot_events))
                   .str("output", r.output_dir));
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s: %s (%.2f s, worst |sync| %.0f ms %s)\n", toString(r.status),
                  u.id.c_str(), r.duration_s, worst, r.sync_source.c_str());
    out.print(buf);
    if (r.status != PerformResult::Status::kDone) out.print("  " + r.message + "\n");
    if (r.status == PerformResult::Status::kDone) {
      last_done = running;
      if (!running_repeat && running == next) ++next;
    }
    running = n;
    result.reset();
    showState();
  };

  int rc = 0;
  try {
    for (;;) {
      if (running < n && finished.load()) finish();
      pollfd pfd{cs.in_fd, POLLIN, 0};
      const int pr = ::poll(&pfd, 1, 50);
      if (pr < 0) continue;
      if (pr == 0) continue;
      char c = 0;
      const ssize_t got = ::read(cs.in_fd, &c, 1);
      if (got <= 0) {
        // End of input: wait for a running utterance, then leave.
        if (running < n) {
          while (!finished.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
          finish();
        }
        log.append(LogLine("input_closed"));
        break;
      }
      if (running < n) {
        if (c == 'a' || c == 'A') {
          abort = true;
          log.append(LogLine("abort_requested").str("utterance", sc.utterances[running].id));
          out.print("ABORT requested: stopping " + sc.utterances[running].id + " safely …\n");
        } else {
          out.print("busy: " + sc.utterances[running].id + " is running ([a] abort)\n");
        }
        continue;
      }
      if (c == 'n' || c == 'N' || c == ' ' || c == '\r' || c == '\n') {
        if (next < n)
          start(next, false);
        else
          out.print("the sequence is complete ([r]epeat, [q]uit)\n");
      } else if (c == 'r' || c == 'R') {
        if (last_done)
          start(*last_done, true);
        else
          out.print("nothing to repeat yet\n");
      } else if (c == 's' || c == 'S') {
        if (next < n) {
          log.append(LogLine("skipped")
                         .str("utterance", sc.utterances[next].id)
                         .integer("index", static_cast<long long>(next)));
          out.print("skipped: " + sc.utterances[next].id + "\n");
          ++next;
          showState();
        }
      } else if (c == 'a' || c == 'A') {
        out.print("nothing is running\n");
      } else if (c == 'q' || c == 'Q') {
        log.append(LogLine("quit").integer("next_index", static_cast<long long>(next)));
        out.print("quit; the log is " + log.path() + "\n");
        break;
      }
    }
  } catch (const std::exception& e) {
    out.print(std::string(e.what()) + "\n");
    abort = true;
    rc = 1;
  }
  if (worker.joinable()) worker.join();
  return rc;
}

}  // namespace coverbal::study
