// `coverbal perform --target`: the same utterance performed on a running coverbal-target over
// DDS (host/dds HostLink), with the audio played live (host/speech live_playback) from the same
// epoch. START (epoch = now + lead, acknowledged) → frames published ahead of their plan time
// (at most `max_gap_s` apart so the target's stream deadline holds) → END → the robot's joint
// states read back until the utterance is over, and measured as in the sim (stroke onsets from
// FK of the reported joints). Writes speech.wav, timeline.json, joint_states.csv, summary.json.
//
// Abort (the study console's abort key): from another thread at any time. Before START nothing
// has moved and the run just ends; after START the target gets STOP (its supervisor decelerates
// every joint within its limits and holds: HOLDING, reported as IDLE on the wire), the live audio
// is cut, and the run waits until the target reports that state (or stop_wait_s passes).
// Every START has its own utterance id (the target refuses a START of the id it is running, and
// it keeps the last one after END), so one host can perform any number of utterances in a row.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "host/perform/perform_engine.hpp"

namespace coverbal::perform {

struct TargetOptions {
  std::string robot;  // DDS partition of the robot; empty: $COVERBAL_DDS_PARTITION, else "coverbal"
  int domain = -1;    // -1: $COVERBAL_DDS_DOMAIN, else 0
  std::string dds_config_uri;  // empty: the default (loopback profile or $CYCLONEDDS_URI)
  double lead_s = 1.0;         // plan time 0 this long after START
  double wait_s = 10.0;        // for the target to appear on DDS
  double frame_lead_s = 0.3;   // frames published this long before their plan time
  double max_gap_s = 0.05;     // longest gap between two published frames
  double settle_s = 0.5;       // joint states read this long past the utterance's end
  double stop_wait_s = 10.0;   // abort: how long to wait for the target to report holding
  bool play_audio = true;
  std::string audio_device = "default";
  // A BML block's feedback as it happens (bml_feedback.hpp): each sync point's JSON line when it
  // is reached (perform --target writes them to stdout). Called from the performing thread.
  std::function<void(const std::string&)> bml_feedback;
};

struct TargetRunResult {
  PerformResult result;
  std::string text, json;
  std::vector<std::string> warnings;
  std::string playback;  // what the audio output did
  std::size_t joint_states = 0;
  bool aborted = false;       // the abort flag was set (what was measured up to then is in result)
  bool moved = false;         // START was acknowledged: the target had the utterance
  bool held = false;          // aborted after START: the target reported holding after the STOP
  std::string stop_outcome;   // aborted: what the stop did, for the operator and the session log
  double stopped_at_s = 0.0;  // aborted after START: plan time of the STOP (s)
};

// Throws PerformError (target not found, START not acknowledged, DDS errors); after START an
// exception first sends STOP. `abort` (may be null) is read from this thread only.
TargetRunResult performOnTarget(const PerformOptions& options, const TargetOptions& target,
                                const ProgressFn& progress = {},
                                const std::atomic<bool>* abort = nullptr);

// Command line: if args[i] is one of the target options (--robot, --domain, --dds-profile,
// --no-audio, --audio-device, --lead, --wait) consumes it and its value into `t` and returns true.
// Throws std::invalid_argument with a message naming the option on a missing or bad value.
bool parseTargetOption(const std::vector<std::string>& args, std::size_t& i, TargetOptions& t);
// Their help lines (two-space indented, one option a line, newline-terminated).
extern const char* const kTargetOptionsHelp;
// A finite number from a command-line value; throws std::invalid_argument naming `option`.
double parseNumberArg(const std::string& option, const std::string& value);

}  // namespace coverbal::perform
