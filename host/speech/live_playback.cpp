#include "host/speech/live_playback.hpp"

#include <alsa/asoundlib.h>
#include <time.h>

#include <algorithm>
#include <mutex>

namespace coverbal::speech {

namespace {
// ALSA prints its own diagnostics to stderr ("ALSA lib ... Unknown PCM default"); keep them
// out of the operator's console, our result message says what matters.
void quietAlsa(const char*, int, const char*, int, const char*, ...) {}
void installQuietHandler() {
  static std::once_flag once;
  std::call_once(once, [] { snd_lib_error_set_handler(quietAlsa); });
}

struct PcmHandle {
  snd_pcm_t* pcm = nullptr;
  ~PcmHandle() {
    if (pcm != nullptr) snd_pcm_close(pcm);
  }
};

std::string openError(const std::string& device, int err) {
  return "no sound device: cannot open ALSA playback device '" + device + "' (" +
         snd_strerror(err) + "); speech not played live";
}
}  // namespace

std::int64_t realtimeNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string probePlaybackDevice(const std::string& device) {
  installQuietHandler();
  PcmHandle h;
  const int err = snd_pcm_open(&h.pcm, device.c_str(), SND_PCM_STREAM_PLAYBACK, SND_PCM_NONBLOCK);
  return err < 0 ? openError(device, err) : std::string{};
}

PlaybackResult play(const std::vector<std::int16_t>& samples, int sample_rate_hz,
                    std::int64_t start_realtime_ns, const PlaybackOptions& options) {
  installQuietHandler();
  PlaybackResult r;
  if (sample_rate_hz <= 0) {
    r.status = PlaybackResult::Status::kFailed;
    r.message = "playback: sample rate " + std::to_string(sample_rate_hz) + " Hz";
    return r;
  }
  PcmHandle h;
  int err = snd_pcm_open(&h.pcm, options.device.c_str(), SND_PCM_STREAM_PLAYBACK, 0);
  if (err < 0) {
    r.status = PlaybackResult::Status::kNoDevice;
    r.message = openError(options.device, err);
    return r;
  }
  err = snd_pcm_set_params(h.pcm, SND_PCM_FORMAT_S16, SND_PCM_ACCESS_RW_INTERLEAVED, 1,
                           static_cast<unsigned>(sample_rate_hz), 1,
                           static_cast<unsigned>(options.buffer_ms) * 1000u);
  if (err < 0) {
    r.status = PlaybackResult::Status::kNoDevice;
    r.message = "sound device '" + options.device + "' cannot play mono S16 at " +
                std::to_string(sample_rate_hz) + " Hz (" + snd_strerror(err) +
                "); speech not played live";
    return r;
  }
  // Start alignment: sleep until one buffer before the start, then write silence for the time
  // that is left so that sample 0 leaves the buffer at the requested instant. With the default
  // start threshold the stream starts on the first write, so the written silence *is* the
  // remaining wait (at sample resolution, not the sleep's).
  const std::int64_t lead_ns = static_cast<std::int64_t>(options.buffer_ms) * 1'000'000;
  const std::int64_t wake = start_realtime_ns - lead_ns;
  auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };
  auto stopResult = [&](std::size_t written) {
    snd_pcm_drop(h.pcm);
    r.status = PlaybackResult::Status::kStopped;
    r.samples_written = written;
    r.message = "playback stopped after " + std::to_string(written) + " of " +
                std::to_string(samples.size()) + " samples";
    return r;
  };
  // Sleeps in steps of at most 10 ms so that a stop is seen while waiting for the start.
  for (std::int64_t now = realtimeNowNs(); now < wake; now = realtimeNowNs()) {
    if (stopped()) return stopResult(0);
    const std::int64_t until = std::min(wake, now + 10'000'000);
    timespec ts{static_cast<time_t>(until / 1'000'000'000),
                static_cast<long>(until % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_REALTIME, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  const std::int64_t now = realtimeNowNs();
  if (now - start_realtime_ns > options.late_tolerance_ns) {
    r.status = PlaybackResult::Status::kLate;
    r.message = "playback start missed by " +
                std::to_string((now - start_realtime_ns) / 1'000'000) + " ms; speech not played";
    return r;
  }
  const std::int64_t silence =
      std::max<std::int64_t>(0, (start_realtime_ns - now) * sample_rate_hz / 1'000'000'000);
  std::vector<std::int16_t> buf(static_cast<std::size_t>(silence), 0);
  buf.insert(buf.end(), samples.begin(), samples.end());
  r.start_error_ns = now + silence * 1'000'000'000 / sample_rate_hz - start_realtime_ns;
  // Pieces of a quarter buffer: a blocking write returns within about that long, so a stop is
  // seen that soon.
  const std::size_t piece =
      std::max<std::size_t>(1, static_cast<std::size_t>(sample_rate_hz) *
                                   static_cast<std::size_t>(options.buffer_ms) / 4000);
  const auto silence_n = static_cast<std::size_t>(silence);
  std::size_t off = 0;
  while (off < buf.size()) {
    if (stopped()) return stopResult(off > silence_n ? off - silence_n : 0);
    const snd_pcm_sframes_t w = snd_pcm_writei(
        h.pcm, buf.data() + off, static_cast<snd_pcm_uframes_t>(std::min(piece, buf.size() - off)));
    if (w < 0) {
      if (snd_pcm_recover(h.pcm, static_cast<int>(w), 1) < 0) {
        r.status = PlaybackResult::Status::kFailed;
        r.message = std::string("playback failed: ") + snd_strerror(static_cast<int>(w));
        return r;
      }
      continue;
    }
    off += static_cast<std::size_t>(w);
  }
  if (stopped()) return stopResult(samples.size());
  snd_pcm_drain(h.pcm);
  r.status = PlaybackResult::Status::kPlayed;
  r.samples_written = samples.size();
  r.message = "played " + std::to_string(samples.size()) + " samples on '" + options.device + "'";
  return r;
}

}  // namespace coverbal::speech
