// The Wizard-of-Oz console of the study (`coverbal study run`): the experimenter, behind the
// curtain, triggers the scenario's fixed sequence of utterances one key at a time, in the
// session's condition. Keys: n / space / Enter perform the next utterance, r repeats the last one,
// a aborts the running one safely (the performer stops the robot), s skips the next one (an
// utterance that cannot be performed must not block the session), q quits. The display shows
// the sequence (done, next), what is running (with the performer's stages: scheduling, waiting
// for the target, the target's supervisor state) and how each ended.
//
// Every event goes to the session log (session_log.hpp) as it happens: session start or resume
// (participant, condition, every gesture decision), each trigger (with the gesture substitutions
// of that utterance), each result (status, duration, sync errors, the robot's supervisor events
// and the stop's outcome, the performer's output folder), abort requests, quit. A log
// that exists already is resumed: it must be the same participant and condition (and the same
// incongruent set), and the sequence continues after the last utterance it records as done or
// skipped.
//
// Performing runs on a worker thread, so the keys stay live (abort) while an utterance runs.
#pragma once

#include <map>
#include <string>

#include "host/conditions/conditions.hpp"
#include "host/conditions/scenario.hpp"
#include "host/study/performer.hpp"
#include "host/study/session_log.hpp"

namespace coverbal::study {

struct ConsoleSession {
  const conditions::Scenario* scenario = nullptr;
  const conditions::ConditionPlan* plan = nullptr;
  std::string participant;
  std::map<std::string, std::string> bindings;  // conditions::placeBindings()
  // The speech: espeak-ng's voice for every utterance, or (speech_dir set) each utterance's own
  // audio made by another TTS: speech_dir/<utterance id>.wav with its .pho or
  // .realised_durations beside it.
  speech::SpeechSource speech;
  std::string speech_dir;
  Performer* performer = nullptr;
  SessionLog* log = nullptr;
  int in_fd = 0;   // keys (a terminal is put in non-canonical, no-echo mode while running)
  int out_fd = 1;  // display
};

// Runs until q or the end of input. Returns 0, or 1 when the log belongs to another session
// (message on the display) or cannot be written.
int runWizardConsole(const ConsoleSession& session);

}  // namespace coverbal::study
