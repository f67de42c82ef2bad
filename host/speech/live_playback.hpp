// Live speech output through ALSA, started at an absolute CLOCK_REALTIME instant so speech and
// motion share one time base (plan time 0 = the utterance's epoch). Where the machine has no
// playback device, play() says so in its result and returns at once; callers carry on (the sim
// and the tests write WAV instead).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace coverbal::speech {

struct PlaybackResult {
  enum class Status {
    kPlayed,    // every sample was handed to the device
    kNoDevice,  // no usable playback device; nothing was played
    kLate,      // the start instant had passed by more than the tolerance; nothing was played
    kFailed,    // the device failed mid-way (xrun recovery failed, device removed)
    kStopped,   // PlaybackOptions::stop was set: the rest was dropped
  };
  Status status = Status::kNoDevice;
  std::string message;              // for the operator's log
  std::int64_t start_error_ns = 0;  // kPlayed: estimated first-sample time minus the requested one
  std::size_t samples_written = 0;  // of `samples` handed to the device (all of them: kPlayed)
};

struct PlaybackOptions {
  std::string device = "default";  // ALSA PCM name
  int buffer_ms = 100;             // device buffer; also the latency the start is compensated for
  std::int64_t late_tolerance_ns = 20'000'000;  // start later than this → kLate, nothing played
  // Set from another thread to stop: play() then drops what the device still holds and returns
  // kStopped within about a quarter of the buffer (it writes in pieces that size). May be null.
  const std::atomic<bool>* stop = nullptr;
};

// Blocks until the audio has been played (or fails, or is stopped). `start_realtime_ns`:
// CLOCK_REALTIME in ns at which sample 0 must sound. Samples are mono int16 at `sample_rate_hz`.
PlaybackResult play(const std::vector<std::int16_t>& samples, int sample_rate_hz,
                    std::int64_t start_realtime_ns, const PlaybackOptions& options = {});

// Whether `device` can be opened for playback now; "" when it can, else the reason.
std::string probePlaybackDevice(const std::string& device = "default");

std::int64_t realtimeNowNs();

}  // namespace coverbal::speech
