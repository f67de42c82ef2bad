// The Wizard-of-Oz console against a coverbal-target over DDS on loopback: the real
// `coverbal study run --performer target` on a pseudo-terminal, the target `coverbal-target
// --sim` (the Simbody plant in real time). An utterance is triggered, repeated (a second START on
// the same target), and the next one aborted while the robot tracks it: the target gets STOP,
// its supervisor brakes and holds, and the log says so. The speech goes to ALSA's null device
// (where there is none, the performer warns and carries on), so the audio thread runs too.
#include <signal.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <map>
#include <string>
#include <vector>

#include "host/conditions/place_bindings.hpp"
#include "host/conditions/scenario.hpp"
#include "host/perform/target_performer.hpp"
#include "host/murml/task_space.hpp"
#include "host/study/dds_performer.hpp"
#include "host/study/performer.hpp"
#include "shared/config/hardware_config.hpp"
#include "shared/util/json.hpp"
#include "tests/host/study/console_test_support.hpp"
#include "tests/support/dds_test_support.hpp"
#include "tests/support/process.hpp"

namespace coverbal::study {
namespace {

namespace fs = std::filesystem;
using namespace console_test;

std::map<std::string, std::string> counters(const std::string& summary_path) {
  std::map<std::string, std::string> out;
  const json::Value s = json::parseFile(summary_path);
  for (const auto& c : s.at("controller_counters").asArray()) {
    const auto eq = c.asString().find('=');
    out[c.asString().substr(0, eq)] = c.asString().substr(eq + 1);
  }
  out["frames"] = std::to_string(s.at("frames").asInt());
  return out;
}

bool hasEvent(const json::Value& line, const std::string& text) {
  for (const auto& e : line.at("robot_events").asArray())
    if (e.asString().find(text) != std::string::npos) return true;
  return false;
}

TEST(WizardConsoleDds, TriggerRepeatAndAbortOnCoverbalTargetSim) {
  constexpr double kTimeout = 300.0;  // speech, planning and a real-time utterance, loaded machine
  msgs::DdsSettings settings = coverbal::testing::uniqueDdsSettings();
  coverbal::testing::tolerantTiming(&settings);
  const auto env = coverbal::testing::peerEnvironment(settings);
  coverbal::testing::ChildProcess target({COVERBAL_TARGET_BIN, "--sim"}, env);
  ASSERT_TRUE(target.started());
  ASSERT_TRUE(target.waitForOutput("drives enabled, running", std::chrono::seconds(120)))
      << target.out();

  const fs::path dir =
      fs::temp_directory_path() / ("coverbal-ddswoz-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string log = (dir / "PD.jsonl").string();
  Child c = spawnOnPty(COVERBAL_EXE,
                       {"study", "run", "--condition", "congruent", "--participant", "PD", "--log",
                        log, "--performer", "target", "--audio-device", "null", "--wait", "60"},
                       COVERBAL_SOURCE_DIR, env);
  ASSERT_GT(c.pid, 0);
  std::string out;
  ASSERT_TRUE(readUntil(c.master, out, "next: greeting", kTimeout)) << out;
  EXPECT_NE(out.find("coverbal-target '" + settings.partition + "' over DDS"), std::string::npos)
      << out;
  sendKey(c.master, 'n');
  ASSERT_TRUE(readUntil(c.master, out, "done: greeting", kTimeout)) << out << target.out();
  EXPECT_NE(out.find("· target TRACKING"), std::string::npos) << out;
  ASSERT_TRUE(readUntil(c.master, out, "[r]epeat greeting", kTimeout)) << out;
  std::size_t at = out.size();
  sendKey(c.master, 'r');
  ASSERT_NE(readUntilFrom(c.master, out, "RUNNING greeting (repeat)", at, kTimeout),
            std::string::npos)
      << out;
  ASSERT_NE(readUntilFrom(c.master, out, "done: greeting", at, kTimeout), std::string::npos)
      << out << target.out();
  ASSERT_NE(readUntilFrom(c.master, out, "next: instruction1", at, kTimeout), std::string::npos)
      << out;
  at = out.size();
  sendKey(c.master, 'n');
  // Aborted while the target is tracking the utterance: the robot is moving.
  ASSERT_NE(readUntilFrom(c.master, out, "· target TRACKING", at, kTimeout), std::string::npos)
      << out << target.out();
  sendKey(c.master, 'a');
  ASSERT_NE(readUntilFrom(c.master, out, "aborted: instruction1", at, kTimeout), std::string::npos)
      << out << target.out();
  ASSERT_NE(readUntilFrom(c.master, out, "next: instruction1", at + 1, kTimeout),
            std::string::npos)
      << out;  // not advanced
  sendKey(c.master, 'q');
  ASSERT_TRUE(readUntil(c.master, out, "quit;", kTimeout)) << out;
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  ::close(c.master);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;

  // Any failure below shows the session log and the end of the display.
  SCOPED_TRACE("session log:\n" + readFile(log));
  SCOPED_TRACE("display (end):\n" + out.substr(out.size() > 4000 ? out.size() - 4000 : 0));
  const auto lines = parseLines(log);
  EXPECT_EQ(eventNames(lines),
            (std::vector<std::string>{"session_start", "trigger", "done", "trigger", "done",
                                      "trigger", "abort_requested", "aborted", "quit"}));
  std::vector<const json::Value*> done;
  for (const auto& v : lines)
    if (v.at("event").asString() == "done") done.push_back(&v);
  ASSERT_EQ(done.size(), 2u);
  EXPECT_FALSE(done[0]->at("repeat").asBool());
  EXPECT_TRUE(done[1]->at("repeat").asBool());
  for (const json::Value* d : done) {
    EXPECT_EQ(d->at("sync_source").asString(), "measured");
    // Both gestures of the greeting measured or, where not, a warning says why.
    std::size_t missed = 0;
    for (const auto& w : d->at("warnings").asArray())
      missed += w.asString().find("no executed stroke onset") != std::string::npos;
    EXPECT_EQ(d->at("sync_errors").asArray().size() + missed, 2u);
    EXPECT_TRUE(hasEvent(*d, "-> TRACKING"));
  }
  // The repeat was a second utterance on the same target, every frame of both accepted.
  const auto first = counters(done[0]->at("output").asString() + "/summary.json");
  const auto second = counters(done[1]->at("output").asString() + "/summary.json");
  EXPECT_EQ(second.at("frames_rejected"), "0");
  EXPECT_EQ(std::stoll(second.at("frames_accepted")) - std::stoll(first.at("frames_accepted")),
            std::stoll(second.at("frames")));
  // The abort: STOP sent, the target reported holding, the log says so.
  const json::Value* aborted = findEvent(lines, "aborted", "instruction1");
  ASSERT_NE(aborted, nullptr);
  const std::string message = aborted->at("message").asString();
  EXPECT_NE(message.find("STOP sent"), std::string::npos) << message;
  EXPECT_NE(message.find("(holding)"), std::string::npos) << message;
  EXPECT_TRUE(hasEvent(*aborted, "abort: STOP sent"));
  // Out of TRACKING after the STOP (braking can be too short for a status sample to show it).
  EXPECT_TRUE(hasEvent(*aborted, "TRACKING -> STOPPING") || hasEvent(*aborted, "TRACKING -> IDLE"));
  // The target's own account (its state lines on stdout): after the last tracking, of the
  // aborted utterance, it braked and held; SIGTERM then stops it with the arms held.
  // Its state poll prints every 50 ms from a normal-priority thread, so under load its holding
  // line can come after the console's (DDS) report: read until it is there before SIGTERM.
  target.waitUntil(
      [](const std::string& out) {
        const std::size_t t = out.rfind("state tracking");
        return t != std::string::npos && out.find("state holding", t) != std::string::npos;
      },
      std::chrono::seconds(60));
  target.signal(SIGTERM);
  const auto end = target.wait(std::chrono::seconds(60));
  EXPECT_EQ(end.exit_code, 0) << end.out;
  const std::size_t tracking = end.out.rfind("state tracking");
  ASSERT_NE(tracking, std::string::npos) << end.out;
  // Holding lasts the target's rest delay (2 s), so its 50 ms state poll always shows it; the
  // braking before it may be too short to be seen.
  EXPECT_NE(end.out.find("state holding", tracking), std::string::npos) << end.out;
  EXPECT_NE(end.out.find("arms held"), std::string::npos) << end.out;
  fs::remove_all(dir);
}

// Without a target: the performer fails with a message naming the partition; aborted before
// START (before or while waiting for the target) it ends at once and says that nothing moved.
TEST(DdsPerformer, NoTargetFailsAndAnEarlyAbortMovesNothing) {
  const msgs::DdsSettings settings = coverbal::testing::uniqueDdsSettings();
  const fs::path dir =
      fs::temp_directory_path() / ("coverbal-ddsperf-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  perform::TargetOptions t;
  t.robot = settings.partition;
  t.domain = static_cast<int>(settings.domain_id);
  t.wait_s = 2.0;
  t.play_audio = false;
  const std::unique_ptr<Performer> perf = makeDdsPerformer(dir.string(), t);
  EXPECT_EQ(perf->name(), "coverbal-target '" + settings.partition + "' over DDS");
  const conditions::Scenario s = conditions::loadScenario("examples/kitchen/kitchen.scenario.json");
  PerformRequest req;
  req.utterance = s.utterance("greeting");
  ASSERT_NE(req.utterance, nullptr);
  req.murml = readFile(req.utterance->file);
  const config::HardwareConfig hw = config::loadHardwareConfig(config::referenceHardwarePath());
  req.bindings = conditions::placeBindings(
      s, murml::TaskSpace(config::loadRobot(config::referenceUrdfPath(), hw)));
  std::atomic<bool> abort{false};
  const PerformResult failed = perf->perform(req, abort);
  EXPECT_EQ(failed.status, PerformResult::Status::kFailed);
  EXPECT_NE(failed.message.find("no coverbal-target on DDS partition '" + settings.partition),
            std::string::npos)
      << failed.message;
  abort = true;
  const PerformResult early = perf->perform(req, abort);
  EXPECT_EQ(early.status, PerformResult::Status::kAborted);
  EXPECT_NE(early.message.find("the robot did not move"), std::string::npos) << early.message;
  EXPECT_EQ(early.duration_s, 0.0);
  EXPECT_TRUE(fs::exists(fs::path(early.output_dir) / "speech.wav")) << early.output_dir;
  // Aborted while waiting for the target (a minute here): the wait ends at once.
  abort = false;
  t.wait_s = 60.0;
  const std::unique_ptr<Performer> patient = makeDdsPerformer(dir.string(), t);
  req.progress = [&](const std::string& stage) {
    if (stage.find("waiting for coverbal-target") != std::string::npos) abort = true;
  };
  const PerformResult waiting = patient->perform(req, abort);
  EXPECT_EQ(waiting.status, PerformResult::Status::kAborted) << waiting.message;
  EXPECT_NE(waiting.message.find("the robot did not move"), std::string::npos) << waiting.message;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace coverbal::study
