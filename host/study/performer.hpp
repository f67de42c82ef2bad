// What the Wizard-of-Oz console asks of the robot side: perform one utterance of the scenario,
// as the session's condition transformed it. The console does not know how: the plan-only
// performer here schedules the utterance (speech synthesis, chunks, gesture phases, motor plan and
// frames) without moving anything; the performers driving the simulated robot (sim_performer.hpp)
// or a coverbal-target over DDS (dds_performer.hpp) with the `coverbal perform` engine
// (host/perform) implement the same interface.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "host/conditions/conditions.hpp"
#include "host/conditions/scenario.hpp"
#include "host/speech/speech_source.hpp"

namespace coverbal::study {

struct PerformRequest {
  const conditions::Utterance* utterance = nullptr;  // from the scenario
  std::string murml;                                 // the file's text with the condition applied
  conditions::Condition condition = conditions::Condition::kCongruent;
  std::map<std::string, std::string> bindings;  // `$place` → MURML value text
  speech::SpeechSource speech;                  // espeak-ng's voice, or this utterance's own audio
  // Gesture lexicons its gestures may refer to (those beside the utterance's file included).
  std::vector<std::string> lexicons;
  // What the performer is doing now ("scheduling", "target TRACKING", ...), for the display;
  // called from the performing thread. May be empty.
  std::function<void(const std::string&)> progress;
};

// Stroke onset minus affiliate onset of one gesture (ms; > 0: the gesture is late).
struct SyncError {
  std::string gesture;
  double stroke_minus_affiliate_ms = 0.0;
  bool missed = false;  // the wrist never reached its stroke start: no error to give
};

struct PerformResult {
  enum class Status { kDone, kAborted, kFailed };
  Status status = Status::kDone;
  std::string message;      // kFailed: what went wrong; else a one-line summary
  double duration_s = 0.0;  // of the utterance (speech and motion)
  std::string sync_source;  // "planned" or "measured"
  std::vector<SyncError> sync;
  std::vector<std::string> warnings;
  std::string output_dir;                 // where the performer wrote its files ("" if none)
  std::vector<std::string> robot_events;  // supervisor state changes, the stop's outcome
};
const char* toString(PerformResult::Status s);

class Performer {
 public:
  virtual ~Performer() = default;
  virtual std::string name() const = 0;
  // Performs the utterance; returns when it is over. `abort` may be set from another thread at
  // any time: the performer then brings the robot to a safe stop and returns kAborted (kFailed if
  // the robot could not be confirmed stopped). Never throws: failures are kFailed with a message.
  virtual PerformResult perform(const PerformRequest& request, const std::atomic<bool>& abort) = 0;
};

// Schedules without a robot: MURML parse + bind, espeak-ng synthesis, UtterancePlanner. Its sync
// errors are the planned ones.
std::unique_ptr<Performer> makePlanOnlyPerformer(const std::string& urdf_path,
                                                 const std::string& hardware_path);

}  // namespace coverbal::study
