// The Wizard-of-Oz console: driven through a pseudo-terminal as the experimenter drives it (the
// real `coverbal study run`, plan-only performer), killed with SIGKILL mid-utterance, its log
// checked line by line, and resumed; and in-process with a performer that runs until aborted.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/conditions/conditions.hpp"
#include "host/conditions/place_bindings.hpp"
#include "host/conditions/scenario.hpp"
#include "host/murml/task_space.hpp"
#include "host/study/performer.hpp"
#include "host/study/session_log.hpp"
#include "host/study/sim_performer.hpp"
#include "host/study/wizard_console.hpp"
#include "tests/host/study/console_test_support.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/util/json.hpp"

namespace coverbal::study {
namespace {

namespace fs = std::filesystem;

using namespace console_test;

Child spawnConsole(const std::string& log) {
  return spawnOnPty(
      COVERBAL_EXE,
      {"study", "run", "--condition", "incongruent", "--participant", "P07", "--log", log},
      COVERBAL_SOURCE_DIR);
}

void send(const Child& c, char key) {
  sendKey(c.master, key);
}

TEST(WizardConsole, DrivenThroughAPtyTheLogSurvivesSigkillAndTheSessionResumes) {
  const fs::path dir = fs::temp_directory_path() / ("coverbal-woz-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string log = (dir / "P07.jsonl").string();
  constexpr double kTimeout = 180.0;  // synthesis + planning on a loaded machine

  Child c = spawnConsole(log);
  ASSERT_GT(c.pid, 0);
  std::string out;
  ASSERT_TRUE(readUntil(c.master, out, "next: greeting", kTimeout)) << out;
  send(c, 's');  // the greeting is skipped (logged)
  ASSERT_TRUE(readUntil(c.master, out, "next: instruction1 (thermos flask)", kTimeout)) << out;
  send(c, 'n');
  ASSERT_TRUE(readUntil(c.master, out, "RUNNING instruction1", kTimeout)) << out;
  ASSERT_TRUE(readUntil(c.master, out, "done: instruction1", kTimeout)) << out;
  ASSERT_TRUE(readUntil(c.master, out, "next: instruction2", kTimeout)) << out;
  send(c, 'n');
  ASSERT_TRUE(readUntil(c.master, out, "RUNNING instruction2", kTimeout)) << out;
  // Killed in the middle of an utterance: no chance to flush or close anything.
  ASSERT_EQ(::kill(c.pid, SIGKILL), 0);
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  ::close(c.master);
  EXPECT_TRUE(WIFSIGNALED(status));

  std::string before;
  const std::vector<json::Value> lines = parseLines(log, &before);
  ASSERT_GE(lines.size(), 5u);
  const json::Value& start = lines[0];
  EXPECT_EQ(start.at("event").asString(), "session_start");
  EXPECT_EQ(start.at("participant").asString(), "P07");
  EXPECT_EQ(start.at("condition").asString(), "incongruent");
  EXPECT_EQ(start.at("incongruent").asArray().size(), 11u);
  EXPECT_NE(findEvent(lines, "skipped", "greeting"), nullptr);
  const json::Value* trig1 = findEvent(lines, "trigger", "instruction1");
  ASSERT_NE(trig1, nullptr);
  int substituted = 0;
  for (const auto& g : trig1->at("gestures").asArray()) {
    EXPECT_EQ(g.at("utterance").asString(), "instruction1");
    substituted += g.at("action").asString() == "incongruent";
  }
  EXPECT_EQ(substituted, 2);  // g01 (swap_size) and g02 (mirror_left_right) of the default set
  const json::Value* done1 = findEvent(lines, "done", "instruction1");
  ASSERT_NE(done1, nullptr);
  EXPECT_EQ(done1->at("sync_errors").asArray().size(), 2u);
  EXPECT_GT(done1->at("duration_s").asNumber(), 1.0);
  EXPECT_NE(findEvent(lines, "trigger", "instruction2"), nullptr);
  // Normally killed before instruction2 finished planning; on a slow machine it may not have been.
  const bool done2 = findEvent(lines, "done", "instruction2") != nullptr;
  const std::string expect_next = done2 ? "next: instruction3" : "next: instruction2";

  // Restart: the same session continues at the utterance that was cut off.
  c = spawnConsole(log);
  out.clear();
  ASSERT_TRUE(readUntil(c.master, out, "resumed", kTimeout)) << out;
  ASSERT_TRUE(readUntil(c.master, out, expect_next, kTimeout)) << out;
  send(c, 'q');
  ASSERT_TRUE(readUntil(c.master, out, "quit", kTimeout)) << out;
  ::waitpid(c.pid, &status, 0);
  ::close(c.master);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  std::string after;
  const std::vector<json::Value> all = parseLines(log, &after);
  EXPECT_EQ(after.substr(0, before.size()), before);  // appended, nothing rewritten
  ASSERT_EQ(all.size(), lines.size() + 2);
  EXPECT_EQ(all[lines.size()].at("event").asString(), "resume");
  EXPECT_EQ(all[lines.size()].at("next_index").asInt(), done2 ? 3 : 2);
  EXPECT_EQ(all.back().at("event").asString(), "quit");
  fs::remove_all(dir);
}

TEST(SessionLog, ACutOffLastLineIsDroppedAndTheLogContinuesOnAFreshLine) {
  const fs::path dir = fs::temp_directory_path() / ("coverbal-log-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string path = (dir / "sub" / "s.jsonl").string();
  {
    SessionLog log(path);
    EXPECT_TRUE(log.previous().empty());
    log.append(LogLine("a").str("text", "quote \" and newline \n").num("x", 1.5));
    log.append(LogLine("b").integer("k", 7).boolean("ok", true));
  }
  {  // a kill in the middle of a write
    std::ofstream f(path, std::ios::app | std::ios::binary);
    f << "{\"seq\":3,\"t_utc\":\"2026-";
  }
  SessionLog log(path);
  EXPECT_TRUE(log.droppedCutOffLine());
  ASSERT_EQ(log.previous().size(), 2u);
  EXPECT_EQ(log.previous()[0].at("text").asString(), "quote \" and newline \n");
  log.append(LogLine("c"));
  const std::string text = readFile(path);
  std::stringstream ss(text);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(ss, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // a, b, the cut-off fragment, c on its own line
  EXPECT_EQ(json::parse(lines[3], "c").at("event").asString(), "c");
  EXPECT_EQ(json::parse(lines[3], "c").at("seq").asInt(), 3);
  fs::remove_all(dir);
}

// Runs until aborted, like a robot in the middle of a gesture.
class BlockingPerformer final : public Performer {
 public:
  std::string name() const override { return "blocking test performer"; }
  PerformResult perform(const PerformRequest& req, const std::atomic<bool>& abort) override {
    last_murml = req.murml;
    while (!abort.load()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    PerformResult r;
    r.status = PerformResult::Status::kAborted;
    r.message = "stopped";
    r.sync_source = "measured";
    return r;
  }
  std::string last_murml;
};

TEST(WizardConsole, AbortStopsTheRunningUtteranceAndDoesNotAdvance) {
  const fs::path dir = fs::temp_directory_path() / ("coverbal-abort-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const conditions::Scenario s = conditions::loadScenario("examples/kitchen/kitchen.scenario.json");
  const conditions::ConditionPlan plan =
      conditions::planCondition(s, conditions::Condition::kUnimodal);
  BlockingPerformer perf;
  SessionLog log((dir / "P1.jsonl").string());
  ConsoleSession cs;
  cs.scenario = &s;
  cs.plan = &plan;
  cs.participant = "P1";
  cs.performer = &perf;
  cs.log = &log;
  {
    PipedConsole console(cs);
    ASSERT_TRUE(console.ok());
    ASSERT_TRUE(console.waitFor("next: greeting", 30)) << console.out();
    console.key('n');
    ASSERT_TRUE(console.waitFor("RUNNING greeting", 30)) << console.out();
    console.key('n');  // busy: ignored
    ASSERT_TRUE(console.waitFor("busy", 30)) << console.out();
    console.key('a');
    ASSERT_TRUE(console.waitFor("aborted: greeting", 30)) << console.out();
    ASSERT_TRUE(console.waitFor("next: greeting", 30, console.out().find("aborted")))
        << console.out();  // not advanced
    console.key('q');
    EXPECT_EQ(console.join(), 0);
  }
  // Unimodal: the performer got the greeting without any gesture.
  EXPECT_EQ(perf.last_murml.find("<gesture"), std::string::npos);
  const auto lines = parseLines(log.path());
  EXPECT_EQ(eventNames(lines), (std::vector<std::string>{"session_start", "trigger",
                                                         "abort_requested", "aborted", "quit"}));
  // A log of another participant is refused.
  {
    SessionLog again(log.path());
    ConsoleSession other = cs;
    other.participant = "P2";
    other.log = &again;
    PipedConsole console(other);
    ASSERT_TRUE(console.ok());
    EXPECT_EQ(console.join(), 1);
    EXPECT_TRUE(console.waitFor("belongs to participant 'P1'", 5)) << console.out();
  }
  fs::remove_all(dir);
}

// Records what it was asked to speak with, and is done at once.
class RecordingPerformer final : public Performer {
 public:
  std::string name() const override { return "recording test performer"; }
  PerformResult perform(const PerformRequest& req, const std::atomic<bool>&) override {
    speech.push_back(req.speech);
    PerformResult r;
    r.message = "recorded";
    r.sync_source = "planned";
    return r;
  }
  std::vector<speech::SpeechSource> speech;
};

// The session's speech reaches every performance: espeak-ng's voice as given, or each
// utterance's own audio and durations from the speech folder (issue 22 item 7); an utterance
// whose durations are missing there is not performed, and the console says why.
TEST(WizardConsole, TheSessionsSpeechReachesEveryPerformance) {
  const fs::path dir =
      fs::temp_directory_path() / ("coverbal-speech-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "tts");
  for (const char* f : {"greeting.wav", "greeting.pho"}) std::ofstream(dir / "tts" / f) << "x";
  const conditions::Scenario s = conditions::loadScenario("examples/kitchen/kitchen.scenario.json");
  const conditions::ConditionPlan plan =
      conditions::planCondition(s, conditions::Condition::kCongruent);
  RecordingPerformer perf;
  SessionLog log((dir / "P1.jsonl").string());
  ConsoleSession cs;
  cs.scenario = &s;
  cs.plan = &plan;
  cs.participant = "P1";
  cs.performer = &perf;
  cs.log = &log;
  cs.speech.voice.name = "en-us";
  cs.speech.voice.rate_wpm = 160;
  cs.speech_dir = (dir / "tts").string();
  {
    PipedConsole console(cs);
    ASSERT_TRUE(console.ok());
    ASSERT_TRUE(console.waitFor("next: greeting", 30)) << console.out();
    console.key('n');
    ASSERT_TRUE(console.waitFor("done: greeting", 30)) << console.out();
    console.key('n');  // the next utterance has no audio in the folder
    ASSERT_TRUE(console.waitFor("has neither", 30)) << console.out();
    console.key('q');
    EXPECT_EQ(console.join(), 0);
    EXPECT_NE(console.out().find("cannot prepare"), std::string::npos) << console.out();
  }
  ASSERT_EQ(perf.speech.size(), 1u);
  EXPECT_EQ(perf.speech[0].audio_path, (dir / "tts" / "greeting.wav").string());
  EXPECT_EQ(perf.speech[0].durations_path, (dir / "tts" / "greeting.pho").string());
  EXPECT_EQ(perf.speech[0].voice.rate_wpm, 160);
  fs::remove_all(dir);
}

// The sim performer in the console: an utterance performed on the simulated robot and measured
// (sync errors from the executed wrists, its output folder), then one aborted while the
// simulated robot is moving.
TEST(WizardConsole, SimPerformerPerformsMeasuresAndAborts) {
  const fs::path dir =
      fs::temp_directory_path() / ("coverbal-simwoz-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  constexpr double kTimeout = 300.0;  // speech, planning and a 16 s simulation on a loaded machine
  const conditions::Scenario s = conditions::loadScenario("examples/kitchen/kitchen.scenario.json");
  const conditions::ConditionPlan plan =
      conditions::planCondition(s, conditions::Condition::kCongruent);
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  const model::RobotModel robot = config::loadRobot(config::referenceUrdfPath(), hw);
  std::unique_ptr<Performer> perf = makeSimPerformer((dir / "P3-performed").string());
  SessionLog log((dir / "P3.jsonl").string());
  ConsoleSession cs;
  cs.scenario = &s;
  cs.plan = &plan;
  cs.participant = "P3";
  cs.bindings = conditions::placeBindings(s, murml::TaskSpace(robot));
  cs.performer = perf.get();
  cs.log = &log;
  {
    PipedConsole console(cs);
    ASSERT_TRUE(console.ok());
    ASSERT_TRUE(console.waitFor("next: greeting", kTimeout)) << console.out();
    console.key('n');
    ASSERT_TRUE(console.waitFor("done: greeting", kTimeout)) << console.out();
    EXPECT_NE(console.out().find("· moving the robot"), std::string::npos) << console.out();
    ASSERT_TRUE(console.waitFor("next: instruction1", kTimeout)) << console.out();
    const std::size_t second = console.out().size();
    console.key('n');
    ASSERT_TRUE(console.waitFor("· moving the robot", kTimeout, second)) << console.out();
    console.key('a');
    ASSERT_TRUE(console.waitFor("aborted: instruction1", kTimeout, second)) << console.out();
    ASSERT_TRUE(console.waitFor("next: instruction1", kTimeout, second + 1))
        << console.out();  // not advanced
    console.key('q');
    EXPECT_EQ(console.join(), 0);
  }
  const auto lines = parseLines(log.path());
  EXPECT_EQ(eventNames(lines),
            (std::vector<std::string>{"session_start", "trigger", "done", "trigger",
                                      "abort_requested", "aborted", "quit"}));
  const json::Value* done = findEvent(lines, "done", "greeting");
  ASSERT_NE(done, nullptr);
  EXPECT_EQ(done->at("sync_source").asString(), "measured");
  // Every gesture of the greeting is either measured or a warning says why it is not.
  std::size_t missed = 0;
  for (const auto& w : done->at("warnings").asArray())
    missed += w.asString().find("no executed stroke onset") != std::string::npos;
  EXPECT_EQ(done->at("sync_errors").asArray().size() + missed, 2u);
  EXPECT_GE(done->at("sync_errors").asArray().size(), 1u);
  EXPECT_GT(done->at("duration_s").asNumber(), 5.0);
  const std::string folder = done->at("output").asString();
  EXPECT_TRUE(fs::exists(fs::path(folder) / "summary.json")) << folder;
  EXPECT_TRUE(fs::exists(fs::path(folder) / "utterance.murml")) << folder;
  bool tracked = false;
  for (const auto& e : done->at("robot_events").asArray())
    tracked |= e.asString().find("-> tracking") != std::string::npos;
  EXPECT_TRUE(tracked);
  const json::Value* aborted = findEvent(lines, "aborted", "instruction1");
  ASSERT_NE(aborted, nullptr);
  EXPECT_EQ(aborted->at("message").asString(), "simulation stopped");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace coverbal::study
