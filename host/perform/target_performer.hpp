// `coverbal perform --target`: the same utterance performed on a running coverbal-target over
// DDS (host/dds HostLink), with the audio played live (host/speech live_playback) from the same
// epoch. START (epoch = now + lead, acknowledged) → frames published ahead of their plan time
// (at most `max_gap_s` apart so the target's stream deadline holds) → END → the robot's joint
// states read back until the utterance is over, and measured as in the sim (stroke onsets from
// FK of the reported joints). Writes speech.wav, timeline.json, joint_states.csv, summary.json.
#pragma once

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
  bool play_audio = true;
  std::string audio_device = "default";
};

struct TargetRunResult {
  PerformResult result;
  std::string text, json;
  std::vector<std::string> warnings;
  std::string playback;  // what the audio output did
  std::size_t joint_states = 0;
};

// Throws PerformError (target not found, START not acknowledged, DDS errors).
TargetRunResult performOnTarget(const PerformOptions& options, const TargetOptions& target,
                                const ProgressFn& progress = {});

}  // namespace coverbal::perform
